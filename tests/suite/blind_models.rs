//! Models written from LANGUAGE.md §2–§5 and §9 alone, as a 20-sim user would draw
//! them, each checked against a result derived by hand (the derivations sit in the
//! model files under tests/data/blind_models/), plus the diagnostics they must give.

use bgc_cli::args::{ModelArgs, SolverArgs};
use bgc_cli::pipeline::{Session, build_from};
use bgc_compiler::ode;
use bgc_parser::{Diagnostic, Severity};
use bgc_runtime::Trace;

use crate::closed_form::{column, simulate, workspace_file};

fn data(name: &str) -> String {
    format!("tests/data/blind_models/{name}")
}

/// Compile one model of a file: the system (when there are no errors) and every
/// diagnostic.
fn compile(name: &str, model: Option<&str>) -> (Option<ode::System>, Vec<Diagnostic>) {
    let args = ModelArgs {
        file: workspace_file(&data(name)),
        model: model.map(str::to_string),
        libs: Vec::new(),
        stdlib: None,
    };
    let mut session = Session::open(&args).expect("file opens");
    let built = build_from(&mut session, model, |_| Ok(())).expect("no usage error");
    (built.map(|(_, system)| system), session.diags)
}

/// The system of a model that must compile.
fn system(name: &str, model: Option<&str>) -> ode::System {
    let (system, diags) = compile(name, model);
    system.unwrap_or_else(|| panic!("{name} does not compile: {diags:#?}"))
}

/// Its own experiment, interpreted.
fn run(system: &ode::System) -> Trace {
    simulate(system, &[], &SolverArgs::default())
}

/// Output `name` at the recorded instant `t` (a grid point of the experiment).
fn at(trace: &Trace, system: &ode::System, name: &str, t: f64) -> f64 {
    let row = trace
        .t
        .iter()
        .position(|&ti| (ti - t).abs() < 1e-9)
        .unwrap_or_else(|| panic!("no row at t = {t}"));
    column(trace, system, name)[row]
}

fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1.0),
        "{what}: got {got}, want {want}"
    );
}

/// The codes of the diagnostics of one severity.
fn codes(diags: &[Diagnostic], severity: Severity) -> Vec<&'static str> {
    diags
        .iter()
        .filter(|d| d.severity == severity)
        .map(|d| d.code)
        .collect()
}

#[test]
fn general_laws_and_both_compliance_forms_follow_their_closed_forms() {
    let sys = system("laws.bg", None);
    let trace = run(&sys);
    for t in [0.0, 0.5, 1.0, 1.5, 2.0] {
        let p = 1.0 + 2.0 * t;
        assert_close("mass.p", at(&trace, &sys, "mass_p", t), p, 1e-9);
        assert_close(
            "mass.f",
            at(&trace, &sys, "mass_f", t),
            p / 4.0 + p.powi(3),
            1e-9,
        );
        assert_close("cube.e", at(&trace, &sys, "cube_e", t), t.powi(3), 1e-9);
        let q = 1.0 + 3.0 * t;
        assert_close("cap.e", at(&trace, &sys, "cap_e", t), q / 0.5, 1e-9);
        assert_close("stiff.e", at(&trace, &sys, "stiff_e", t), 0.5 * q, 1e-9);
    }
}

#[test]
fn r_laws_forced_into_the_other_causality_keep_their_values_and_signs() {
    let (sys, diags) = compile("r_inversion.bg", None);
    let sys = sys.expect("compiles");
    // Three laws without a symbolic inverse are solved numerically, with a warning
    // naming each; the others are inverted symbolically.
    let numeric: Vec<&str> = diags
        .iter()
        .filter(|d| d.code == "E004")
        .map(|d| d.message.split('`').nth(1).expect("a name"))
        .collect();
    assert_eq!(numeric, ["cubic", "sh", "th"], "{diags:#?}");
    let trace = run(&sys);
    let expect = [
        ("lin_e", 10.0),
        ("cubic_e", 1.0),
        ("sh_f", 1.0),
        ("cube_f", -2.0),
        ("quad_f", -3.0),
        ("root_e", -9.0),
        ("cube2_e", -2.0),
        ("th_f", 3.0_f64.ln() / 2.0),
    ];
    for (name, want) in expect {
        assert_close(name, at(&trace, &sys, name, 1.0), want, 1e-9);
    }
}

