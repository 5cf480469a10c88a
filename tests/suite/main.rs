//! One integration binary for every data-driven test.
