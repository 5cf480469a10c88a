//! Acceptance tests of the equations stage: whole models as `.bg` text, their
//! derivatives checked against hand-derived closed forms at random states and
//! parameters (fixed seeds), and their symbolic Jacobians against finite differences.

mod equations_support;

use bgc_compiler::ode_eval::{self, evaluate, initial_modes};
use equations_support::{assert_close, check_jacobian, compile, output, random_point, state};

const QUARTER_CAR: &str = "
model QuarterCar {
    param ms = 250; param mu = 40; param ks = 16000; param kt = 160000; param cs = 1000;
    param vr = 0.3;
    Sf road (f = vr);
    0 tyre_j; C tyre (k = kt);
    1 wheel_j; I wheel (m = mu);
    0 strut_j; 1 rel; C spring (k = ks); R damper (r = cs);
    1 body_j; I body (m = ms);
    road -> tyre_j; tyre_j -> tyre; tyre_j -> wheel_j;
    wheel_j -> wheel; wheel_j -> strut_j;
    strut_j -> rel; rel -> spring; rel -> damper;
    strut_j -> body_j; body_j -> body;
}";

/// ṗ_s = F, ṗ_u = kt·q_t − F, q̇_s = v_u − v_s, q̇_t = v_r − v_u with
/// F = ks·q_s + cs·(v_u − v_s), v = p/m.
#[test]
fn quarter_car_matches_its_hand_derived_equations() {
    let (sys, _) = compile(QUARTER_CAR);
    assert_eq!(sys.states.len(), 4);
    let (pb, pw, qs, qt) = (
        state(&sys, "body.p"),
        state(&sys, "wheel.p"),
        state(&sys, "spring.q"),
        state(&sys, "tyre.q"),
    );
    let mut rng = fastrand::Rng::with_seed(7);
    let ranges = [
        ("ms", 100.0, 400.0),
        ("mu", 20.0, 60.0),
        ("ks", 1e4, 3e4),
        ("kt", 1e5, 3e5),
        ("cs", 500.0, 3000.0),
        ("vr", -1.0, 1.0),
    ];
    for _ in 0..20 {
        let pt = random_point(&mut rng, &sys, &ranges);
        let v = |name| pt.param(&sys, name);
        let (vs, vu) = (pt.x[pb] / v("ms"), pt.x[pw] / v("mu"));
        let force = v("ks") * pt.x[qs] + v("cs") * (vu - vs);
        let d = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).derivatives;
        assert_close(d[pb], force, "body");
        assert_close(d[pw], v("kt") * pt.x[qt] - force, "wheel");
        assert_close(d[qs], vu - vs, "spring");
        assert_close(d[qt], v("vr") - vu, "tyre");
        check_jacobian(&sys, &pt, &[]);
    }
    // Without outputs, every state is an output, in state order.
    let names: Vec<&str> = sys.outputs.iter().map(|o| o.name.as_str()).collect();
    let states: Vec<&str> = sys.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, states);
}

/// λ̇ = V − R·λ/L − km·ω, ṗ_J = km·λ/L − b·ω with ω = p_J/J.
#[test]
fn dc_motor_couples_through_its_gyrator() {
    let (sys, _) = compile(
        "model Motor {
            param v = 12; param ra = 1.5; param la = 0.01; param km = 0.05; param jm = 0.002; param bm = 1e-4;
            Se supply (e = v); 1 elec; R winding (r = ra); I coil (m = la);
            GY motor (r = km); 1 mech; I rotor (m = jm); R friction (r = bm);
            supply -> elec; elec -> winding; elec -> coil; elec -> motor -> mech;
            mech -> rotor; mech -> friction;
            output speed = rotor.f;
        }",
    );
    let (lam, pj) = (state(&sys, "coil.p"), state(&sys, "rotor.p"));
    let mut rng = fastrand::Rng::with_seed(11);
    let ranges = [
        ("v", -24.0, 24.0),
        ("ra", 0.5, 3.0),
        ("la", 1e-3, 0.1),
        ("km", 0.01, 0.2),
        ("jm", 1e-3, 1e-2),
        ("bm", 1e-5, 1e-3),
    ];
    for _ in 0..20 {
        let pt = random_point(&mut rng, &sys, &ranges);
        let v = |name| pt.param(&sys, name);
        let (i, w) = (pt.x[lam] / v("la"), pt.x[pj] / v("jm"));
        let ev = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]);
        assert_close(
            ev.derivatives[lam],
            v("v") - v("ra") * i - v("km") * w,
            "coil",
        );
        assert_close(ev.derivatives[pj], v("km") * i - v("bm") * w, "rotor");
        assert_close(ev.outputs[output(&sys, "speed")], w, "speed output");
        check_jacobian(&sys, &pt, &[]);
    }
}