#[test]
fn chained_and_modulated_two_ports_conserve_power_and_follow_their_moduli() {
    let sys = system("two_ports.bg", None);
    let trace = run(&sys);
    for t in [0.0, 0.5, 1.0] {
        // Power in 10·0.4 equals the load's 4·1.
        assert_close("src.f", at(&trace, &sys, "src_f", t), 0.4, 1e-12);
        assert_close("load.e", at(&trace, &sys, "load_e", t), 4.0, 1e-12);
        assert_close("src2.f", at(&trace, &sys, "src2_f", t), 0.4, 1e-12);
        assert_close("load2.e", at(&trace, &sys, "load2_e", t), 4.0, 1e-12);
        let n = 1.0 + t;
        assert_close("mtf", at(&trace, &sys, "one_f", t), 1.0 / (n * n), 1e-12);
        assert_close("mgy", at(&trace, &sys, "one2_f", t), 1.0, 1e-12);
        assert_close(
            "mr",
            at(&trace, &sys, "mr_f", t),
            2.0 * t / (1.0 + t),
            1e-12,
        );
        assert_close("msf", at(&trace, &sys, "r3_e", t), 2.0 * (t + 4.0), 1e-12);
    }
}

#[test]
fn detectors_integrate_without_taking_power_and_a_backward_storage_bond_flips() {
    let (sys, diags) = compile("detectors.bg", None);
    assert_eq!(codes(&diags, Severity::Warning), ["R034"], "{diags:#?}");
    let sys = sys.expect("a warning only");
    let trace = run(&sys);
    for t in [0.5, 1.0] {
        assert_close(
            "x",
            at(&trace, &sys, "x", t),
            (1.0 - f64::cos(t)) / 2.0,
            1e-8,
        );
        assert_eq!(at(&trace, &sys, "x_e", t), 0.0);
        assert_close("imp.p", at(&trace, &sys, "imp_p", t), t.powi(4), 1e-8);
        assert_eq!(at(&trace, &sys, "imp_f", t), 0.0);
        assert_close("back.f", at(&trace, &sys, "back_f", t), -t, 1e-9);
        assert_close("push3.f", at(&trace, &sys, "push3_f", t), -t, 1e-9);
    }
}

#[test]
fn nested_capsule_params_follow_instance_arguments_and_param_overrides() {
    let sys = system("capsules.bg", None);
    let trace = run(&sys);
    // Defaults: c = 4·zeta·m = 2, static deflection F/k = 8/8.
    assert_close("c", at(&trace, &sys, "c", 0.0), 2.0, 1e-15);
    assert_close("x", at(&trace, &sys, "x", 40.0), 1.0, 1e-6);
    assert_close("pos", at(&trace, &sys, "pos", 40.0), 1.0, 1e-6);
    assert_close("force", at(&trace, &sys, "force", 10.0), 8.0, 1e-15);
    // z = 1, mm = 1: c = 4, m = 1, k = 4, critically damped at w = 2.
    let overrides = [("z".to_string(), 1.0), ("mm".to_string(), 1.0)];
    let solver = SolverArgs {
        t_end: Some(5.0),
        ..SolverArgs::default()
    };
    let trace = simulate(&sys, &overrides, &solver);
    assert_close("c", at(&trace, &sys, "c", 0.0), 4.0, 1e-15);
    for t in [0.5_f64, 1.0, 2.0, 5.0] {
        let x = 2.0 * (1.0 - (-2.0 * t).exp() * (1.0 + 2.0 * t));
        let v = 8.0 * t * (-2.0 * t).exp();
        assert_close("x", at(&trace, &sys, "x", t), x, 1e-8);
        assert_close("v", at(&trace, &sys, "v", t), v, 1e-8);
    }
}

