//! One integration binary for every data-driven test (faster to build, runs in parallel).

mod tidy;
mod closed_form;
mod thesis;
mod malformed;
mod props;
mod faults;
mod determinism;
