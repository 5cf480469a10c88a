//! Algebraic loops and differential causality solved symbolically, and events:
//! each case has a closed form derived by hand (combined inertias, series dampers).

mod equations_support;

use bgc_compiler::ode::{CmpOp, Step};
use bgc_compiler::ode_eval::{evaluate, initial_modes};
use equations_support::{assert_close, check_jacobian, compile, eval_node, output, random_point};

/// Two masses on one 1-junction under force F with a damper b: one state remains,
/// and v̇ = (F − b·v)/(m1 + m2) whichever mass keeps the state.
#[test]
fn two_rigidly_coupled_masses_act_as_their_sum() {
    let (sys, diags) = compile(
        "model TwoMasses {
            param force = 10; param m1 = 2; param m2 = 3; param b = 0.5;
            Se push (e = force); 1 j; I mass1 (m = m1); I mass2 (m = m2); R drag (r = b);
            push -> j; j -> mass1; j -> mass2; j -> drag;
        }",
    );
    assert_eq!(sys.states.len(), 1);
    let kept = if sys.states[0].name == "mass1.p" {
        "m1"
    } else {
        "m2"
    };
    let other = if kept == "m1" { "mass2" } else { "mass1" };
    assert!(
        diags.iter().any(|d| d.code == "E007"
            && d.message.contains(other)
            && d.message.contains("rigidly coupled")),
        "{diags:#?}"
    );
    assert!(
        sys.steps.iter().all(|s| matches!(s, Step::Assign { .. })),
        "solved without Newton"
    );
    let mut rng = fastrand::Rng::with_seed(29);
    for _ in 0..20 {
        let pt = random_point(
            &mut rng,
            &sys,
            &[
                ("force", -20.0, 20.0),
                ("m1", 0.5, 5.0),
                ("m2", 0.5, 5.0),
                ("b", 0.0, 2.0),
            ],
        );
        let v = |name| pt.param(&sys, name);
        let speed = pt.x[0] / v(kept);
        let accel = (v("force") - v("b") * speed) / (v("m1") + v("m2"));
        let d = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).derivatives;
        assert_close(d[0], v(kept) * accel, "momentum of the kept mass");
        check_jacobian(&sys, &pt, &[]);
    }
}

/// An inertia m2 behind a TF of modulus n reflects as n²·m2: with m1 kept,
/// ṗ1 = F·m1/(m1 + n²·m2); with m2 kept, ṗ2 = m2·n·F/(m1 + n²·m2).
#[test]
fn inertia_reflected_through_a_transformer() {
    let (sys, _) = compile(
        "model Reflected {
            param force = 4; param m1 = 2; param m2 = 3; param n = 1.7;
            Se push (e = force); 1 j1; I mass1 (m = m1); TF gear (n = n); 1 j2; I mass2 (m = m2);
            push -> j1; j1 -> mass1; j1 -> gear -> j2; j2 -> mass2;
        }",
    );
    assert_eq!(sys.states.len(), 1);
    let mut rng = fastrand::Rng::with_seed(31);
    for _ in 0..20 {
        let pt = random_point(
            &mut rng,
            &sys,
            &[
                ("force", -10.0, 10.0),
                ("m1", 0.5, 5.0),
                ("m2", 0.5, 5.0),
                ("n", 0.2, 3.0),
            ],
        );
        let v = |name| pt.param(&sys, name);
        let inertia = v("m1") + v("n") * v("n") * v("m2");
        let expected = if sys.states[0].name == "mass1.p" {
            v("force") * v("m1") / inertia
        } else {
            v("m2") * v("n") * v("force") / inertia
        };
        let d = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).derivatives;
        assert_close(d[0], expected, "reflected inertia");
    }
}

