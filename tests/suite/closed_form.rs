//! The thesis's linear models against closed forms derived by hand: SDOF base
//! excitation (passive, Eq. 3; skyhook, Eq. 4) by simulation and by `bgc freq`'s exact
//! linearization, the DC motor's two-pole step response and an R–C discharge.

use std::path::{Path, PathBuf};

use bgc_cli::args::{FreqArgs, ModelArgs, SolverArgs};
use bgc_cli::{commands, freq, pipeline, run};
use bgc_compiler::interp::Program;
use bgc_compiler::ode;
use bgc_runtime::Trace;
use nalgebra::Complex;

/// A file of the workspace (`models/…`, `tests/data/…`).
pub(crate) fn workspace_file(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

/// The equations of a model file, through the CLI's own pipeline.
pub(crate) fn build_model(relative: &str) -> ode::System {
    let args = ModelArgs {
        file: workspace_file(relative),
        model: None,
        libs: Vec::new(),
        stdlib: None,
    };
    match pipeline::build(&args) {
        Ok((_session, _graph, system)) => system,
        Err(err) => panic!("{relative} does not compile: {err:?}"),
    }
}

/// One interpreted run with parameter overrides and solver flags, as `bgc sim` does it.
pub(crate) fn simulate(
    system: &ode::System,
    overrides: &[(String, f64)],
    solver: &SolverArgs,
) -> Trace {
    let mut program = Program::new(system, overrides).expect("valid overrides");
    let options = run::options(program.settings(), solver).expect("valid solver settings");
    let trace = bgc_runtime::simulate(&mut program, &options, &mut |_| {});
    if let Err(err) = &trace.status {
        panic!("{} failed: {err:?}", system.name);
    }
    trace
}

/// The recorded values of output `name`.
pub(crate) fn column(trace: &Trace, system: &ode::System, name: &str) -> Vec<f64> {
    let index = system
        .outputs
        .iter()
        .position(|o| o.name == name)
        .unwrap_or_else(|| panic!("{} has no output `{name}`", system.name));
    trace.column(index)
}

/// Half the peak-to-peak of `values` over samples with `t >= from`.
pub(crate) fn amplitude_after(trace: &Trace, values: &[f64], from: f64) -> f64 {
    let (lo, hi) = trace
        .t
        .iter()
        .zip(values)
        .filter(|(t, _)| **t >= from)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, &v)| {
            (lo.min(v), hi.max(v))
        });
    (hi - lo) / 2.0
}

/// Thesis Eq. 3, passive base excitation: |X/Y| = sqrt((1 + (2ζr)²)/((1 − r²)² + (2ζr)²)).
/// From m ẍ = −c(ẋ − ẏ) − k(x − y): X/Y = (k + jcω)/(k − mω² + jcω); divide by k.
pub(crate) fn passive_transmissibility(zeta: f64, r: f64) -> f64 {
    let damping = (2.0 * zeta * r).powi(2);
    ((1.0 + damping) / ((1.0 - r * r).powi(2) + damping)).sqrt()
}

/// Thesis Eq. 4, ideal skyhook: m ẍ = −c ẋ − k(x − y), so X/Y = k/(k − mω² + jcω),
/// |X/Y| = 1/sqrt((1 − r²)² + (2ζr)²).
pub(crate) fn skyhook_transmissibility(zeta: f64, r: f64) -> f64 {
    1.0 / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt()
}

/// Both SDOF models: k = 2000 N/m, m = 20 kg, so ω_n = 10 rad/s.
const OMEGA_N: f64 = 10.0;
const RATIOS: [f64; 5] = [0.5, 1.0, 1.5, 2.0, 3.0];

/// Steady-state |v_body|/|v_base| (= the displacement ratio, both being sinusoids of
/// the same ω) for each frequency ratio, from simulation.
///
/// Both models have the characteristic polynomial s² + 2ζω_n s + ω_n², so the
/// slowest transient decays as e^{−σt} with σ = ω_n ζ (ζ ≤ 1) or
/// ω_n (ζ − sqrt(ζ² − 1)) (ζ > 1). After 12/σ it is below e^{−12} ≈ 6e-6 of its start
/// (of the order of the base amplitude), far inside 1%; the amplitude is measured over
/// the following three periods, sampled 400 times a period (sampling a peak at most
/// half a sample off under-reads it by 1 − cos(π/400) ≈ 3e-5).
fn simulated_ratios(model: &str, zeta: f64) -> Vec<(f64, f64)> {
    let system = build_model(model);
    let sigma = if zeta <= 1.0 {
        OMEGA_N * zeta
    } else {
        OMEGA_N * (zeta - (zeta * zeta - 1.0).sqrt())
    };
    RATIOS
        .iter()
        .map(|&r| {
            let w = r * OMEGA_N;
            let period = std::f64::consts::TAU / w;
            let settle = 12.0 / sigma;
            let solver = SolverArgs {
                t_end: Some(settle + 3.0 * period),
                interval: Some(period / 400.0),
                ..SolverArgs::default()
            };
            let overrides = [("zeta".to_string(), zeta), ("w".to_string(), w)];
            let trace = simulate(&system, &overrides, &solver);
            let body = amplitude_after(&trace, &column(&trace, &system, "v_body"), settle);
            // The base velocity is a·w·cos(wt) with a = 0.01 m (the model's amplitude).
            (r, body / (0.01 * w))
        })
        .collect()
}

