//! Located events against closed-form switch times: a mode change at x = 0.5, the
//! zeros of cos t, a bouncing ball whose guard is reset to exactly 0, a 3 ms excursion
//! inside a 10 ms step (centred, and off-centre sinusoidal ones), a 50 ms pulse at t = 5 after a long rest, and a guard hovering
//! at round-off.

mod common;

use bgc_runtime::{Options, SolverKind, simulate};
use common::{Switched, flip_modes, options};
use std::f64::consts::PI;

#[test]
fn mode_switch_at_half_is_located_to_1e_9() {
    for solver in [
        SolverKind::Dopri5,
        SolverKind::Rosenbrock23,
        SolverKind::Radau5,
        SolverKind::Rk4,
    ] {
        // x' = −1 while x > 0.5, then −2: from x0 = 1 the switch is at t = 0.5 exactly.
        let mut sys = Switched {
            x0: vec![1.0],
            modes: vec![false],
            rhs: |_t: f64, _x: &[f64], m: &[bool], dx: &mut [f64]| {
                dx[0] = if m[0] { -1.0 } else { -2.0 }
            },
            guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = x[0] - 0.5,
            on_event: flip_modes,
            time_events: vec![],
        };
        let opts = Options {
            max_step: Some(0.03),
            ..options(solver, 1.0, 1e-8, 1e-10)
        };
        let trace = simulate(&mut sys, &opts, &mut |_| {});
        assert_eq!(trace.status, Ok(()));
        assert_eq!(trace.events.len(), 1, "{solver:?}");
        let event = trace.events[0];
        assert!(
            (event.t - 0.5).abs() < 1e-9,
            "{solver:?}: switch at {}",
            event.t
        );
        assert!(!event.rising);
        // x(1) = 0.5 − 2 · 0.5.
        let last = trace.len() - 1;
        assert!(
            (trace.row(last)[0] + 0.5).abs() < 1e-8,
            "{solver:?}: x(1) = {}",
            trace.row(last)[0]
        );
        // The event instant appears twice (before and after the switch).
        let at_event = trace.t.iter().filter(|&&t| t == event.t).count();
        assert_eq!(at_event, 2);
    }
}

#[test]
fn harmonic_oscillator_zero_crossings_at_half_pi_plus_k_pi() {
    for solver in [SolverKind::Dopri5, SolverKind::Radau5] {
        // x'' = −x from x = 1: x = cos t, zero at π/2 + kπ; the mode does not feed back.
        let mut sys = Switched {
            x0: vec![1.0, 0.0],
            modes: vec![false],
            rhs: |_t: f64, x: &[f64], _m: &[bool], dx: &mut [f64]| {
                dx[0] = x[1];
                dx[1] = -x[0];
            },
            guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = x[0],
            on_event: flip_modes,
            time_events: vec![],
        };
        let trace = simulate(&mut sys, &options(solver, 10.0, 1e-12, 1e-14), &mut |_| {});
        assert_eq!(trace.status, Ok(()));
        assert_eq!(
            trace.events.len(),
            3,
            "{solver:?}: zeros at 1.57, 4.71, 7.85"
        );
        for (k, event) in trace.events.iter().enumerate() {
            let exact = PI / 2.0 + k as f64 * PI;
            assert!(
                (event.t - exact).abs() < 1e-9,
                "{solver:?} zero {k} at {} vs {exact}",
                event.t
            );
            assert_eq!(event.rising, k % 2 == 1);
        }
    }
}

#[test]
fn bouncing_ball_guard_reset_to_zero_does_not_refire() {
    // Height h, velocity v; at h = 0 falling, h := 0 exactly and v := −e v. From rest at
    // h = 1 the impacts are at t1 = √(2/g), then t1 + 2e·t1, then + 2e²·t1.
    let (grav, e): (f64, f64) = (9.81, 0.5);
    let t1 = (2.0 / grav).sqrt();
    let impacts = [t1, t1 + 2.0 * e * t1, t1 + 2.0 * e * t1 + 2.0 * e * e * t1];
    let mut spurious = 0;
    let mut sys = Switched {
        x0: vec![1.0, 0.0],
        modes: vec![false],
        rhs: |_t: f64, x: &[f64], _m: &[bool], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -grav;
        },
        guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = x[0],
        on_event: |_t: f64, x: &mut [f64], _m: &mut [bool], crossings: &[bgc_runtime::Crossing]| {
            if crossings[0].rising {
                spurious += 1;
            }
            x[0] = 0.0;
            x[1] *= -e;
        },
        time_events: vec![],
    };
    let t_end = impacts[2] + 0.5 * (impacts[2] - impacts[1]);
    let trace = simulate(
        &mut sys,
        &options(SolverKind::Dopri5, t_end, 1e-10, 1e-12),
        &mut |_| {},
    );
    drop(sys);
    assert_eq!(trace.status, Ok(()));
    assert_eq!(spurious, 0, "no re-firing on the way up");
    assert_eq!(trace.events.len(), 3);
    for (event, exact) in trace.events.iter().zip(impacts) {
        assert!(
            (event.t - exact).abs() < 1e-9,
            "impact at {} vs {exact}",
            event.t
        );
    }
}

