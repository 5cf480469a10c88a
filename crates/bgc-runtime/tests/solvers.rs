//! Every solver against closed forms: exponential decay, a 2-DOF mass–spring–damper
//! (matrix exponential), a DC motor's step response (two real poles), and a stiff
//! linear system where the implicit methods need far fewer steps than Dopri5.

mod common;

use bgc_runtime::{Options, SolverKind, simulate};
use common::{ALL_SOLVERS, Linear, options};
use nalgebra::{DMatrix, DVector};

#[test]
fn exponential_decay_matches_exp_for_every_solver() {
    let k = 2.0;
    for solver in ALL_SOLVERS {
        for with_jacobian in [true, false] {
            let mut sys = Linear::new(
                DMatrix::from_element(1, 1, -k),
                vec![0.0],
                vec![1.0],
                with_jacobian,
            );
            // Rosenbrock 2(3) propagates its 2nd-order solution and controls the error per
            // step, so ~3500 local errors of 5e-12 add up to 1.8e-8 at rtol 1e-10: it gets
            // a tenfold tighter rtol to meet the same 1e-8 bound.
            let rtol = if solver == SolverKind::Rosenbrock23 {
                1e-11
            } else {
                1e-10
            };
            let trace = simulate(&mut sys, &options(solver, 2.0, rtol, 1e-12), &mut |_| {});
            assert_eq!(trace.status, Ok(()), "{solver:?}");
            assert!(trace.len() > 2);
            assert_eq!(
                *trace.t.last().unwrap(),
                2.0,
                "{solver:?} ends exactly at t_end"
            );
            for (i, &t) in trace.t.iter().enumerate() {
                let exact = (-k * t).exp();
                let err = (trace.row(i)[0] - exact).abs();
                assert!(err < 1e-8, "{solver:?} at t = {t}: error {err:e}");
            }
        }
    }
}

#[test]
fn grid_output_lands_on_exact_multiples_and_t_end() {
    let mut sys = Linear::new(
        DMatrix::from_element(1, 1, -1.0),
        vec![0.0],
        vec![1.0],
        false,
    );
    let opts = Options {
        t_end: 1.05,
        interval: Some(0.1),
        rtol: 1e-10,
        atol: 1e-12,
        ..Options::default()
    };
    let trace = simulate(&mut sys, &opts, &mut |_| {});
    assert_eq!(trace.len(), 12, "0, 0.1, …, 1.0 and 1.05");
    for k in 0..11 {
        assert_eq!(trace.t[k], k as f64 * 0.1);
        assert!(
            (trace.row(k)[0] - (-trace.t[k]).exp()).abs() < 1e-9,
            "dense output at {}",
            trace.t[k]
        );
    }
    assert_eq!(trace.t[11], 1.05);
}

/// Two masses: m1 tied to the wall by k1, c1; m2 tied to m1 by k2, c2.
fn two_mass_matrix() -> DMatrix<f64> {
    let (m1, m2, k1, k2, c1, c2) = (1.0, 2.0, 4.0, 3.0, 0.3, 0.2);
    // States: x1, v1, x2, v2.
    DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            1.0,
            0.0,
            0.0, //
            -(k1 + k2) / m1,
            -(c1 + c2) / m1,
            k2 / m1,
            c2 / m1, //
            0.0,
            0.0,
            0.0,
            1.0, //
            k2 / m2,
            c2 / m2,
            -k2 / m2,
            -c2 / m2,
        ],
    )
}

#[test]
fn two_dof_mass_spring_damper_matches_matrix_exponential() {
    let a = two_mass_matrix();
    let x0 = DVector::from_vec(vec![1.0, 0.0, -0.5, 0.2]);
    for solver in [SolverKind::Dopri5, SolverKind::Radau5, SolverKind::Rk4] {
        let mut sys = Linear::new(a.clone(), vec![0.0; 4], x0.as_slice().to_vec(), true);
        let opts = Options {
            interval: Some(0.25),
            ..options(solver, 5.0, 1e-11, 1e-13)
        };
        let trace = simulate(&mut sys, &opts, &mut |_| {});
        assert_eq!(trace.status, Ok(()));
        assert_eq!(trace.len(), 21);
        for i in 0..trace.len() {
            let exact = (&a * trace.t[i]).exp() * &x0;
            for j in 0..4 {
                let err = (trace.row(i)[j] - exact[j]).abs();
                assert!(
                    err < 1e-8,
                    "{solver:?} state {j} at t = {}: error {err:e}",
                    trace.t[i]
                );
            }
        }
    }
}

