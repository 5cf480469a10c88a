//! The interpreter against hand derivations: right-hand sides, params and overrides,
//! Jacobians, Newton blocks, modes and events, and whole runs against closed forms.

mod interp_support;

use bgc_compiler::interp::{ParamError, Program};
use bgc_compiler::ode::{self, BinOp, Func, Node, NodeId};
use bgc_runtime::{Crossing, Options, SolverKind, System, simulate};
use interp_support::{Builder, cubic_loop, linear_loop, oscillator, switched};

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

fn rhs(p: &mut Program, t: f64, x: &[f64]) -> Vec<f64> {
    let mut dx = vec![0.0; x.len()];
    p.rhs(t, x, &mut dx);
    dx
}

#[test]
fn oscillator_rhs_follows_the_hand_derivation() {
    // c = 2·0.1·√(8·2) = 0.8; at p = 1.5, q = 0.25: ṗ = −8·0.25 − 0.8·1.5/2 = −2.6, q̇ = 0.75.
    let mut p = Program::new(&oscillator(), &[]).unwrap();
    let dx = rhs(&mut p, 0.0, &[1.5, 0.25]);
    assert!(close(dx[0], -2.6, 1e-15), "{dx:?}");
    assert!(close(dx[1], 0.75, 1e-15), "{dx:?}");
    let mut y = [0.0; 2];
    p.outputs(0.0, &[1.5, 0.25], &mut y);
    assert_eq!(y, [0.25, 0.75]);
    assert_eq!(p.output_names(), ["x", "v"]);
    assert_eq!(p.state_names(), ["mass.p", "spring.q"]);
}

#[test]
fn overrides_recompute_derived_params_and_initial_states() {
    // zeta = 0.5 gives c = 2·0.5·4 = 4, so ṗ = −2 − 4·0.75 = −5.
    let overrides = [("zeta".to_string(), 0.5), ("q0".to_string(), 0.3)];
    let mut p = Program::new(&oscillator(), &overrides).unwrap();
    let dx = rhs(&mut p, 0.0, &[1.5, 0.25]);
    assert!(close(dx[0], -5.0, 1e-15), "{dx:?}");
    let mut x0 = [9.0; 2];
    p.initial_state(0.0, &mut x0);
    assert_eq!(x0, [0.0, 0.3]);
}

#[test]
fn bad_overrides_name_the_settable_params() {
    let settable: Vec<String> = ["m", "k", "zeta", "q0"].map(String::from).to_vec();
    let unknown = Program::new(&oscillator(), &[("mass".to_string(), 1.0)])
        .err()
        .unwrap();
    assert_eq!(
        unknown,
        ParamError::Unknown {
            name: "mass".into(),
            overridable: settable.clone()
        }
    );
    assert!(unknown.to_string().contains("m, k, zeta, q0"), "{unknown}");
    let derived = Program::new(&oscillator(), &[("c".to_string(), 1.0)])
        .err()
        .unwrap();
    assert_eq!(
        derived,
        ParamError::NotOverridable {
            name: "c".into(),
            overridable: settable
        }
    );
}

#[test]
fn jacobian_values_follow_the_pattern() {
    let mut p = Program::new(&oscillator(), &[]).unwrap();
    assert_eq!(p.jacobian_pattern().unwrap(), [(0, 0), (0, 1), (1, 0)]);
    let mut j = [0.0; 3];
    p.jacobian(0.0, &[1.0, 1.0], &mut j);
    // −c/m = −0.4, −k = −8, 1/m = 0.5.
    assert!(
        close(j[0], -0.4, 1e-15) && j[1] == -8.0 && j[2] == 0.5,
        "{j:?}"
    );
}