/// Heave z and pitch θ of a body on two spring–damper corners at lever arms a
/// (front, v_f = ż + a·θ̇) and b (rear, v_r = ż − b·θ̇):
/// ṗ_z = −F_f − F_r, ṗ_θ = −a·F_f + b·F_r, q̇_f = v_f, q̇_r = v_r.
#[test]
fn bicycle_body_on_two_corners_through_levers() {
    let (sys, _) = compile(
        "model Bicycle {
            param m = 200; param j = 20; param a = 1.1; param b = 0.9;
            param kf = 2e4; param kr = 2.2e4; param cf = 1500; param cr = 1300;
            1 heave; I body (m = m); 1 pitch; I rot (m = j);
            0 front; TF la (n = a); 1 fc; C spring_f (k = kf); R damper_f (r = cf);
            0 rear; TF lb (n = -b); 1 rc; C spring_r (k = kr); R damper_r (r = cr);
            heave -> body; pitch -> rot;
            heave -> front; pitch -> la -> front; front -> fc; fc -> spring_f; fc -> damper_f;
            heave -> rear; pitch -> lb -> rear; rear -> rc; rc -> spring_r; rc -> damper_r;
        }",
    );
    let (pz, pt_, qf, qr) = (
        state(&sys, "body.p"),
        state(&sys, "rot.p"),
        state(&sys, "spring_f.q"),
        state(&sys, "spring_r.q"),
    );
    let mut rng = fastrand::Rng::with_seed(13);
    let ranges = [
        ("m", 100.0, 300.0),
        ("j", 10.0, 40.0),
        ("a", 0.8, 1.5),
        ("b", 0.8, 1.5),
        ("kf", 1e4, 3e4),
        ("kr", 1e4, 3e4),
        ("cf", 500.0, 3000.0),
        ("cr", 500.0, 3000.0),
    ];
    for _ in 0..20 {
        let pt = random_point(&mut rng, &sys, &ranges);
        let v = |name| pt.param(&sys, name);
        let (zd, thd) = (pt.x[pz] / v("m"), pt.x[pt_] / v("j"));
        let (vf, vr) = (zd + v("a") * thd, zd - v("b") * thd);
        let ff = v("kf") * pt.x[qf] + v("cf") * vf;
        let fr = v("kr") * pt.x[qr] + v("cr") * vr;
        let d = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).derivatives;
        assert_close(d[pz], -ff - fr, "heave");
        assert_close(d[pt_], -v("a") * ff + v("b") * fr, "pitch");
        assert_close(d[qf], vf, "front corner");
        assert_close(d[qr], vr, "rear corner");
        check_jacobian(&sys, &pt, &[]);
    }
}

/// Two chambers (p = q/C) joined by an orifice Q = Cd·A·sign(Δp)·sqrt(2|Δp|/ρ):
/// q̇₁ = −Q, q̇₂ = Q.
#[test]
fn hydraulic_orifice_between_two_chambers() {
    let (sys, _) = compile(
        "model Chambers {
            param c1 = 2e-3; param c2 = 5e-3; param cd = 0.6; param area = 1e-4; param rho = 875;
            0 p1; C chamber1 (c = c1); 1 orifice_j; R orifice { f = cd*area*sign(e)*sqrt(2*abs(e)/rho) }
            0 p2; C chamber2 (c = c2);
            p1 -> chamber1; p1 -> orifice_j -> p2; orifice_j -> orifice; p2 -> chamber2;
            output q = orifice.f;
        }",
    );
    let (q1, q2) = (state(&sys, "chamber1.q"), state(&sys, "chamber2.q"));
    let mut rng = fastrand::Rng::with_seed(17);
    let ranges = [
        ("c1", 1e-3, 1e-2),
        ("c2", 1e-3, 1e-2),
        ("cd", 0.5, 0.8),
        ("area", 1e-5, 1e-3),
        ("rho", 800.0, 1000.0),
    ];
    for _ in 0..20 {
        let pt = random_point(&mut rng, &sys, &ranges);
        let v = |name| pt.param(&sys, name);
        let dp = pt.x[q1] / v("c1") - pt.x[q2] / v("c2");
        let q = v("cd") * v("area") * dp.signum() * (2.0 * dp.abs() / v("rho")).sqrt();
        // sign(e) switches at events: its two relations (e > 0, e < 0) are modes.
        let modes = initial_modes(&sys, 0.0, &pt.x, &pt.p);
        assert_eq!(modes.len(), 2, "sign(e) reads two relations");
        let ev = evaluate(&sys, 0.0, &pt.x, &pt.p, &modes);
        assert_close(ev.derivatives[q1], -q, "chamber 1");
        assert_close(ev.derivatives[q2], q, "chamber 2");
        assert_close(ev.outputs[output(&sys, "q")], q, "orifice flow");
        check_jacobian(&sys, &pt, &modes);
    }
}