#[test]
fn three_ms_excursion_inside_a_ten_ms_step_is_caught() {
    // x = t; the guard (x − 0.105)² − 0.0015² is negative only on (0.1035, 0.1065),
    // strictly inside the step [0.10, 0.11] that max_step = 10 ms forces.
    let mut sys = Switched {
        x0: vec![0.0],
        modes: vec![false],
        rhs: |_t: f64, _x: &[f64], _m: &[bool], dx: &mut [f64]| dx[0] = 1.0,
        guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| {
            g[0] = (x[0] - 0.105).powi(2) - 0.0015_f64.powi(2)
        },
        on_event: flip_modes,
        time_events: vec![],
    };
    let opts = Options {
        max_step: Some(0.01),
        initial_step: Some(0.01),
        ..options(SolverKind::Dopri5, 0.2, 1e-8, 1e-10)
    };
    let trace = simulate(&mut sys, &opts, &mut |_| {});
    assert_eq!(trace.status, Ok(()));
    assert_eq!(trace.events.len(), 2);
    assert!((trace.events[0].t - 0.1035).abs() < 1e-9 && !trace.events[0].rising);
    assert!((trace.events[1].t - 0.1065).abs() < 1e-9 && trace.events[1].rising);
}

#[test]
fn fifty_ms_pulse_at_five_seconds_is_not_stepped_over() {
    // x' = u with u = 1 on [5, 5.05): time events at 5 and 5.05 (guards t − 5, t − 5.05).
    for solver in [
        SolverKind::Dopri5,
        SolverKind::Rosenbrock23,
        SolverKind::Radau5,
        SolverKind::Auto,
    ] {
        let mut sys = Switched {
            x0: vec![0.0],
            modes: vec![false, false],
            rhs: |_t: f64, _x: &[f64], m: &[bool], dx: &mut [f64]| {
                dx[0] = if m[0] && !m[1] { 1.0 } else { 0.0 }
            },
            guards: |t: f64, _x: &[f64], _m: &[bool], g: &mut [f64]| {
                g[0] = t - 5.0;
                g[1] = t - 5.05;
            },
            on_event: flip_modes,
            time_events: vec![(5.0, 0), (5.05, 1)],
        };
        let trace = simulate(&mut sys, &options(solver, 10.0, 1e-6, 1e-9), &mut |_| {});
        assert_eq!(trace.status, Ok(()));
        let last = trace.len() - 1;
        assert!(
            (trace.row(last)[0] - 0.05).abs() < 1e-9,
            "{solver:?}: x(10) = {}",
            trace.row(last)[0]
        );
        assert_eq!(trace.events.len(), 2);
        assert_eq!(
            (
                trace.events[0].t,
                trace.events[0].root,
                trace.events[0].rising
            ),
            (5.0, 0, true)
        );
        assert_eq!(
            (
                trace.events[1].t,
                trace.events[1].root,
                trace.events[1].rising
            ),
            (5.05, 1, true)
        );
    }
}

#[test]
fn guard_hovering_at_round_off_fires_nothing() {
    // A damper at rest: the guard alternates sign at 1e-20, far below its zero band.
    let mut sys = Switched {
        x0: vec![0.0],
        modes: vec![false],
        rhs: |_t: f64, _x: &[f64], _m: &[bool], dx: &mut [f64]| dx[0] = 0.0,
        guards: |t: f64, _x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = 1e-20 * (1000.0 * t).sin(),
        on_event: flip_modes,
        time_events: vec![],
    };
    let trace = simulate(
        &mut sys,
        &options(SolverKind::Dopri5, 1.0, 1e-6, 1e-9),
        &mut |_| {},
    );
    assert_eq!(trace.status, Ok(()));
    assert_eq!(trace.stats.events, 0);
    assert_eq!(*trace.t.last().unwrap(), 1.0);
}

