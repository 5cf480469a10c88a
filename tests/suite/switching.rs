//! Relations against hand-derived switching: a relation whose guard sits at zero when
//! the run starts takes the truth of the side the guard leaves to.

use bgc_cli::args::SolverArgs;

use crate::closed_form::{build_model, column, simulate};

/// Largest |simulated − exact| of output `name` over the run.
fn worst_error(model: &str, name: &str, exact: impl Fn(f64) -> f64) -> f64 {
    let system = build_model(model);
    let trace = simulate(&system, &[], &SolverArgs::default());
    let values = column(&trace, &system, name);
    trace
        .t
        .iter()
        .zip(&values)
        .map(|(&t, &v)| (v - exact(t)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_relation_false_at_rest_turns_true_as_the_body_moves_off() {
    // m v' = −1 − 10 v from rest (the `f < 0` branch): v = −0.1 (1 − e^{−10t}).
    let worst = worst_error("tests/data/switching/rest_start_relation.bg", "v", |t| {
        -0.1 * (1.0 - (-10.0 * t).exp())
    });
    assert!(worst < 1e-8, "max |v − closed form| = {worst}");
}