fn check_ratios(model: &str, zeta: f64, closed_form: fn(f64, f64) -> f64) {
    for (r, simulated) in simulated_ratios(model, zeta) {
        let exact = closed_form(zeta, r);
        let error = (simulated - exact).abs() / exact;
        println!("{model} zeta={zeta} r={r}: simulated {simulated:.6}, Eq. {exact:.6}");
        assert!(
            error < 0.01,
            "{model} ζ = {zeta}, r = {r}: {simulated} vs {exact}"
        );
    }
}

#[test]
fn passive_sdof_transmissibility_zeta_0_2() {
    check_ratios("models/sdof_passive.bg", 0.2, passive_transmissibility);
}

#[test]
fn passive_sdof_transmissibility_zeta_0_5() {
    check_ratios("models/sdof_passive.bg", 0.5, passive_transmissibility);
}

#[test]
fn passive_sdof_transmissibility_zeta_1_2() {
    check_ratios("models/sdof_passive.bg", 1.2, passive_transmissibility);
}

#[test]
fn skyhook_sdof_transmissibility_zeta_0_2() {
    check_ratios("models/sdof_skyhook.bg", 0.2, skyhook_transmissibility);
}

#[test]
fn skyhook_sdof_transmissibility_zeta_0_5() {
    check_ratios("models/sdof_skyhook.bg", 0.5, skyhook_transmissibility);
}

#[test]
fn skyhook_sdof_transmissibility_zeta_1_2() {
    check_ratios("models/sdof_skyhook.bg", 1.2, skyhook_transmissibility);
}

#[test]
fn closed_forms_agree_with_their_special_values() {
    // At r = 1: passive sqrt(1 + 4ζ²)/(2ζ), skyhook 1/(2ζ); at r = sqrt(2) the passive
    // curve passes through 1 for every ζ (the classic crossover).
    assert!((passive_transmissibility(0.2, 1.0) - 1.16_f64.sqrt() / 0.4).abs() < 1e-15);
    assert!((skyhook_transmissibility(0.2, 1.0) - 2.5).abs() < 1e-15);
    for zeta in [0.2, 0.5, 1.2] {
        assert!((passive_transmissibility(zeta, 2.0_f64.sqrt()) - 1.0).abs() < 1e-14);
    }
}

#[test]
fn dc_motor_step_response_is_the_two_pole_closed_form() {
    // L di/dt = V − R i − K ω, J dω/dt = K i − b ω (J = 0.01, b = 0.1, K = 0.01, R = 1,
    // L = 0.5, V = 1). Characteristic polynomial s² + (R/L + b/J) s + (R b + K²)/(L J)
    // = s² + 12 s + 20.02: s = −6 ± sqrt(36 − 20.02). From rest, ω(0) = 0 and
    // ω'(0) = K i(0)/J = 0, so ω(t) = ω∞ (1 + (s2 e^{s1 t} − s1 e^{s2 t})/(s1 − s2)),
    // ω∞ = K V/(R b + K²).
    let (j, b, k, r, l, v): (f64, f64, f64, f64, f64, f64) = (0.01, 0.1, 0.01, 1.0, 0.5, 1.0);
    let sum = r / l + b / j;
    let product = (r * b + k * k) / (l * j);
    let root = (sum * sum / 4.0 - product).sqrt();
    let (s1, s2) = (-sum / 2.0 + root, -sum / 2.0 - root);
    let w_inf = k * v / (r * b + k * k);
    assert!((s1 + 2.0025).abs() < 1e-4 && (s2 + 9.9975).abs() < 1e-4);

    let system = build_model("models/dc_motor.bg");
    let trace = simulate(&system, &[], &SolverArgs::default());
    let speed = column(&trace, &system, "speed");
    assert!(trace.len() > 2000, "the 1 ms grid over 3 s");
    let mut worst = 0.0_f64;
    for (&t, &w) in trace.t.iter().zip(&speed) {
        let exact = w_inf * (1.0 + (s2 * (s1 * t).exp() - s1 * (s2 * t).exp()) / (s1 - s2));
        worst = worst.max((w - exact).abs());
    }
    println!("dc motor: worst |ω − closed form| = {worst:e} rad/s (ω∞ = {w_inf})");
    assert!(worst < 1e-6, "{worst}");
    // And the run reaches the steady state: 3 s is 6 slow time constants.
    let last = *speed.last().expect("rows");
    assert!((last - w_inf).abs() < 0.01 * w_inf, "{last}");
}

