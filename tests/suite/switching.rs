//! Relations, `sign()`, `floor()` and `ceil()` against hand-derived switching: a
//! relation whose guard sits at zero when the run starts takes the truth of the side
//! the guard leaves to, a Coulomb law written with `sign()` switches at events and
//! sticks (Filippov), and a staircase of `floor`/`ceil` steps at events on its integers.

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

/// `|t − nearest integer|` of every recorded event, and how many there were.
fn event_offsets(trace: &bgc_runtime::Trace, targets: &[f64]) -> Vec<f64> {
    trace
        .events
        .iter()
        .map(|e| {
            targets
                .iter()
                .map(|&target| (e.t - target).abs())
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

#[test]
fn floor_of_time_steps_at_events_on_the_integers() {
    // i = floor(t) into c = 1: q = n(n − 1)/2 + n (t − n), n = floor(t).
    let model = "tests/data/switching/floor_staircase.bg";
    let system = build_model(model);
    assert_eq!(system.helds.len(), 1, "floor(t) is held between events");
    let trace = simulate(&system, &[], &SolverArgs::default());
    let (q, i) = (column(&trace, &system, "q"), column(&trace, &system, "i"));
    assert_eq!(trace.len(), 37, "every row of the 0.125 s grid over 4.5 s");
    for ((&t, &q), &i) in trace.t.iter().zip(&q).zip(&i) {
        let n = t.floor();
        let exact = n * (n - 1.0) / 2.0 + n * (t - n);
        assert!((q - exact).abs() < 1e-9, "q({t}) = {q} vs {exact}");
        // On an integer the row is the one before the event, the step still to come.
        if t != n {
            assert_eq!(i, n, "i({t})");
        }
    }
    assert!((q[36] - 8.0).abs() < 1e-9, "q(4.5) = {}", q[36]);
    // One event per step of the staircase, each on its integer.
    let offsets = event_offsets(&trace, &[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(offsets.len(), 4, "events: {:?}", trace.events);
    for (e, offset) in trace.events.iter().zip(&offsets) {
        assert!(*offset < 1e-9, "an event at t = {}", e.t);
    }
    let mut times: Vec<f64> = trace.events.iter().map(|e| e.t.round()).collect();
    times.dedup();
    assert_eq!(times, [1.0, 2.0, 3.0, 4.0]);
}

#[test]
fn ceil_and_floor_of_a_falling_state_step_down_at_events() {
    // q' = −ceil(q) from 2.5: slopes −3, −2, −1, switching where q reaches 2 (t = 1/6)
    // and 1 (t = 2/3); floor(q) steps down at the same instants.
    let model = "tests/data/switching/ceil_discharge.bg";
    let system = build_model(model);
    assert_eq!(system.helds.len(), 2, "ceil(q) and floor(q), each held");
    let trace = simulate(&system, &[], &SolverArgs::default());
    let (t1, t2) = (1.0 / 6.0, 2.0 / 3.0);
    let exact = |t: f64| {
        if t <= t1 {
            2.5 - 3.0 * t
        } else if t <= t2 {
            2.0 - 2.0 * (t - t1)
        } else {
            1.0 - (t - t2)
        }
    };
    let (q, level) = (
        column(&trace, &system, "q"),
        column(&trace, &system, "level"),
    );
    assert_eq!(trace.len(), 13, "every row of the 0.125 s grid over 1.5 s");
    for ((&t, &q), &level) in trace.t.iter().zip(&q).zip(&level) {
        assert!((q - exact(t)).abs() < 1e-9, "q({t}) = {q} vs {}", exact(t));
        assert_eq!(level, exact(t).floor(), "level({t})");
    }
    assert!((q[12] - 1.0 / 6.0).abs() < 1e-9, "q(1.5) = {}", q[12]);
    // ceil's and floor's relations cross together, twice.
    let offsets = event_offsets(&trace, &[t1, t2]);
    assert_eq!(offsets.len(), 4, "events: {:?}", trace.events);
    for (e, offset) in trace.events.iter().zip(&offsets) {
        assert!(*offset < 1e-9, "an event at t = {}", e.t);
        assert!(!e.rising, "q only falls: {e:?}");
    }
}

#[test]
fn a_relay_made_with_floor_slides_where_it_steps() {
    // q' = 1 − 2·floor(q) from 0.5: q = 0.5 + t until t = 0.5, then q = 1 (Filippov).
    let model = "tests/data/switching/floor_relay.bg";
    let system = build_model(model);
    let trace = simulate(&system, &[], &SolverArgs::default());
    assert_eq!(trace.len(), 17, "every row of the 0.125 s grid over 2 s");
    let q = column(&trace, &system, "q");
    for (&t, &q) in trace.t.iter().zip(&q) {
        let exact = (0.5 + t).min(1.0);
        assert!((q - exact).abs() < 1e-8, "q({t}) = {q} vs {exact}");
    }
    // It slid from the first switch at t = 0.5 to the end.
    let sliding = trace.stats.sliding_time;
    assert!((sliding - 1.5).abs() < 1e-6, "slid for {sliding} s");
}

#[test]
fn floor_under_noevent_or_of_a_constant_holds_nothing() {
    let helds = |law: &str| {
        let text =
            format!("model M {{ param k = 2.5; Sf src (f = {law}); C cap (c = 1); src -> cap; }}");
        let compiled = bgc_tests::compile::compile_text(&text);
        let system = compiled
            .system
            .unwrap_or_else(|| panic!("{:?}", compiled.diags));
        (system.helds.len(), system.relations.len())
    };
    assert_eq!(helds("floor(t) + ceil(t)"), (2, 6));
    // One held value per distinct call: the same floor twice is one.
    assert_eq!(helds("floor(t) * floor(t)"), (1, 3));
    assert_eq!(helds("noevent(floor(t))"), (0, 0));
    assert_eq!(helds("floor(k) * t"), (0, 0));
}

/// A time event on the output grid: the row at the instant holds the values after the
/// switch (as a relation like `t >= 0.5` has it at t = 0.5, and as Modelica's result
/// files do), on both the interpreter and the generated code's runtime.
#[test]
fn a_row_at_a_time_event_on_the_grid_holds_the_values_after_it() {
    let system = build_model("tests/data/switching/grid_event_row.bg");
    let trace = simulate(&system, &[], &SolverArgs::default());
    assert_eq!(
        trace.t,
        vec![0.0, 0.25, 0.5, 0.75, 1.0],
        "one row per grid instant"
    );
    let (e, i, q) = (
        column(&trace, &system, "e"),
        column(&trace, &system, "i"),
        column(&trace, &system, "q"),
    );
    assert_eq!(e, vec![0.0, 0.0, 1.0, 1.0, 1.0]);
    // i = e − q/c: 1 A just after the switch, when the capacitor is still empty.
    assert!((i[2] - 1.0).abs() < 1e-12, "i(0.5) = {}", i[2]);
    for (k, &t) in trace.t.iter().enumerate() {
        let exact = if t < 0.5 {
            0.0
        } else {
            1.0 - (-(t - 0.5)).exp()
        };
        assert!(
            (q[k] - exact).abs() < 1e-8,
            "q({t}) = {}, exact {exact}",
            q[k]
        );
    }
}
