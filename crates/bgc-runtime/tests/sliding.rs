//! Chattering: a relay that must slide on x = 0 (Filippov), one whose sliding ends
//! where the closed form says, and one that cannot slide and must be reported.

mod common;

use bgc_runtime::{Crossing, SimError, SolverKind, simulate};
use common::{Switched, flip_modes, options};

/// Root of a monotone function on [lo, hi] by bisection (independent of the runtime).
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) > 0.0) == (f(hi) > 0.0) {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn relay_slides_on_the_switching_surface() {
    // x' = −sign(x) + 0.5 sin t from x = 1: reaches 0 when t − 0.5(1 − cos t) = 1, then
    // both sides point at x = 0 (f⁺ = −1 + 0.5 sin t < 0 < f⁻ = 1 + 0.5 sin t), so it
    // slides with α = (1 + 0.5 sin t)/2 and x' = 0.
    for solver in [
        SolverKind::Dopri5,
        SolverKind::Radau5,
        SolverKind::Rosenbrock23,
        SolverKind::Rk4,
        SolverKind::Auto,
    ] {
        let mut sys = Switched {
            x0: vec![1.0],
            modes: vec![false],
            rhs: |t: f64, _x: &[f64], m: &[bool], dx: &mut [f64]| {
                dx[0] = if m[0] { -1.0 } else { 1.0 } + 0.5 * t.sin();
            },
            guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = x[0],
            on_event: flip_modes,
            time_events: vec![],
        };
        let t_end = 3.0;
        // Rosenbrock 2(3)'s local errors (h³g''/24 here) all share a sign and add up:
        // it needs a tighter rtol for the same 1e-7 on the reaching time.
        let rtol = if solver == SolverKind::Rosenbrock23 {
            1e-10
        } else {
            1e-8
        };
        let trace = simulate(&mut sys, &options(solver, t_end, rtol, 1e-12), &mut |_| {});
        assert_eq!(trace.status, Ok(()), "{solver:?}");
        let reach = bisect(|t| t - 0.5 * (1.0 - t.cos()) - 1.0, 0.0, 3.0);
        assert!(
            (trace.events[0].t - reach).abs() < 1e-7,
            "{solver:?}: reaches 0 at {}",
            trace.events[0].t
        );
        assert!(trace.stats.sliding_time > 0.0);
        assert!(
            (trace.stats.sliding_time - (t_end - reach)).abs() < 1e-6,
            "{solver:?}: sliding for {} instead of {}",
            trace.stats.sliding_time,
            t_end - reach
        );
        for i in 0..trace.len() {
            if trace.t[i] > reach + 1e-6 {
                assert!(
                    trace.row(i)[0].abs() < 1e-9,
                    "{solver:?}: x({}) = {}",
                    trace.t[i],
                    trace.row(i)[0]
                );
            }
        }
        assert!(
            trace.stats.events <= 60,
            "{solver:?}: {} events",
            trace.stats.events
        );
    }
}

#[test]
fn sliding_ends_when_alpha_leaves_the_unit_interval() {
    // x' = −sign(x) + 2 sin t from x = 0.1: slides on x = 0 while |2 sin t| < 1. The
    // motion reaches 0 before t = π/6 (where 2 sin t = 1) and leaves upward there
    // (α → 1: f⁺ = −1 + 2 sin t turns positive).
    let mut sys = Switched {
        x0: vec![0.1],
        modes: vec![false],
        rhs: |t: f64, _x: &[f64], m: &[bool], dx: &mut [f64]| {
            dx[0] = if m[0] { -1.0 } else { 1.0 } + 2.0 * t.sin();
        },
        guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = x[0],
        on_event: flip_modes,
        time_events: vec![],
    };
    let trace = simulate(
        &mut sys,
        &options(SolverKind::Dopri5, 1.0, 1e-10, 1e-12),
        &mut |_| {},
    );
    assert_eq!(trace.status, Ok(()));
    // Reaches 0 when 0.1 − t + 2(1 − cos t) = 0.
    let reach = bisect(|t| 0.1 - t + 2.0 * (1.0 - t.cos()), 0.0, 0.5);
    let leave = std::f64::consts::PI / 6.0;
    assert!(reach < leave);
    assert!(
        (trace.stats.sliding_time - (leave - reach)).abs() < 1e-6,
        "slid {}",
        trace.stats.sliding_time
    );
    // Afterwards x' = −1 + 2 sin t: x(1) = −(1 − π/6) + 2(cos(π/6) − cos 1).
    let exact = -(1.0 - leave) + 2.0 * (leave.cos() - 1.0_f64.cos());
    let last = trace.len() - 1;
    assert!(
        (trace.row(last)[0] - exact).abs() < 1e-6,
        "x(1) = {} vs {exact}",
        trace.row(last)[0]
    );
}

#[test]
fn chatter_without_sliding_motion_is_reported_with_rows_kept() {
    // x' = −1 on both sides, and each crossing resets x to 1e-9 above the surface: the
    // guard fires every 1e-9 s and no sliding motion exists (both fields point down).
    let mut sys = Switched {
        x0: vec![1.0],
        modes: vec![false],
        rhs: |_t: f64, _x: &[f64], _m: &[bool], dx: &mut [f64]| dx[0] = -1.0,
        guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = x[0],
        on_event: |_t: f64, x: &mut [f64], _m: &mut [bool], _c: &[Crossing]| x[0] = 1e-9,
        time_events: vec![],
    };
    let trace = simulate(
        &mut sys,
        &options(SolverKind::Dopri5, 2.0, 1e-8, 1e-12),
        &mut |_| {},
    );
    match trace.status {
        Err(SimError::Chattering {
            root,
            t,
            count,
            window,
        }) => {
            assert_eq!(root, 0);
            assert!((t - 1.0).abs() < 1e-6, "reported at {t}");
            assert_eq!(count, 50);
            assert!(window <= 2e-6, "window {window}");
        }
        ref other => panic!("expected chattering, got {other:?}"),
    }
    assert!(trace.len() > 50, "the rows up to the chattering are kept");
    assert!((trace.t.last().unwrap() - 1.0).abs() < 1e-6);
}
