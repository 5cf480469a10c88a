//! bgc's benchmark harness: the benchmarked models as text, the compiler pipeline up to
//! the equations, and three implementations of each model's right-hand side — the
//! interpreter (`bgc_compiler::interp::Program`), the generated Rust
//! ([`generated`], written by `build.rs` through `bgc_compiler::codegen::emit`) and
//! hand-written Rust ([`hand`]) — all driven by the same `bgc_runtime::simulate`.
//!
//! The timings themselves are in `benches/` (divan) and `src/bin/bench_report.rs`
//! (solver statistics); BENCHMARKS.md at the workspace root records them.

#[path = "../../tests/src/chain.rs"]
mod chain_text;
pub mod generated;
pub mod hand;
pub mod pipeline;

#[cfg(test)]
mod tests;

pub use chain_text::chain_model;
pub use pipeline::{Case, compile, interpreter, options, stepper};

/// mimalloc rather than the system allocator: the front end allocates many small
/// objects per element (see the workspace Cargo.toml for the measurement).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The bundled models (models/*.bg), by file stem, embedded at compile time.
pub const MODELS: [(&str, &str); 15] = [
    ("bicycle", include_str!("../../models/bicycle.bg")),
    (
        "bicycle_motor",
        include_str!("../../models/bicycle_motor.bg"),
    ),
    (
        "bicycle_passive",
        include_str!("../../models/bicycle_passive.bg"),
    ),
    (
        "bicycle_solenoid",
        include_str!("../../models/bicycle_solenoid.bg"),
    ),
    ("dc_motor", include_str!("../../models/dc_motor.bg")),
    (
        "hydraulic_chambers",
        include_str!("../../models/hydraulic_chambers.bg"),
    ),
    (
        "hydropneumatic",
        include_str!("../../models/hydropneumatic.bg"),
    ),
    (
        "mass_spring_damper",
        include_str!("../../models/mass_spring_damper.bg"),
    ),
    ("quarter_car", include_str!("../../models/quarter_car.bg")),
    (
        "quarter_car_onoff",
        include_str!("../../models/quarter_car_onoff.bg"),
    ),
    (
        "quarter_car_rs",
        include_str!("../../models/quarter_car_rs.bg"),
    ),
    ("rlc", include_str!("../../models/rlc.bg")),
    ("sdof_passive", include_str!("../../models/sdof_passive.bg")),
    (
        "sdof_semiactive",
        include_str!("../../models/sdof_semiactive.bg"),
    ),
    ("sdof_skyhook", include_str!("../../models/sdof_skyhook.bg")),
];

/// The text of the bundled model `name` (file stem), if there is one.
pub fn model_source(name: &str) -> Option<&'static str> {
    MODELS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// A reproducible state vector with entries in [-1, 1), scaled per entry by `scale`.
pub fn random_state(n: usize, seed: u64, scale: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut rng = fastrand::Rng::with_seed(seed);
    (0..n).map(|i| (2.0 * rng.f64() - 1.0) * scale(i)).collect()
}