#[test]
fn simultaneous_guards_are_passed_together_and_a_later_one_separately() {
    // x' = −1 from 1: guards x − 0.5 and 0.5 − x cross together at t = 0.5, x − 0.45
    // at t = 0.55, all inside one 0.2 s step.
    let mut calls: Vec<(f64, Vec<usize>)> = Vec::new();
    let mut sys = Switched {
        x0: vec![1.0],
        modes: vec![false; 3],
        rhs: |_t: f64, _x: &[f64], _m: &[bool], dx: &mut [f64]| dx[0] = -1.0,
        guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| {
            g[0] = x[0] - 0.5;
            g[1] = 0.5 - x[0];
            g[2] = x[0] - 0.45;
        },
        on_event: |t: f64, _x: &mut [f64], _m: &mut [bool], crossings: &[bgc_runtime::Crossing]| {
            let mut roots: Vec<usize> = crossings.iter().map(|c| c.root).collect();
            roots.sort_unstable();
            calls.push((t, roots));
        },
        time_events: vec![],
    };
    let opts = Options {
        max_step: Some(0.2),
        initial_step: Some(0.2),
        ..options(SolverKind::Dopri5, 1.0, 1e-8, 1e-10)
    };
    let trace = simulate(&mut sys, &opts, &mut |_| {});
    drop(sys);
    assert_eq!(trace.status, Ok(()));
    assert_eq!(calls.len(), 2, "{calls:?}");
    assert!((calls[0].0 - 0.5).abs() < 1e-9);
    assert_eq!(calls[0].1, vec![0, 1]);
    assert!((calls[1].0 - 0.55).abs() < 1e-9);
    assert_eq!(calls[1].1, vec![2]);
    let rising: Vec<bool> = trace.events.iter().map(|e| e.rising).collect();
    assert_eq!(rising.len(), 3);
    assert_eq!(
        trace
            .events
            .iter()
            .filter(|e| e.root == 1)
            .map(|e| e.rising)
            .collect::<Vec<_>>(),
        vec![true]
    );
}

#[test]
fn grid_output_across_a_switch_follows_the_piecewise_solution() {
    // x' = −1 while x > 0.5, then −2: x = 1 − t up to 0.5, then 0.5 − 2(t − 0.5).
    let mut sys = Switched {
        x0: vec![1.0],
        modes: vec![false],
        rhs: |_t: f64, _x: &[f64], m: &[bool], dx: &mut [f64]| {
            dx[0] = if m[0] { -1.0 } else { -2.0 }
        },
        guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = x[0] - 0.5,
        on_event: flip_modes,
        time_events: vec![],
    };
    let opts = Options {
        interval: Some(0.05),
        ..options(SolverKind::Dopri5, 1.0, 1e-8, 1e-10)
    };
    let trace = simulate(&mut sys, &opts, &mut |_| {});
    assert_eq!(trace.status, Ok(()));
    assert_eq!(trace.len(), 21, "grid rows only");
    for k in 0..21 {
        let t = trace.t[k];
        assert_eq!(t, if k == 20 { 1.0 } else { k as f64 * 0.05 });
        let exact = if t <= 0.5 {
            1.0 - t
        } else {
            0.5 - 2.0 * (t - 0.5)
        };
        assert!(
            (trace.row(k)[0] - exact).abs() < 1e-9,
            "x({t}) = {}",
            trace.row(k)[0]
        );
    }
}

#[test]
fn off_centre_sinusoidal_excursions_inside_ten_ms_steps_are_caught() {
    // g = cos(π w / P) − cos(2π (t − c) / P) with P = 20 ms, w = 3 ms is negative exactly
    // on (c + kP − w/2, c + kP + w/2). With 10 ms steps and c at a quarter (then three
    // quarters) of a step, no excursion holds a step's end or midpoint, where sampling
    // starts: the lazy scan must still look inside. Ten excursions in [0, 0.2]: 20 events.
    const P: f64 = 0.02;
    const W: f64 = 0.003;
    fn guard(t: f64, centre: f64) -> f64 {
        (PI * W / P).cos() - (2.0 * PI * (t - centre) / P).cos()
    }
    for centre in [0.0025, 0.0075] {
        let mut sys = Switched {
            x0: vec![0.0],
            modes: vec![false],
            rhs: |_t: f64, _x: &[f64], _m: &[bool], dx: &mut [f64]| dx[0] = 1.0,
            guards: if centre == 0.0025 {
                |t: f64, _x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = guard(t, 0.0025)
            } else {
                |t: f64, _x: &[f64], _m: &[bool], g: &mut [f64]| g[0] = guard(t, 0.0075)
            },
            on_event: flip_modes,
            time_events: vec![],
        };
        let opts = Options {
            max_step: Some(0.01),
            initial_step: Some(0.01),
            ..options(SolverKind::Dopri5, 0.2, 1e-8, 1e-10)
        };
        let trace = simulate(&mut sys, &opts, &mut |_| {});
        assert_eq!(trace.status, Ok(()));
        assert_eq!(
            trace.events.len(),
            20,
            "centre {centre}: {:?}",
            trace.events
        );
        for (k, pair) in trace.events.chunks(2).enumerate() {
            let middle = centre + k as f64 * P;
            assert!((pair[0].t - (middle - W / 2.0)).abs() < 1e-9 && !pair[0].rising);
            assert!((pair[1].t - (middle + W / 2.0)).abs() < 1e-9 && pair[1].rising);
        }
    }
}