#[test]
fn rc_discharge_is_an_exponential() {
    // v_C(t) = v0 e^{−t/(R C)}, R C = 1 kΩ · 1 mF = 1 s, v0 = 2 V.
    let system = build_model("tests/data/thesis/rc_discharge.bg");
    let trace = simulate(&system, &[], &SolverArgs::default());
    let v_c = column(&trace, &system, "v_c");
    let mut worst = 0.0_f64;
    for (&t, &v) in trace.t.iter().zip(&v_c) {
        worst = worst.max((v - 2.0 * (-t).exp()).abs());
    }
    println!(
        "rc: worst |v_C − 2 e^(−t)| = {worst:e} V over {} rows",
        trace.len()
    );
    assert_eq!(trace.len(), 501);
    assert!(worst < 1e-8, "{worst}");
}

/// `bgc freq MODEL --input base --output v_body --param zeta=…`, linearized as the
/// command does it (the base's velocity in, the body's out: their ratio is the
/// displacement transmissibility).
fn sdof_linear(model: &str, zeta: f64) -> bgc_cli::freq::Linear {
    let args = FreqArgs {
        model: ModelArgs {
            file: workspace_file(model),
            model: None,
            libs: Vec::new(),
            stdlib: None,
        },
        input: "base".into(),
        output: "v_body".into(),
        from: 1.0,
        to: 50.0,
        points: 12,
        params: vec![("zeta".into(), zeta)],
        out: None,
        plot: None,
    };
    match commands::freq::linearized(&args) {
        Ok((_system, linear)) => linear,
        Err(err) => panic!("freq {model}: {err:?}"),
    }
}

/// Eq. 3 and Eq. 4 as complex ratios, for the phase: passive (k + jcω)/(k − mω² + jcω),
/// skyhook k/(k − mω² + jcω); over k, with r = ω/ω_n and c/k = 2ζ/ω_n.
fn closed_form_phase_deg(passive: bool, zeta: f64, r: f64) -> f64 {
    let den = Complex::new(1.0 - r * r, 2.0 * zeta * r);
    let num = if passive {
        Complex::new(1.0, 2.0 * zeta * r)
    } else {
        Complex::new(1.0, 0.0)
    };
    (num / den).arg().to_degrees()
}

#[test]
fn freq_matches_eq_3_and_eq_4_to_1e_9() {
    let grid = freq::log_grid(1.0, 50.0, 12);
    for (model, passive) in [
        ("models/sdof_passive.bg", true),
        ("models/sdof_skyhook.bg", false),
    ] {
        let closed_form = if passive {
            passive_transmissibility
        } else {
            skyhook_transmissibility
        };
        for zeta in [0.2, 0.5, 1.2] {
            let linear = sdof_linear(model, zeta);
            let response = linear.response(&grid);
            assert_eq!(response.len(), grid.len());
            let mut worst = 0.0_f64;
            for r in &response {
                let ratio = r.w / OMEGA_N;
                let exact = closed_form(zeta, ratio);
                let error = (r.magnitude - exact).abs() / exact;
                worst = worst.max(error);
                assert!(
                    error < 1e-9,
                    "{model} ζ = {zeta}, w = {}: {} vs {exact}",
                    r.w,
                    r.magnitude
                );
                let phase = closed_form_phase_deg(passive, zeta, ratio);
                assert!(
                    (r.phase_deg - phase).abs() < 1e-7,
                    "{model} w = {}: phase {} vs {phase}",
                    r.w,
                    r.phase_deg
                );
            }
            println!("freq {model} zeta={zeta}: worst relative error over 12 points {worst:e}");
            // Poles: the Df detectors are pure integrators (two zero eigenvalues); the
            // oscillator is s² + 2ζω_n s + ω_n², so its poles have |λ| = ω_n and damping
            // ζ when ζ < 1, and are real with product ω_n² and sum −2ζω_n when ζ > 1.
            let moving: Vec<_> = linear
                .poles()
                .into_iter()
                .filter(|p| p.natural_frequency > 1e-9)
                .collect();
            assert_eq!(moving.len(), 2, "{model}: {:?}", linear.poles());
            if zeta < 1.0 {
                for p in &moving {
                    assert!((p.natural_frequency - OMEGA_N).abs() < 1e-9 * OMEGA_N);
                    assert!((p.damping - zeta).abs() < 1e-9);
                }
            } else {
                let (l1, l2) = (moving[0].value, moving[1].value);
                assert!(l1.im.abs() < 1e-9 && l2.im.abs() < 1e-9);
                assert!((l1.re * l2.re - OMEGA_N * OMEGA_N).abs() < 1e-9 * OMEGA_N * OMEGA_N);
                assert!((l1.re + l2.re + 2.0 * zeta * OMEGA_N).abs() < 1e-9 * OMEGA_N);
            }
        }
    }
}