#[test]
fn differential_causality_and_algebraic_loops_give_the_hand_solutions() {
    let (sys, diags) = compile("causality.bg", None);
    // The dependent storages and both loops are notes, not errors or warnings.
    let notes = codes(&diags, Severity::Note);
    assert_eq!(
        notes.iter().filter(|c| **c == "E007").count(),
        3,
        "{diags:#?}"
    );
    assert!(
        notes.contains(&"E005") && notes.contains(&"E006"),
        "{diags:#?}"
    );
    assert!(codes(&diags, Severity::Warning).is_empty(), "{diags:#?}");
    let sys = sys.expect("compiles");
    let trace = run(&sys);
    for t in [1.0, 2.0, 5.0, 10.0] {
        assert_close("va", at(&trace, &sys, "va", t), 2.0 * t, 1e-9);
        assert_close("vb", at(&trace, &sys, "vb", t), 2.0 * t, 1e-9);
        assert_close("pb", at(&trace, &sys, "pb", t), 4.0 * t, 1e-9);
        assert_close("e1", at(&trace, &sys, "e1", t), 2.0 * t, 1e-9);
        assert_close("e2", at(&trace, &sys, "e2", t), 2.0 * t, 1e-9);
        assert_close("q2", at(&trace, &sys, "q2", t), t, 1e-9);
        assert_close("loop", at(&trace, &sys, "loop_f", t), 2.0, 1e-12);
        assert_close("par", at(&trace, &sys, "par_e", t), 6.0, 1e-12);
        assert_close("loop2", at(&trace, &sys, "loop2_f", t), 2.0, 1e-9);
        assert_close("par2", at(&trace, &sys, "par2_e", t), 6.0, 1e-9);
    }
    // q1^3 = q2, q1 + q2 = t (the charge is not a state: within the tolerance).
    for (t, q1, q2) in [(2.0, 1.0, 1.0), (10.0, 2.0, 8.0)] {
        assert_close("n1.q", at(&trace, &sys, "n1_q", t), q1, 1e-6);
        assert_close("n2.q", at(&trace, &sys, "n2_q", t), q2, 1e-6);
    }
}

#[test]
fn geared_dc_motor_against_a_load_torque_reaches_the_closed_form_steady_state() {
    let sys = system("multi_domain.bg", Some("Drive"));
    let trace = run(&sys);
    let w = 11.2 / 0.62;
    let i = 0.06 * w + 0.4;
    // The run's own tolerances (rtol 1e-10, default atol) leave ~3e-8 A on the current;
    // at rtol 1e-12, atol 1e-13 it is 1e-12 from the closed form.
    assert_close("w_m", at(&trace, &sys, "w_m", 2.0), w, 1e-8);
    assert_close("w_l", at(&trace, &sys, "w_l", 2.0), w / 5.0, 1e-8);
    assert_close("i", at(&trace, &sys, "i", 2.0), i, 1e-7);
    // Energy balance in the steady state: V i = R i² + bm w² + bl (w/5)² + TL w/5.
    let losses = 2.0 * i * i + 0.01 * w * w + 0.5 * (w / 5.0).powi(2) + w / 5.0;
    assert_close("p_in", at(&trace, &sys, "p_in", 2.0), losses, 1e-7);
}

#[test]
fn parallel_rlc_rings_at_its_natural_frequency_and_damping() {
    let sys = system("multi_domain.bg", Some("ParallelRlc"));
    let trace = run(&sys);
    let (w0, zeta, current, c) = (100.0_f64, 0.1_f64, 2.0, 1e-3);
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let il = column(&trace, &sys, "il");
    let vc = column(&trace, &sys, "vc");
    let mut worst = 0.0_f64;
    for (k, &t) in trace.t.iter().enumerate() {
        let decay = (-zeta * w0 * t).exp();
        let want_il = current
            * (1.0 - decay * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()));
        let want_vc = current / (wd * c) * decay * (wd * t).sin();
        worst = worst
            .max((il[k] - want_il).abs())
            .max((vc[k] - want_vc).abs() / 20.0);
    }
    assert_eq!(trace.len(), 101);
    assert!(worst < 1e-7, "{worst}");
}