#[test]
fn dc_motor_speed_matches_two_pole_step_response() {
    let (j, b, k, r, l, v): (f64, f64, f64, f64, f64, f64) = (0.01, 0.1, 0.01, 1.0, 0.5, 1.0);
    // States i, ω:  L di/dt = V − R i − K ω,  J dω/dt = K i − b ω.
    let a = DMatrix::from_row_slice(2, 2, &[-r / l, -k / l, k / j, -b / j]);
    // Poles: roots of s² − tr s + det = 0 (both real here).
    let (tr, det) = (-r / l - b / j, (r / l) * (b / j) + (k / l) * (k / j));
    let disc = (tr * tr / 4.0 - det).sqrt();
    let (p1, p2) = (tr / 2.0 + disc, tr / 2.0 - disc);
    let omega_ss = k * v / (r * b + k * k);
    // ω(0) = ω'(0) = 0 and no zeros: ω = ω_ss (1 + (p2 e^{p1 t} − p1 e^{p2 t}) / (p1 − p2)).
    let omega = |t: f64| omega_ss * (1.0 + (p2 * (p1 * t).exp() - p1 * (p2 * t).exp()) / (p1 - p2));
    for solver in [
        SolverKind::Dopri5,
        SolverKind::Rosenbrock23,
        SolverKind::Radau5,
        SolverKind::Auto,
    ] {
        let mut sys = Linear::new(a.clone(), vec![v / l, 0.0], vec![0.0, 0.0], true);
        let opts = Options {
            interval: Some(0.1),
            ..options(solver, 3.0, 1e-9, 1e-12)
        };
        let trace = simulate(&mut sys, &opts, &mut |_| {});
        assert_eq!(trace.status, Ok(()));
        for &t in &[0.1, 0.3, 0.5, 1.0, 2.0, 3.0] {
            let row = common::row_at(&trace, t);
            assert!((trace.t[row] - t).abs() < 1e-12);
            let err = (trace.row(row)[1] - omega(t)).abs();
            assert!(err < 1e-6, "{solver:?} ω({t}) off by {err:e}");
        }
    }
}

/// x1' = −1e6 (x1 − cos t) − sin t has x1 = cos t + (x1(0) − 1) e^{−1e6 t}; x2' = −x2.
fn stiff_steps(solver: SolverKind) -> (u64, f64, f64) {
    let mut sys = common::Switched {
        x0: vec![2.0, 1.0],
        modes: vec![],
        rhs: |t: f64, x: &[f64], _m: &[bool], dx: &mut [f64]| {
            dx[0] = -1e6 * (x[0] - t.cos()) - t.sin();
            dx[1] = -x[1];
        },
        guards: |_t: f64, _x: &[f64], _m: &[bool], _g: &mut [f64]| {},
        on_event: common::flip_modes,
        time_events: vec![],
    };
    let trace = simulate(&mut sys, &options(solver, 0.2, 1e-6, 1e-9), &mut |_| {});
    assert_eq!(trace.status, Ok(()), "{solver:?}");
    let last = trace.len() - 1;
    let t = trace.t[last];
    let err0 = (trace.row(last)[0] - (t.cos() + (-1e6 * t).exp())).abs();
    let err1 = (trace.row(last)[1] - (-t).exp()).abs();
    (trace.stats.steps, err0, err1)
}

#[test]
fn stiff_methods_need_far_fewer_steps_than_dopri5() {
    let (dopri, e0, e1) = stiff_steps(SolverKind::Dopri5);
    assert!(e0 < 1e-5 && e1 < 1e-5);
    for solver in [
        SolverKind::Rosenbrock23,
        SolverKind::Radau5,
        SolverKind::Auto,
    ] {
        let (steps, e0, e1) = stiff_steps(solver);
        eprintln!("stiff pair: {solver:?} {steps} steps vs Dopri5 {dopri}");
        assert!(e0 < 1e-5 && e1 < 1e-5, "{solver:?}: errors {e0:e}, {e1:e}");
        assert!(
            steps * 10 < dopri,
            "{solver:?}: {steps} steps vs Dopri5's {dopri}"
        );
    }
}

#[test]
fn simulate_accepts_a_trait_object() {
    // The interpreter hands the runtime a `dyn System`.
    let mut sys = Linear::new(
        DMatrix::from_element(1, 1, -1.0),
        vec![0.0],
        vec![3.0],
        false,
    );
    let dynamic: &mut dyn bgc_runtime::System = &mut sys;
    let opts = Options {
        interval: Some(0.5),
        rtol: 1e-10,
        atol: 1e-12,
        ..Options::default()
    };
    let trace = simulate(dynamic, &opts, &mut |_| {});
    assert_eq!(trace.t, vec![0.0, 0.5, 1.0]);
    assert!((trace.row(2)[0] - 3.0 * (-1.0_f64).exp()).abs() < 1e-9);
}

#[test]
fn max_step_bounds_every_step_of_every_method() {
    for solver in ALL_SOLVERS {
        let mut sys = Linear::new(
            DMatrix::from_element(1, 1, -1.0),
            vec![0.0],
            vec![1.0],
            false,
        );
        let opts = Options {
            max_step: Some(0.07),
            ..options(solver, 1.0, 1e-3, 1e-6)
        };
        let trace = simulate(&mut sys, &opts, &mut |_| {});
        assert_eq!(trace.status, Ok(()));
        // Without events, rows are the accepted steps: ⌈1 / 0.07⌉ = 15 at least.
        assert!(
            trace.stats.steps >= 15,
            "{solver:?}: {} steps",
            trace.stats.steps
        );
        for pair in trace.t.windows(2) {
            assert!(
                pair[1] - pair[0] <= 0.07 + 1e-15,
                "{solver:?}: step {}",
                pair[1] - pair[0]
            );
        }
    }
}