#[test]
fn oscillator_run_matches_the_closed_form() {
    // x(t) = e^(−ζωt)(cos ω_d t + ζω/ω_d sin ω_d t), ω = √(k/m) = 2, ω_d = ω√(1−ζ²).
    let mut p = Program::new(&oscillator(), &[]).unwrap();
    let opts = Options {
        t_end: 3.0,
        rtol: 1e-10,
        atol: 1e-12,
        interval: Some(0.5),
        ..Options::default()
    };
    let trace = simulate(&mut p, &opts, &mut |_| {});
    assert!(trace.status.is_ok(), "{:?}", trace.status);
    let (w, z) = (2.0_f64, 0.1_f64);
    let wd = w * (1.0 - z * z).sqrt();
    for (i, &t) in trace.t.iter().enumerate() {
        let exact = (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        assert!(
            (trace.row(i)[0] - exact).abs() < 1e-8,
            "t = {t}: {} vs {exact}",
            trace.row(i)[0]
        );
    }
    assert!(close(*trace.t.last().unwrap(), 3.0, 1e-15));
}

#[test]
fn scalar_newton_block_solves_the_cubic() {
    // v + v³ = x: x = 2 gives v = 1, x = 10 gives v = 2 (started from the last solution).
    let mut p = Program::new(&cubic_loop(), &[]).unwrap();
    let mut x0 = [0.0];
    p.initial_state(0.0, &mut x0);
    assert!(close(rhs(&mut p, 0.0, &x0)[0], -1.0, 1e-14));
    assert!(close(rhs(&mut p, 0.0, &[10.0])[0], -2.0, 1e-14));
    assert!(p.last_error().is_none());
}

#[test]
fn cubic_loop_run_follows_its_implicit_solution() {
    // (1 + 3v²) v̇ = −v, so ln v + 1.5 v² = 1.5 − t; at t = 1 solve by bisection.
    let mut p = Program::new(&cubic_loop(), &[]).unwrap();
    let opts = Options {
        t_end: 1.0,
        rtol: 1e-10,
        atol: 1e-12,
        ..Options::default()
    };
    let trace = simulate(&mut p, &opts, &mut |_| {});
    assert!(trace.status.is_ok(), "{:?}", trace.status);
    let (mut lo, mut hi) = (1e-6, 1.0);
    for _ in 0..200 {
        let mid: f64 = 0.5 * (lo + hi);
        if mid.ln() + 1.5 * mid * mid > 0.5 {
            hi = mid
        } else {
            lo = mid
        }
    }
    let v_end = trace.row(trace.len() - 1)[0];
    assert!((v_end - lo).abs() < 1e-8, "{v_end} vs {lo}");
}

#[test]
fn two_by_two_newton_block_solves_the_linear_loop() {
    // u = (x+1)/2, v = (x−1)/2, ẋ = −u·v: x = 3 gives −2, x = 5 gives −6.
    let mut p = Program::new(&linear_loop(), &[]).unwrap();
    assert!(close(rhs(&mut p, 0.0, &[3.0])[0], -2.0, 1e-14));
    assert!(close(rhs(&mut p, 0.0, &[5.0])[0], -6.0, 1e-14));
    let mut y = [0.0; 2];
    p.outputs(0.0, &[5.0], &mut y);
    assert!(close(y[0], 3.0, 1e-14) && close(y[1], 2.0, 1e-14), "{y:?}");
}

#[test]
fn a_failed_newton_block_gives_nan_and_says_why() {
    // w² + 1 = 0 has no real root.
    let mut b = Builder::new("NoRoot");
    let one = b.c(1.0);
    let x = b.state("x.q", one);
    let (w, wn) = b.var("w");
    let two = b.c(2.0);
    let sq = b.bin(BinOp::Pow, wn, two);
    let r = b.add(sq, one);
    let dr = b.mul(two, wn);
    b.newton(vec![w], vec![r], vec![dr]);
    let dx = b.mul(wn, x);
    b.derivative(dx);
    let mut p = Program::new(&b.finish(), &[]).unwrap();
    assert!(rhs(&mut p, 0.5, &[1.0])[0].is_nan());
    let why = p.last_error().unwrap();
    assert!(why.contains("`w`") && why.contains("t = 0.5"), "{why}");
}

#[test]
fn modes_roots_and_events_switch_as_the_relations_say() {
    let mut p = Program::new(&switched(), &[]).unwrap();
    p.init_modes(0.0, &[1.0]);
    assert!(p.mode(0) && !p.mode(1));
    assert_eq!(rhs(&mut p, 0.0, &[1.0]), [-1.0]);
    let mut g = [0.0; 2];
    p.roots(0.1, &[1.0], &mut g);
    assert_eq!(g, [0.5, 0.1 - 0.75]);
    let mut times = Vec::new();
    p.time_events(0.0, 1.0, &mut times);
    assert_eq!(times, [(0.75, 1)]);
    p.time_events(0.0, 0.5, &mut times);
    assert_eq!(times.len(), 1);
    assert!(p.apply_event(
        0.5,
        &mut [0.5],
        &[Crossing {
            root: 0,
            rising: false
        }]
    ));
    assert_eq!(rhs(&mut p, 0.5, &[0.5]), [-3.0]);
    p.apply_event(
        0.75,
        &mut [-0.25],
        &[Crossing {
            root: 1,
            rising: true,
        }],
    );
    assert_eq!(rhs(&mut p, 0.75, &[-0.25]), [1.0]);
    assert_eq!(p.output_names(), ["x.q"]);
    assert_eq!(p.root_origin(1), "relation 1");
}

#[test]
fn switched_run_locates_both_events() {
    let mut p = Program::new(&switched(), &[]).unwrap();
    let opts = Options {
        t_end: 1.0,
        rtol: 1e-10,
        atol: 1e-12,
        solver: SolverKind::Dopri5,
        ..Options::default()
    };
    let trace = simulate(&mut p, &opts, &mut |_| {});
    assert!(trace.status.is_ok(), "{:?}", trace.status);
    let events: Vec<(usize, bool)> = trace.events.iter().map(|e| (e.root, e.rising)).collect();
    assert_eq!(events, [(0, false), (1, true)]);
    assert!((trace.events[0].t - 0.5).abs() < 1e-9 && (trace.events[1].t - 0.75).abs() < 1e-12);
    assert!(trace.row(trace.len() - 1)[0].abs() < 1e-9);
}

#[test]
fn constants_fold_and_param_only_values_leave_the_rhs() {
    // ẋ = (2·3)·x + sin(k)·x with k a param: 2·3 folds and sin(k) is hoisted, so the
    // rhs is one fused multiply-add and k = 0.5 gives 6 + sin 0.5 at x = 1.
    let mut b = Builder::new("Fold");
    let k = b.param_c("k", 0.5);
    let one = b.c(1.0);
    let x = b.state("x.q", one);
    let (two, three) = (b.c(2.0), b.c(3.0));
    let six = b.mul(two, three);
    let a = b.mul(six, x);
    let s = b.call1(Func::Sin, k);
    let c = b.mul(s, x);
    let dx = b.add(a, c);
    b.derivative(dx);
    let mut p = Program::new(&b.finish(), &[]).unwrap();
    assert_eq!(rhs(&mut p, 0.0, &[1.0]), [6.0 * 1.0 + 0.5_f64.sin() * 1.0]);
    assert_eq!(p.lowered().rhs.len(), 2, "{:?}", p.lowered().rhs);
}

#[test]
fn experiment_settings_are_evaluated_after_the_overrides() {
    // The oscillator's params in order: m, k, zeta, c = 2ζ√(km) (derived), q0.
    // Settings: start = zeta, stop = 10·c, interval = m/100, rtol = 1e-6·k.
    let mut sys = oscillator();
    let mut node = |n: Node| {
        sys.nodes.push(n);
        NodeId(sys.nodes.len() as u32 - 1)
    };
    let (m, k, zeta, c) = (
        node(Node::Param(0)),
        node(Node::Param(1)),
        node(Node::Param(2)),
        node(Node::Param(3)),
    );
    let (ten, hundred, micro) = (
        node(Node::Const(10.0)),
        node(Node::Const(100.0)),
        node(Node::Const(1e-6)),
    );
    let stop = node(Node::Binary(BinOp::Mul, ten, c));
    let interval = node(Node::Binary(BinOp::Div, m, hundred));
    let rtol = node(Node::Binary(BinOp::Mul, micro, k));
    sys.experiment = ode::Experiment {
        start: Some(zeta),
        stop: Some(stop),
        interval: Some(interval),
        rtol: Some(rtol),
        solver: Some("rk4".into()),
        ..ode::Experiment::default()
    };
    let check = |overrides: &[(String, f64)],
                 (start, stop, interval, rtol): (f64, f64, f64, f64)| {
        let program = Program::new(&sys, overrides).unwrap();
        let s = program.settings();
        assert!(close(s.start.unwrap(), start, 1e-15), "{s:?}");
        assert!(close(s.stop.unwrap(), stop, 1e-15), "{s:?}");
        assert!(close(s.interval.unwrap(), interval, 1e-15), "{s:?}");
        assert!(close(s.rtol.unwrap(), rtol, 1e-15), "{s:?}");
        assert_eq!(
            (s.atol, s.max_step, s.solver.as_deref()),
            (None, None, Some("rk4"))
        );
        // The same values without building a program (what `bgc sweep` checks first).
        assert_eq!(
            &bgc_compiler::settings::settings(&sys, overrides).unwrap(),
            s
        );
    };
    // Defaults: c = 2·0.1·√16 = 0.8, so stop = 8; interval = 2/100; rtol = 8e-6.
    check(&[], (0.1, 8.0, 0.02, 8e-6));
    // zeta = 0.5, m = 0.5: c = 2·0.5·√4 = 2, so stop = 20; interval = 0.005.
    let overrides = [("zeta".to_string(), 0.5), ("m".to_string(), 0.5)];
    check(&overrides, (0.5, 20.0, 0.005, 8e-6));
    // Overriding the derived param itself is refused as `Program::new` refuses it.
    let err = bgc_compiler::settings::settings(&sys, &[("c".to_string(), 1.0)]).unwrap_err();
    assert!(matches!(err, ParamError::NotOverridable { .. }), "{err}");
}