/// Dampers in series under an imposed velocity carry the force c1·c2/(c1+c2)·v.
#[test]
fn dampers_in_series_give_the_series_coefficient() {
    let (sys, diags) = compile(
        "model Series {
            param v = 0.7; param c1 = 100; param c2 = 300;
            Sf shaker (f = v); 0 j; R d1 (r = c1); R d2 (r = c2);
            shaker -> j; j -> d1; j -> d2;
            output force = j.e;
        }",
    );
    assert!(diags.iter().any(|d| d.code == "E005"), "{diags:#?}");
    assert!(sys.steps.iter().all(|s| matches!(s, Step::Assign { .. })));
    let mut rng = fastrand::Rng::with_seed(37);
    for _ in 0..20 {
        let pt = random_point(
            &mut rng,
            &sys,
            &[("v", -2.0, 2.0), ("c1", 10.0, 1000.0), ("c2", 10.0, 1000.0)],
        );
        let v = |name| pt.param(&sys, name);
        let force = evaluate(&sys, 0.0, &[], &pt.p, &[]).outputs[output(&sys, "force")];
        assert_close(
            force,
            v("c1") * v("c2") / (v("c1") + v("c2")) * v("v"),
            "series force",
        );
    }
}

/// A relation of time alone is a time event at the instant it switches; one that
/// reads a state is a zero crossing; identical relations are shared; `noevent`
/// makes none and compares directly.
#[test]
fn relations_become_time_events_zero_crossings_or_direct_comparisons() {
    let (sys, _) = compile(
        "model Events {
            param t0 = 1.5; param amp = 2;
            MSe push (e = if t > t0 then amp else 0);
            MSe pull (e = if t > t0 then -amp else 0);
            MSe kick (e = if 2*t <= t0 + 1 then 1 else 0);
            1 j; I body (m = 1); C spring (k = 4);
            push -> j; pull -> j; kick -> j; j -> body; j -> spring;
            output hard = if spring.q > 0.1 then 1 else 0;
            output soft = if noevent(spring.q > 0.1) then 1 else 0;
        }",
    );
    // `t > t0` twice (shared), `2t <= t0 + 1`, `spring.q > 0.1`.
    assert_eq!(sys.relations.len(), 3, "{:#?}", sys.relations);
    let timed: Vec<_> = sys.relations.iter().filter(|r| r.time.is_some()).collect();
    assert_eq!(timed.len(), 2);
    let mut rng = fastrand::Rng::with_seed(41);
    let pt = random_point(&mut rng, &sys, &[("t0", 0.5, 3.0)]);
    let t0 = pt.param(&sys, "t0");
    let zeros = vec![0.0; sys.relations.len()];
    let mut instants: Vec<(CmpOp, f64)> = timed
        .iter()
        .map(|r| (r.op, eval_node(&sys, r.time.expect("timed"), &pt, &zeros)))
        .collect();
    instants.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut expected = vec![(CmpOp::Gt, t0), (CmpOp::Le, (t0 + 1.0) / 2.0)];
    expected.sort_by(|a, b| a.1.total_cmp(&b.1));
    for ((op, at), (eop, eat)) in instants.iter().zip(&expected) {
        assert_eq!(op, eop);
        assert_close(*at, *eat, "event instant");
    }
    let crossing = sys
        .relations
        .iter()
        .position(|r| r.time.is_none())
        .expect("a state event");
    for q in [-0.3, 0.05, 0.4] {
        let x = [0.2, q];
        let x = if sys.states[0].name == "body.p" {
            x
        } else {
            [q, 0.2]
        };
        let modes = initial_modes(&sys, 0.0, &x, &pt.p);
        let ev = evaluate(&sys, 0.0, &x, &pt.p, &modes);
        assert_close(ev.guards[crossing], q - 0.1, "guard g = lhs - rhs");
        let above = f64::from(q > 0.1);
        assert_eq!(ev.outputs[output(&sys, "hard")], above);
        assert_eq!(ev.outputs[output(&sys, "soft")], above);
        // The hard output follows the mode, not the state: flip the mode and it flips.
        let mut flipped = modes.clone();
        flipped[crossing] = 1.0 - flipped[crossing];
        let ev = evaluate(&sys, 0.0, &x, &pt.p, &flipped);
        assert_eq!(ev.outputs[output(&sys, "hard")], 1.0 - above);
        assert_eq!(ev.outputs[output(&sys, "soft")], above);
    }
    // Forces: the body's momentum derivative sums the three sources and the spring.
    let body = sys
        .states
        .iter()
        .position(|s| s.name == "body.p")
        .expect("body state");
    let spring = 1 - body;
    let mut x = [0.0; 2];
    x[spring] = 0.05;
    for t in [0.0, t0 + 0.1] {
        let modes = initial_modes(&sys, t, &x, &pt.p);
        let d = evaluate(&sys, t, &x, &pt.p, &modes).derivatives;
        let kick = if 2.0 * t <= t0 + 1.0 { 1.0 } else { 0.0 };
        assert_close(
            d[body],
            kick - 4.0 * 0.05,
            "sources cancel, kick and spring remain",
        );
    }
}

