//! Property tests on generated bond graphs (tests/src/generator.rs): compiling never
//! panics, simulating what compiles never panics, and a passive graph never gains
//! stored energy beyond the solver's tolerance.

use bgc_compiler::interp::Program;
use bgc_runtime::{Options, SolverKind, Trace, simulate};
use bgc_tests::compile::compile_text;
use bgc_tests::generator::{Draw, Shape, model};
use proptest::prelude::*;

fn shape(passive: bool, max_junctions: usize) -> Shape {
    Shape {
        passive,
        max_junctions,
        capsules: true,
    }
}

/// A short interpreted run of `text`; `None` when it does not compile.
fn run(text: &str, options: &Options) -> Option<Trace> {
    let compiled = compile_text(text);
    let system = compiled.system?;
    let mut program = Program::new(&system, &[]).expect("no overrides, so no override error");
    Some(simulate(&mut program, options, &mut |_| {}))
}

fn short_run() -> Options {
    Options {
        t_end: 0.5,
        max_steps: 20_000,
        ..Options::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// (a) Any generated model, sources and all, compiles or is rejected with
    /// diagnostics; each error names a code; (b) what compiles simulates without a
    /// panic and either reaches the end or says why not.
    #[test]
    fn generated_models_compile_and_run_without_panics(seed in any::<u64>(), passive in any::<bool>()) {
        let generated = model(&mut Draw::from_seed(seed), shape(passive, 6));
        let compiled = compile_text(&generated.text);
        for diag in &compiled.diags {
            prop_assert!(!diag.code.is_empty() && !diag.message.is_empty(), "{:?}", diag);
        }
        if let Some(system) = compiled.system {
            let mut program = Program::new(&system, &[]).expect("no overrides");
            let trace = simulate(&mut program, &short_run(), &mut |_| {});
            if trace.status.is_ok() {
                prop_assert_eq!(*trace.t.last().unwrap(), 0.5, "{}", generated.text);
            }
            prop_assert!(trace.y.iter().all(|y| y.is_finite()) || trace.status.is_err());
        }
    }

    /// (c) Passive graphs (sources absent or zero, positive R, TF/GY lossless): the
    /// stored energy Σ p²/2m + Σ k q²/2 never rises above its running maximum by more
    /// than the solver's own error budget (rtol relative to the peak, atol absolute,
    /// with a factor of 100 for error accumulation over the run).
    #[test]
    fn passive_graphs_never_gain_energy(seed in any::<u64>()) {
        let generated = model(&mut Draw::from_seed(seed), shape(true, 5));
        let options = Options {
            t_end: 2.0,
            rtol: 1e-9,
            atol: 1e-11,
            solver: SolverKind::Dopri5,
            max_steps: 200_000,
            ..Options::default()
        };
        if let Some(trace) = run(&generated.text, &options) {
            prop_assert!(trace.status.is_ok(), "{:?}\n{}", trace.status, generated.text);
            let energy = trace.column(0);
            let mut peak = energy[0];
            prop_assert!(peak >= 0.0);
            for (i, &e) in energy.iter().enumerate() {
                let tolerance = 100.0 * (options.rtol * peak + options.atol);
                prop_assert!(
                    e <= peak + tolerance,
                    "energy rose from {} to {} at t = {}\n{}", peak, e, trace.t[i], generated.text
                );
                peak = peak.max(e);
            }
        }
    }
}

/// The property above can fail: a non-passive graph (a constant source driving a
/// spring from rest) gains energy, and the same check detects it.
#[test]
fn the_energy_check_detects_a_driven_graph() {
    let text = "model Driven {\n    1 j; Se push (e = 1); C k1 (k = 1, q0 = 0); I m1 (m = 1, p0 = 0);\n    push -> j; j -> k1; j -> m1;\n    output energy = m1.p^2/(2*1) + 1*k1.q^2/2;\n}\n";
    let trace = run(text, &Options::default()).expect("compiles");
    // Undamped: q = 1 − cos t, p = sin t, energy = (sin²t + (1 − cos t)²)/2 = 1 − cos t.
    let energy = trace.column(0);
    let last = *energy.last().unwrap();
    assert!((last - (1.0 - 1f64.cos())).abs() < 1e-5, "{last}");
    assert!(last > energy[0] + 0.4);
}

/// The generator yields models of every ingredient and most compile: a generator that
/// only ever produced rejected models would make the properties above vacuous.
#[test]
fn most_generated_models_compile_and_have_states() {
    let (mut compiled, mut with_states, mut capsules) = (0, 0, 0);
    for seed in 0..60 {
        let generated = model(&mut Draw::from_seed(seed), shape(true, 5));
        capsules +=
            usize::from(generated.text.contains("Cell ") || generated.text.contains("Link "));
        if let Some(system) = compile_text(&generated.text).system {
            compiled += 1;
            with_states += usize::from(!system.states.is_empty());
        }
    }
    assert!(
        compiled >= 30,
        "only {compiled} of 60 passive models compile"
    );
    assert!(
        with_states >= 20,
        "only {with_states} compiled models have states"
    );
    assert!(capsules >= 10, "only {capsules} models use a capsule");
}
