//! How runs end early: a NaN derivative (with its index), max_steps, cancel, timeout;
//! in every case the rows computed so far are kept.

mod common;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use bgc_runtime::{Options, SimError, SolverKind, simulate};
use common::{Switched, flip_modes, options};
use nalgebra::DMatrix;

fn sqrt_of_falling_state() -> impl bgc_runtime::System {
    // x' = −1 from 1, y' = √x: y's derivative is NaN once x < 0, i.e. after t = 1.
    Switched {
        x0: vec![1.0, 0.0],
        modes: vec![],
        rhs: |_t: f64, x: &[f64], _m: &[bool], dx: &mut [f64]| {
            dx[0] = -1.0;
            dx[1] = x[0].sqrt();
        },
        guards: |_t: f64, _x: &[f64], _m: &[bool], _g: &mut [f64]| {},
        on_event: flip_modes,
        time_events: vec![],
    }
}

#[test]
fn nan_derivative_names_its_state_and_keeps_rows() {
    for solver in [
        SolverKind::Dopri5,
        SolverKind::Rosenbrock23,
        SolverKind::Radau5,
        SolverKind::Rk4,
    ] {
        let mut sys = sqrt_of_falling_state();
        let trace = simulate(&mut sys, &options(solver, 2.0, 1e-6, 1e-9), &mut |_| {});
        match trace.status {
            Err(SimError::NonFiniteDerivative { state, value, t }) => {
                assert_eq!(state, 1, "{solver:?}");
                assert!(value.is_nan());
                // RK4 steps by 1e-3, so it meets the NaN within one step after t = 1.
                assert!((t - 1.0).abs() <= 1.1e-3, "{solver:?}: reported at {t}");
            }
            ref other => panic!("{solver:?}: expected NonFiniteDerivative, got {other:?}"),
        }
        assert!(trace.len() > 2);
        assert!(*trace.t.last().unwrap() <= 1.0 + 1e-12);
        // y = ∫√(1 − t) = (2/3)(1 − (1 − t)^{3/2}) on the rows kept.
        for i in 0..trace.len() {
            let t = trace.t[i];
            let exact = 2.0 / 3.0 * (1.0 - (1.0 - t).max(0.0).powf(1.5));
            assert!((trace.row(i)[1] - exact).abs() < 1e-3, "{solver:?}: y({t})");
        }
    }
}

fn decay() -> common::Linear {
    common::Linear::new(
        DMatrix::from_element(1, 1, -1.0),
        vec![0.0],
        vec![1.0],
        false,
    )
}

#[test]
fn max_steps_stops_the_run_with_rows_kept() {
    let mut sys = decay();
    let opts = Options {
        max_steps: 10,
        max_step: Some(0.01),
        ..Options::default()
    };
    let trace = simulate(&mut sys, &opts, &mut |_| {});
    assert!(
        matches!(trace.status, Err(SimError::MaxSteps { max_steps: 10, .. })),
        "{:?}",
        trace.status
    );
    assert_eq!(trace.stats.steps + trace.stats.rejected, 10);
    assert_eq!(trace.len() as u64, 1 + trace.stats.steps);
}

#[test]
fn cancel_flag_is_checked_every_step() {
    // RK4 with 1e-4 steps over [0, 1]: the progress callback (every 1000 steps) raises
    // the flag, and the run stops at the very next step, near t = 0.1.
    let mut sys = decay();
    let cancel = Arc::new(AtomicBool::new(false));
    let opts = Options {
        solver: SolverKind::Rk4,
        max_step: Some(1e-4),
        cancel: Some(cancel.clone()),
        ..Options::default()
    };
    let mut calls = 0;
    let trace = simulate(&mut sys, &opts, &mut |_| {
        calls += 1;
        cancel.store(true, Ordering::Relaxed);
    });
    assert_eq!(calls, 1);
    match trace.status {
        Err(SimError::Cancelled { t }) => assert!((t - 0.1).abs() < 1e-9, "cancelled at {t}"),
        ref other => panic!("expected Cancelled, got {other:?}"),
    }
    assert_eq!(trace.len(), 1001);
    assert!((trace.row(1000)[0] - (-0.1_f64).exp()).abs() < 1e-12);
}

#[test]
fn zero_timeout_stops_before_the_first_step() {
    let mut sys = decay();
    let opts = Options {
        timeout: Some(Duration::ZERO),
        ..Options::default()
    };
    let trace = simulate(&mut sys, &opts, &mut |_| {});
    assert_eq!(trace.status, Err(SimError::Timeout { t: 0.0 }));
    assert_eq!(trace.len(), 1, "the initial row is kept");
}