/// A damper whose law `f = e + e³/g` has no inverse, driven by a mass: its effort e is
/// found by Newton from e + e³/g = p, and the Jacobian is still symbolic by implicit
/// differentiation: ṗ = F − e, so dṗ/dp = −de/dp = −1/(1 + 3e²/g).
#[test]
fn a_newton_variable_has_a_symbolic_jacobian_by_implicit_differentiation() {
    let (sys, _) = compile(
        "model CubicDrag {
            param force = 3; param g = 2;
            Se push (e = force); 1 j; I mass (m = 1); R drag { f = e + e^3/g };
            push -> j; j -> mass; j -> drag;
            output e = drag.e;
        }",
    );
    assert!(sys.steps.iter().any(|s| matches!(s, Step::Newton { .. })));
    let jac = sys.jacobian.as_ref().expect("a symbolic Jacobian");
    assert_eq!(jac.len(), 1);
    let mut rng = fastrand::Rng::with_seed(31);
    for _ in 0..20 {
        let pt = random_point(&mut rng, &sys, &[("force", -5.0, 5.0), ("g", 0.5, 4.0)]);
        let e = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).outputs[output(&sys, "e")];
        let g = pt.param(&sys, "g");
        let exact = -1.0 / (1.0 + 3.0 * e * e / g);
        assert_close(eval_node(&sys, jac[0].value, &pt, &[]), exact, "dṗ/dp");
        check_jacobian(&sys, &pt, &[]);
    }
}

/// Two inertias on one axle, `right` with the law f = φ(p) = p + p³ + sin p and no
/// inverse: w = right.p solves φ(w) = p_left by Newton and ṗ_left = φ'/(1 + φ') (unit
/// force). Differentiating through w (dw/dp = 1/φ'): dṗ/dp = φ''/((1 + φ')²·φ'),
/// with φ' = 1 + 3w² + cos w and φ'' = 6w − sin w.
#[test]
fn a_dependent_inertia_without_inverse_has_the_implicit_jacobian() {
    let (sys, _) = compile(
        "model Axle {
            Se push (e = 1); 1 axle; I left (m = 1); I right { f = p + p^3 + sin(p) };
            push -> axle; axle -> left; axle -> right;
            output w = right.p;
        }",
    );
    let jac = sys.jacobian.as_ref().expect("a symbolic Jacobian");
    assert_eq!(jac.len(), 1);
    let mut rng = fastrand::Rng::with_seed(37);
    for _ in 0..20 {
        let pt = random_point(&mut rng, &sys, &[]);
        let w = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).outputs[output(&sys, "w")];
        let slope = 1.0 + 3.0 * w * w + w.cos();
        let curvature = 6.0 * w - w.sin();
        let exact = curvature / ((1.0 + slope).powi(2) * slope);
        assert_close(eval_node(&sys, jac[0].value, &pt, &[]), exact, "dṗ/dp");
        check_jacobian(&sys, &pt, &[]);
    }
}
