//! Guards the step cannot resolve: switching far faster than any step (an event storm
//! of a time relation, chattering of a state relation) stops as chattering; a fast but
//! resolvable switching is followed crossing by crossing; events accumulating at a
//! finite time through ever shorter intervals (Zeno, no sliding motion) stop there.

mod common;

use std::f64::consts::PI;

use bgc_runtime::{Options, SimError, SolverKind, simulate};
use common::{Switched, flip_modes};

/// ẋ = 1 (mode on) or 2, the guard sin(ω·t) (or sin(ω·x) with `on_state`).
fn fast_guard(omega: f64, on_state: bool) -> impl bgc_runtime::System {
    Switched {
        x0: vec![0.0],
        modes: vec![false],
        rhs: |_t: f64, _x: &[f64], m: &[bool], dx: &mut [f64]| {
            dx[0] = if m[0] { 1.0 } else { 2.0 };
        },
        guards: move |t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| {
            g[0] = (omega * if on_state { x[0] } else { t }).sin();
        },
        on_event: flip_modes,
        time_events: vec![],
    }
}

fn dopri(t_end: f64) -> Options {
    Options {
        t_end,
        solver: SolverKind::Dopri5,
        ..Options::default()
    }
}

/// Distance of `v` from the nearest multiple of `period`.
fn off_grid(v: f64, period: f64) -> f64 {
    (v - (v / period).round() * period).abs()
}

#[test]
fn an_event_storm_of_a_time_guard_stops_as_chattering() {
    // sin(1e9·t) crosses every π ns. Today's step (≈ 1e-4 s, the rhs is constant) sees
    // an arbitrary sign at each sample; the run must stop, not report success.
    let mut sys = fast_guard(1e9, false);
    let trace = simulate(&mut sys, &dopri(1.0), &mut |_| {});
    match trace.status {
        Err(SimError::Chattering {
            root,
            count,
            window,
            ..
        }) => {
            assert_eq!((root, count), (0, 50));
            // 50 consecutive crossings, π ns apart: 49π ns.
            assert!((window - 49.0 * PI * 1e-9).abs() < 1e-11, "window {window}");
        }
        ref other => panic!("expected chattering, got {other:?}"),
    }
    // The last 50 events are consecutive zeros of sin(1e9·t): multiples of π ns.
    for e in &trace.events[trace.events.len() - 50..] {
        assert!(
            off_grid(e.t, PI * 1e-9) < 1e-12 * e.t.max(1.0),
            "event at {}",
            e.t
        );
    }
}

#[test]
fn chattering_of_a_fast_state_guard_stops() {
    // sin(1e9·x) with ẋ = 1 or 2: crossings at x = kπ ns, both fields push x the same
    // way across each of them, so no sliding motion exists.
    let mut sys = fast_guard(1e9, true);
    let trace = simulate(&mut sys, &dopri(1.0), &mut |_| {});
    assert!(
        matches!(
            trace.status,
            Err(SimError::Chattering {
                root: 0,
                count: 50,
                ..
            })
        ),
        "{:?}",
        trace.status
    );
    let last = trace.len() - 1;
    assert!(
        off_grid(trace.row(last)[0], PI * 1e-9) < 3e-12,
        "x = {}",
        trace.row(last)[0]
    );
}

#[test]
fn fast_but_resolvable_switching_is_followed_crossing_by_crossing() {
    // sin(1e4·t) over 10 ms crosses at kπ/1e4, k = 1…31: every one is an event, in
    // order, although the constant rhs alone would allow steps far longer than π/1e4.
    let mut sys = fast_guard(1e4, false);
    let trace = simulate(&mut sys, &dopri(0.01), &mut |_| {});
    assert_eq!(trace.status, Ok(()));
    let times: Vec<f64> = trace.events.iter().map(|e| e.t).collect();
    let exact: Vec<f64> = (1..=31).map(|k| k as f64 * PI / 1e4).collect();
    assert_eq!(times.len(), exact.len(), "{times:?}");
    for (t, e) in times.iter().zip(&exact) {
        assert!((t - e).abs() < 1e-11, "event at {t} vs {e}");
    }
    // x(0.01): the guard starts at 0, so the mode starts off, and turns on as the
    // guard leaves zero upwards (a departure: no event); each rising crossing then
    // turns it on again: ẋ = 1 on [kπ, (k+1)π]/1e4 for even k ≥ 0 (16 whole intervals
    // before 0.01 = 31.8·π/1e4), ẋ = 2 elsewhere.
    let on_time = 16.0 * PI / 1e4;
    let x_end = on_time + 2.0 * (0.01 - on_time);
    let last = trace.len() - 1;
    assert!(
        (trace.row(last)[0] - x_end).abs() < 1e-9,
        "x(0.01) = {}",
        trace.row(last)[0]
    );
}

#[test]
fn twisting_relay_stops_where_its_switchings_accumulate() {
    // ẍ = −2 sign x − sign ẋ from x = 1, ẋ = 0. Each half turn takes (4/3)√(2A) and
    // shrinks the amplitude A threefold, so the switchings accumulate at
    // T* = (4√2/3) / (1 − 1/√3) ≈ 4.4614. No sliding: both sides of x = 0 have ẋ = v.
    let accumulation = 4.0 * 2.0_f64.sqrt() / 3.0 / (1.0 - 1.0 / 3.0_f64.sqrt());
    let mut sys = Switched {
        x0: vec![1.0, 0.0],
        modes: vec![false, false],
        rhs: |_t: f64, x: &[f64], m: &[bool], dx: &mut [f64]| {
            let sign = |on: bool| if on { 1.0 } else { -1.0 };
            dx[0] = x[1];
            dx[1] = -2.0 * sign(m[0]) - sign(m[1]);
        },
        guards: |_t: f64, x: &[f64], _m: &[bool], g: &mut [f64]| g.copy_from_slice(x),
        on_event: flip_modes,
        time_events: vec![],
    };
    let opts = Options {
        t_end: 20.0,
        rtol: 1e-8,
        atol: 1e-10,
        ..Options::default()
    };
    let trace = simulate(&mut sys, &opts, &mut |_| {});
    match trace.status {
        Err(SimError::Accumulation { root, t, count, at }) => {
            assert_eq!(root, 0);
            assert!(count >= 10, "{count} events");
            assert!((at - accumulation).abs() < 1e-6, "accumulates at {at}");
            assert!(
                t < accumulation && t > accumulation - 0.05,
                "stopped at {t}"
            );
        }
        ref other => panic!("expected an accumulation, got {other:?}"),
    }
    // The first switchings, in closed form: x = 0 at √2, ẋ = 0 at √2 + √2/3.
    assert!((trace.events[0].t - 2.0_f64.sqrt()).abs() < 1e-8);
    assert!((trace.events[1].t - 4.0 * 2.0_f64.sqrt() / 3.0).abs() < 1e-8);
}
