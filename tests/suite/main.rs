//! One integration binary for every data-driven test (faster to build, runs in parallel).

mod blind_models;
mod blind_surface;
mod closed_form;
mod determinism;
mod engines;
mod examples;
mod faults;
mod fuzz_regressions;
mod fuzz_smoke;
mod graphviz;
mod instance_sites;
mod interrupt;
mod malformed;
mod props;
mod switching;
mod thesis;
mod tidy;
