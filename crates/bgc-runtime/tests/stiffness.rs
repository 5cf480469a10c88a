//! Dopri5's stiffness report (`Stats::stiff_at`) on y' = −λy, y(0) = 1, over [0, 1].
//!
//! For a scalar linear ODE Hairer's estimate is exact: k7 − k6 = −λ(x_new − stage6), so
//! h‖k7 − k6‖/‖x_new − stage6‖ = hλ, and the test counts the steps with hλ ≥ 3.25.

mod common;

use bgc_runtime::{SolverKind, simulate};
use common::{Linear, options};
use nalgebra::DMatrix;

fn decay(lambda: f64, solver: SolverKind) -> bgc_runtime::Trace {
    let mut sys = Linear::new(
        DMatrix::from_element(1, 1, -lambda),
        vec![0.0],
        vec![1.0],
        false,
    );
    simulate(&mut sys, &options(solver, 1.0, 1e-6, 1e-9), &mut |_| {})
}

#[test]
fn a_fast_decay_is_reported_stiff_early() {
    let lambda = 1e6;
    let trace = decay(lambda, SolverKind::Dopri5);
    assert_eq!(trace.status, Ok(()));
    let at = trace.stats.stiff_at.expect("λ = 1e6 is stiff for Dopri5");
    // It fires at the end of the 15th step with hλ ≥ 3.25, so no earlier than
    // 15 · 3.25/λ ≈ 4.9e-5 s. The steps follow the transient e^{−λt} until it is
    // below atol = 1e-9 (ln(1e9)/λ ≈ 2.1e-5 s, a few more steps to reach 1e-10);
    // then the controller hunts around the stability limit, hλ between about 3 and
    // 4.4, and only the steps above 3.25 count. Fewer than 6 uncounted steps in a row
    // keep the count, so at most 15 + 14 · 5 = 85 steps of at most 4.4/λ follow:
    // 3.0e-5 + 85 · 4.4e-6 ≈ 4e-4 s at the latest.
    assert!(at >= 15.0 * 3.25 / lambda, "fired at {at:e}");
    assert!(at < 4e-4, "fired at {at:e}");
    // Held at h ≈ 3.3e-6 over the rest of the second: about 3e5 steps, all but the
    // ~100 before `at` in the stiff stretch, so the stiffness is reported as costly.
    let s = &trace.stats;
    assert!(s.steps > 250_000, "{s:?}");
    assert!(s.stiff_steps > s.steps - 200, "{s:?}");
    assert_eq!(s.costly_stiffness(), Some(at));
}

#[test]
fn stiffness_is_costly_when_it_took_half_the_steps() {
    // The bicycle's numbers: the test fires at 11.9 s of 15, once the ride has settled,
    // and 467 of its 4179 steps follow: not worth a warning.
    let settled = bgc_runtime::Stats {
        steps: 4179,
        stiff_at: Some(11.9),
        stiff_steps: 467,
        ..Default::default()
    };
    assert_eq!(settled.costly_stiffness(), None);
    let half = bgc_runtime::Stats {
        stiff_steps: 2090,
        ..settled.clone()
    };
    assert_eq!(half.costly_stiffness(), Some(11.9));
}

#[test]
fn a_slow_decay_is_not_reported() {
    // hλ ≥ 3.25 would need h ≥ 3.25 s, longer than the whole run.
    let trace = decay(1.0, SolverKind::Dopri5);
    assert_eq!(trace.status, Ok(()));
    assert_eq!(trace.stats.stiff_at, None);
}

#[test]
fn only_dopri5_reports_stiffness() {
    // Auto acts on the test (it switches to Radau5 there) and Radau5 has none; their
    // step counts show the problem was stiff all the same.
    for solver in [SolverKind::Auto, SolverKind::Radau5] {
        let trace = decay(1e6, solver);
        assert_eq!(trace.status, Ok(()), "{solver:?}");
        assert_eq!(trace.stats.stiff_at, None, "{solver:?}");
        assert!(trace.stats.steps < 1000, "{solver:?}: {:?}", trace.stats);
    }
}
