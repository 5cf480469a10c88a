//! Shared helpers for bgc's integration tests and benchmarks: model generators.

/// A small deterministic 64-bit generator for seeded test data where the exact
/// distribution does not matter (mutation tests use `fastrand` instead).
pub fn seeded(seed: u64) -> fastrand::Rng {
    fastrand::Rng::with_seed(seed)
}

mod chain;
pub mod compile;
pub mod fuzz_bodies;
pub mod generator;

pub use chain::chain_model;