#[test]
fn hydraulic_cylinder_settles_at_pressure_times_area_over_stiffness() {
    let sys = system("multi_domain.bg", Some("Cylinder"));
    let trace = run(&sys);
    assert_close("force", at(&trace, &sys, "force", 2.0), 1e6 * 20e-4, 1e-9);
    assert_close("x", at(&trace, &sys, "x", 2.0), 1e6 * 20e-4 / 1e5, 1e-9);
    assert!(at(&trace, &sys, "q", 2.0).abs() < 1e-12);
}

#[test]
fn a_bond_into_port_2_of_a_transformer_warns_and_keeps_the_law() {
    let (sys, diags) = compile("reversed_two_port.bg", None);
    let two_port: Vec<&Diagnostic> = diags
        .iter()
        .filter(|d| d.code == "R034" && d.message.contains("port 2 of TF `tf`"))
        .collect();
    assert_eq!(two_port.len(), 1, "{diags:#?}");
    assert_eq!(two_port[0].severity, Severity::Warning);
    assert_eq!(
        two_port[0].hint.as_deref(),
        Some("power enters at `tf.1` and leaves at `tf.2`")
    );
    let sys = sys.expect("a warning only");
    let trace = run(&sys);
    assert_close("r.f", at(&trace, &sys, "r_f", 0.0), 5.0, 1e-12);
    assert_close("s.f", at(&trace, &sys, "s_f", 0.0), 2.5, 1e-12);
}

#[test]
fn a_start_momentum_on_a_rigidly_coupled_inertia_is_reported_as_unused() {
    let (sys, diags) = compile("dependent_initial_state.bg", Some("DependentInitialState"));
    let unused: Vec<&Diagnostic> = diags.iter().filter(|d| d.code == "E012").collect();
    assert_eq!(unused.len(), 1, "{diags:#?}");
    assert_eq!(unused[0].severity, Severity::Warning);
    assert!(
        unused[0].message.contains("`p0` of `b`") && unused[0].message.contains("`a`"),
        "{}",
        unused[0].message
    );
    let sys = sys.expect("a warning only");
    let trace = run(&sys);
    assert_close("v", at(&trace, &sys, "v", 1.0), 1.0, 1e-12);
}

#[test]
fn the_stdlib_inertias_at_rest_give_no_unused_initial_state_warning() {
    // The geared drive's load inertia is rigidly coupled to the rotor; its p0 is
    // absent, and the stdlib's `p0 = m*v0` forms are zero at their defaults.
    let (_, diags) = compile("multi_domain.bg", Some("Drive"));
    assert!(diags.iter().all(|d| d.code != "E012"), "{diags:#?}");
}

#[test]
fn a_conflict_through_transformers_names_both_chains() {
    let (sys, diags) = compile("conflict_chain.bg", None);
    assert!(sys.is_none());
    let conflict = diags
        .iter()
        .find(|d| d.code == "C001")
        .unwrap_or_else(|| panic!("{diags:#?}"));
    let labels: Vec<&str> = conflict
        .secondary
        .iter()
        .map(|l| l.message.as_str())
        .collect();
    for want in [
        "causality fixed by `a` (Se)",
        "causality fixed by `b` (Se)",
        "passed through `tf` (TF)",
        "passed on by 0-junction `far`",
    ] {
        assert!(labels.contains(&want), "{want} missing from {labels:?}");
    }
}

#[test]
fn a_bond_into_a_port_where_power_leaves_is_an_error_with_the_spelling() {
    let (sys, diags) = compile("leaving_port_reversed.bg", None);
    assert!(sys.is_none());
    let error = diags
        .iter()
        .find(|d| d.code == "R026")
        .unwrap_or_else(|| panic!("{diags:#?}"));
    assert!(error.message.contains("power leaves the capsule at `w.o`"));
    assert_eq!(error.hint.as_deref(), Some("write `w -> j`"));
}