/// A diode law given as f = e^e − 1 behind a flow source must be used as e = ln(1 + f)
/// (LANGUAGE.md §3), with a warning at the law; a linear R in the same place, whose law
/// reads the same both ways, warns of nothing.
#[test]
fn a_law_forced_into_the_other_causality_is_inverted_with_a_warning() {
    let text = "model Diode {
            param i0 = 1;
            Sf src (f = i0); 1 j; R diode { f = exp(e) - 1 } R lin (r = 3); C cap (c = 1);
            src -> j; j -> diode; j -> lin; j -> cap;
            output e_d = diode.e;
            output e_l = lin.e;
        }";
    let (sys, diags) = compile(text);
    let warned: Vec<_> = diags.iter().filter(|d| d.code == "E011").collect();
    assert_eq!(warned.len(), 1, "{diags:#?}");
    assert!(
        warned[0].message.contains("`diode`"),
        "{}",
        warned[0].message
    );
    let law = text.find("f = exp(e) - 1").expect("law in the text");
    assert_eq!(
        warned[0].primary.span.start as usize, law,
        "the span is the law"
    );
    assert!(diags.iter().all(|d| d.code != "E004"), "{diags:#?}");
    for i0 in [0.0, 0.5, 3.0, 20.0] {
        let p = ode_eval::param_values(&sys, &[("i0".to_string(), i0)]).expect("params");
        let x = ode_eval::initial_states(&sys, &p);
        let ev = evaluate(&sys, 0.0, &x, &p, &[]);
        assert_close(
            ev.outputs[output(&sys, "e_d")],
            (1.0 + i0).ln(),
            "diode effort",
        );
        assert_close(ev.outputs[output(&sys, "e_l")], 3.0 * i0, "linear effort");
    }
}

/// A flow source through the same orifice forces the inverse law:
/// Δp = sign(Q)·(Q/K)², K = Cd·A·sqrt(2/ρ).
#[test]
fn orifice_law_is_inverted_when_the_flow_is_imposed() {
    let (sys, diags) = compile(
        "model Pump {
            param qp = 1e-4; param cd = 0.6; param area = 1e-4; param rho = 875;
            Sf pump (f = qp); 1 j; R orifice { f = cd*area*sign(e)*sqrt(2*abs(e)/rho) } C tank (c = 1e-3);
            pump -> j; j -> orifice; j -> tank;
            output dp = orifice.e;
        }",
    );
    assert!(
        diags.iter().all(|d| d.code != "E004"),
        "inverted symbolically: {diags:#?}"
    );
    let mut rng = fastrand::Rng::with_seed(19);
    for _ in 0..10 {
        let pt = random_point(
            &mut rng,
            &sys,
            &[
                ("qp", -1e-3, 1e-3),
                ("cd", 0.5, 0.8),
                ("rho", 800.0, 1000.0),
            ],
        );
        let v = |name| pt.param(&sys, name);
        let k = v("cd") * v("area") * (2.0 / v("rho")).sqrt();
        let expected = v("qp").signum() * (v("qp") / k).powi(2);
        let ev = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]);
        assert_close(
            ev.outputs[output(&sys, "dp")],
            expected,
            "orifice pressure drop",
        );
    }
}

/// A law with no clean inverse (`f = e + e^3/g`, effort needed) becomes a Newton block
/// with a warning; its solution satisfies the law.
#[test]
fn non_invertible_law_is_solved_numerically() {
    let (sys, diags) = compile(
        "model Cubic {
            param qp = 2; param g = 3;
            Sf pump (f = qp); 1 j; R valve { f = e + e^3/g } C tank (c = 1);
            pump -> j; j -> valve; j -> tank;
            output dp = valve.e;
        }",
    );
    assert!(
        diags
            .iter()
            .any(|d| d.code == "E004" && d.message.contains("valve")),
        "{diags:#?}"
    );
    assert!(
        sys.steps
            .iter()
            .any(|s| matches!(s, bgc_compiler::ode::Step::Newton { .. }))
    );
    let mut rng = fastrand::Rng::with_seed(23);
    for _ in 0..10 {
        let pt = random_point(&mut rng, &sys, &[("qp", -5.0, 5.0), ("g", 1.0, 4.0)]);
        let e = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).outputs[output(&sys, "dp")];
        assert_close(
            e + e.powi(3) / pt.param(&sys, "g"),
            pt.param(&sys, "qp"),
            "law residual",
        );
    }
    let modes = initial_modes(&sys, 0.0, &[0.0], &[2.0, 3.0]);
    assert!(modes.is_empty());
}