/// Two inertias on one rigid axle, pushed by 1 N: `right` is in differential causality
/// and its law f = p + p³ + sin p has no symbolic inverse, so its momentum w is found
/// by Newton and its rate by implicit differentiation. Closed form: the total momentum
/// is p_left + w = t (unit force from rest) and the axle speed is v = p_left = φ(w),
/// so w solves 2w + w³ + sin w = t (bisection here) and v = t − w.
#[test]
fn a_dependent_inertia_without_inverse_follows_the_implicit_closed_form() {
    let text = "model Axle {\n    Se push (e = 1);\n    1 axle;\n    I left (m = 1);\n    I right { f = p + p^3 + sin(p) };\n    push -> axle; axle -> left; axle -> right;\n    output v = left.f;\n    output w = right.p;\n    experiment { stop = 2; interval = 0.25; }\n}\n";
    let compiled = bgc_tests::compile::compile_text(text);
    let system = compiled
        .system
        .unwrap_or_else(|| panic!("{:?}", compiled.diags));
    assert_eq!(system.states.len(), 1, "only left.p is a state");
    let mut program = Program::new(&system, &[]).unwrap();
    let options = bgc_runtime::Options {
        t_end: 2.0,
        interval: Some(0.25),
        rtol: 1e-10,
        atol: 1e-12,
        ..bgc_runtime::Options::default()
    };
    let trace = bgc_runtime::simulate(&mut program, &options, &mut |_| {});
    assert!(trace.status.is_ok(), "{:?}", trace.status);
    assert_eq!(trace.len(), 9);
    for row in 0..trace.len() {
        let t = trace.t[row];
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if 2.0 * mid + mid.powi(3) + mid.sin() < t {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let w = 0.5 * (lo + hi);
        let [v_sim, w_sim] = [trace.row(row)[0], trace.row(row)[1]];
        assert!(
            (w_sim - w).abs() < 1e-8,
            "w({t}) = {w_sim}, closed form {w}"
        );
        assert!(
            (v_sim - (t - w)).abs() < 1e-8,
            "v({t}) = {v_sim}, closed form {}",
            t - w
        );
    }
}

#[test]
fn freq_at_a_single_frequency_is_one_row_of_the_first_order_response() {
    // R–C from the source to the capacitor voltage: H(jw) = 1/(1 + jwRC), RC = 1 s; at
    // w = 2 rad/s, |H| = 1/sqrt(5) and the phase is −atan(2). `--from 2 --to 2
    // --points 1` asks for that one row.
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("one.csv");
    let args = FreqArgs {
        model: ModelArgs {
            file: workspace_file("tests/data/freq/rc_lowpass.bg"),
            model: None,
            libs: Vec::new(),
            stdlib: None,
        },
        input: "supply".into(),
        output: "vc".into(),
        from: 2.0,
        to: 2.0,
        points: 1,
        params: Vec::new(),
        out: Some(out.clone()),
        plot: None,
    };
    commands::freq::run(&args).expect("a single frequency is a valid request");
    let text = std::fs::read_to_string(&out).expect("the CSV");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    assert_eq!(rows.len(), 1, "{text}");
    let (w, magnitude, phase) = (rows[0][0], rows[0][1], rows[0][2]);
    assert_eq!(w, 2.0);
    assert!(
        (magnitude - 1.0 / 5.0_f64.sqrt()).abs() < 1e-12,
        "{magnitude}"
    );
    assert!(
        (phase + 2.0_f64.atan().to_degrees()).abs() < 1e-10,
        "{phase}"
    );
}