#[test]
fn a_wheatstone_bridge_is_one_algebraic_loop_with_the_nodal_solution() {
    let (sys, diags) = compile("networks.bg", Some("Bridge"));
    assert!(
        codes(&diags, Severity::Note).contains(&"E005"),
        "{diags:#?}"
    );
    let sys = sys.expect("compiles");
    let trace = run(&sys);
    for (name, want) in [
        ("vb", 126.0 / 17.0),
        ("vc", 116.0 / 17.0),
        ("i", 71.0 / 17.0),
        ("i5", 2.0 / 17.0),
    ] {
        assert_close(name, at(&trace, &sys, name, 1.0), want, 1e-12);
    }
}

#[test]
fn storage_rigidly_coupled_through_transformers_and_gyrators_shares_one_state() {
    let (sys, diags) = compile("networks.bg", Some("Coupled"));
    let notes = codes(&diags, Severity::Note);
    assert_eq!(
        notes.iter().filter(|c| **c == "E007").count(),
        3,
        "{diags:#?}"
    );
    let sys = sys.expect("compiles");
    assert_eq!(sys.states.len(), 3, "one state per coupled pair");
    let trace = run(&sys);
    for t in [0.5, 1.0, 2.0] {
        assert_close("q1", at(&trace, &sys, "q1", t), 0.8 * t, 1e-9);
        assert_close("q2", at(&trace, &sys, "q2", t), 0.4 * t, 1e-9);
        assert_close("v1", at(&trace, &sys, "v1", t), t / 19.0, 1e-9);
        assert_close("v2", at(&trace, &sys, "v2", t), 3.0 * t / 19.0, 1e-9);
        assert_close("v3", at(&trace, &sys, "v3", t), t / 5.0, 1e-9);
        assert_close("e3", at(&trace, &sys, "e3", t), 2.0 * t / 5.0, 1e-9);
    }
}

#[test]
fn affine_r_laws_without_a_direct_inverse_are_announced_as_symbolic() {
    let (sys, diags) = compile("affine_r_laws.bg", None);
    let warnings = codes(&diags, Severity::Warning);
    assert_eq!(warnings, ["E011", "E011", "E011"], "{diags:#?}");
    let sys = sys.expect("compiles");
    assert!(
        sys.steps
            .iter()
            .all(|s| !matches!(s, ode::Step::Newton { .. })),
        "no iteration at run time"
    );
    let trace = run(&sys);
    for k in 0..=6 {
        let t = 0.5 * f64::from(k);
        let e = 6.0 * t.cos();
        let kink = if e > 0.0 { e / 2.0 } else { e / 3.0 };
        assert_close("two", at(&trace, &sys, "two_f", t), 2.0, 1e-12);
        assert_close("half", at(&trace, &sys, "half_f", t), 18.0, 1e-12);
        assert_close("kink", at(&trace, &sys, "kink_f", t), kink, 1e-12);
    }
}

#[test]
fn a_dependent_inertia_with_an_affine_law_is_not_announced_as_numerical() {
    let (sys, diags) = compile("dependent_laws.bg", None);
    let numeric: Vec<&str> = diags
        .iter()
        .filter(|d| d.code == "E004")
        .map(|d| d.message.split('`').nth(1).expect("a name"))
        .collect();
    assert_eq!(numeric, ["b2"], "{diags:#?}");
    assert!(
        diags.iter().any(|d| d.severity == Severity::Note
            && d.message.contains("`b` is solved for p symbolically")),
        "{diags:#?}"
    );
    let sys = sys.expect("compiles");
    let trace = run(&sys);
    assert_close("v", at(&trace, &sys, "v", 0.5), 9.0 / 7.0, 1e-9);
    assert_close("v", at(&trace, &sys, "v", 1.0), 18.0 / 7.0, 1e-9);
    assert_close("v2", at(&trace, &sys, "v2", 1.0), 2.0, 1e-7);
}

