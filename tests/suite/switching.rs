//! Relations and `sign()` against hand-derived switching: a relation whose guard sits at
//! zero when the run starts takes the truth of the side the guard leaves to, and a
//! Coulomb law written with `sign()` switches at events and sticks (Filippov).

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

#[test]
fn sign_of_a_velocity_leaving_zero_takes_its_new_side() {
    // Damper (2 + sign f)·f = f backwards: v = −(1 − e^{−t}) from rest under −1 N.
    let worst = worst_error("tests/data/switching/rest_start_sign.bg", "v", |t| {
        -(1.0 - (-t).exp())
    });
    assert!(worst < 1e-8, "max |v − closed form| = {worst}");
}

#[test]
fn coulomb_friction_through_sign_stops_and_sticks() {
    // v' = (0.2 − 0.5)/1 until v = 0 at t* = 10/3, x* = 5/3; then stuck (|0.2| < 0.5).
    let model = "tests/data/switching/coulomb_sign.bg";
    let system = build_model(model);
    let trace = simulate(&system, &[], &SolverArgs::default());
    assert!(!trace.events.is_empty(), "sign() switched at no event");
    assert!(
        trace.len() == 601,
        "every row of the 0.01 s grid over 6 s: {}",
        trace.len()
    );
    let stop = 1.0 / 0.3;
    let (v, x) = (column(&trace, &system, "v"), column(&trace, &system, "x"));
    for ((&t, &v), &x) in trace.t.iter().zip(&v).zip(&x) {
        let (v_exact, x_exact) = if t < stop {
            (1.0 - 0.3 * t, t - 0.15 * t * t)
        } else {
            (0.0, 1.0 / 0.6)
        };
        assert!((v - v_exact).abs() < 1e-8, "v({t}) = {v} vs {v_exact}");
        assert!((x - x_exact).abs() < 1e-8, "x({t}) = {x} vs {x_exact}");
    }
}

#[test]
fn a_loop_whose_condition_reads_its_unknown_takes_the_branch_of_the_solution() {
    // k = 3 while f < 0: v_C = −(1 − e^{−t/3}) (the f ≥ 0 branch would give e^{−t}).
    let worst = worst_error("tests/data/switching/kink_loop.bg", "vc", |t| {
        -(1.0 - (-t / 3.0).exp())
    });
    assert!(worst < 1e-8, "max |v_C − closed form| = {worst}");
}