#[test]
fn capsule_inputs_outputs_and_dotted_probes_carry_the_hand_signals() {
    let sys = system("signals.bg", None);
    let trace = run(&sys);
    for t in [0.5_f64, 1.0] {
        let decay = (-4.0 * t).exp();
        let v = 1.5 * (t - 0.25 + decay / 4.0);
        let x = 1.5 * (t * t / 2.0 - t / 4.0 + (1.0 - decay) / 16.0);
        let v2 = (1.0 - decay) / 2.0;
        assert_close("pe", at(&trace, &sys, "pe", t), 6.0 * t, 1e-12);
        assert_close("v", at(&trace, &sys, "v", t), v, 1e-8);
        assert_close("x", at(&trace, &sys, "x", t), x, 1e-8);
        assert_close("tw", at(&trace, &sys, "tw", t), 6.0 * t, 1e-12);
        assert_close("v2", at(&trace, &sys, "v2", t), v2, 1e-8);
        assert_close("r3f", at(&trace, &sys, "r3f", t), v2 + 2.0, 1e-8);
        assert_close("oc", at(&trace, &sys, "oc", t), 7.0, 1e-15);
        assert_close("ou", at(&trace, &sys, "ou", t), 6.0, 1e-15);
    }
    let overrides = [("mass".to_string(), 4.0)];
    let trace = simulate(&sys, &overrides, &SolverArgs::default());
    assert_close("ou", at(&trace, &sys, "ou", 1.0), 8.0, 1e-15);
    assert_close("oc", at(&trace, &sys, "oc", 1.0), 7.0, 1e-15);
}

#[test]
fn two_masses_started_in_their_first_mode_stay_in_it_with_constant_energy() {
    let sys = system("two_mass_mode.bg", None);
    let trace = run(&sys);
    let phi = (1.0 + 5.0_f64.sqrt()) / 2.0;
    let w1 = ((3.0 - 5.0_f64.sqrt()) / 2.0).sqrt();
    let energy = (1.0 + (1.0 - phi).powi(2)) / 2.0;
    let (x1, rel, e) = (
        column(&trace, &sys, "x1"),
        column(&trace, &sys, "rel"),
        column(&trace, &sys, "energy"),
    );
    assert_eq!(trace.len(), 41);
    for (k, &t) in trace.t.iter().enumerate() {
        let c = (w1 * t).cos();
        assert!((x1[k] - c).abs() < 1e-7, "x1 at {t}: {} vs {c}", x1[k]);
        assert!((rel[k] - (1.0 - phi) * c).abs() < 1e-7, "rel at {t}");
        assert!((e[k] - energy).abs() < 1e-7, "energy at {t}: {}", e[k]);
    }
}

#[test]
fn a_start_speed_on_a_geared_stdlib_inertia_is_reported_and_a_default_one_is_not() {
    let (sys, diags) = compile("dependent_initial_state.bg", Some("GearedInertias"));
    let unused: Vec<&str> = diags
        .iter()
        .filter(|d| d.code == "E012")
        .map(|d| d.message.as_str())
        .collect();
    assert_eq!(unused.len(), 1, "{diags:#?}");
    assert!(unused[0].contains("`p0` of `b.rotor`"), "{}", unused[0]);
    let sys = sys.expect("warnings only");
    let trace = run(&sys);
    assert_close("wb", at(&trace, &sys, "wb", 1.0), 2.0, 1e-12);
    assert_close("wc", at(&trace, &sys, "wc", 1.0), 2.0, 1e-12);
}

#[test]
fn a_param_named_p_or_q_is_read_in_elements_without_that_state() {
    let (sys, diags) = compile("pressure_named_p.bg", None);
    assert!(diags.is_empty(), "{diags:#?}");
    let sys = sys.expect("compiles");
    let trace = run(&sys);
    assert_close("force", at(&trace, &sys, "force", 2.0), 1e6 * 20e-4, 1e-9);
    assert_close("leak", at(&trace, &sys, "leak", 2.0), 1e-3 / 60.0, 1e-12);
}
