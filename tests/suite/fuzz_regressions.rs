//! Inputs the fuzzers (fuzz/fuzz_targets) found crashing, kept as tests: each runs the
//! shape that crashed through the same path and asserts the right answer.

use bgc_compiler::interp::Program;
use bgc_runtime::{Options, SolverKind, simulate};
use bgc_tests::compile::compile_text;

/// A fuzzer's input kept in `tests/data/fuzz/`.
fn fuzz_input(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/fuzz")
        .join(name);
    std::fs::read_to_string(path).expect("the fuzz input")
}

/// `interp` target, input `=A`: a generated model with no storage element (a source
/// into a resistor) made the implicit solvers factor a 0×0 iteration matrix, and
/// nalgebra's LU solve panicked. Every solver must now run it; f = e / r = 1 / 2.
#[test]
fn a_model_without_states_runs_with_every_solver() {
    let text = "model NoState {\n    Se push (e = 1);\n    R damper (r = 2);\n    push -> damper;\n    output f = damper.f;\n}\n";
    let system = compile_text(text).system.expect("compiles");
    assert!(system.states.is_empty());
    for solver in [
        SolverKind::Dopri5,
        SolverKind::Rosenbrock23,
        SolverKind::Radau5,
        SolverKind::Rk4,
        SolverKind::Auto,
    ] {
        let mut program = Program::new(&system, &[]).expect("no overrides");
        let options = Options {
            t_end: 0.2,
            solver,
            interval: Some(0.05),
            ..Options::default()
        };
        let trace = simulate(&mut program, &options, &mut |_| {});
        assert!(trace.status.is_ok(), "{solver:?}: {:?}", trace.status);
        assert_eq!(trace.t.last().copied(), Some(0.2), "{solver:?}");
        assert_eq!(trace.t.len(), 5, "{solver:?}: rows at 0, 0.05, …, 0.2");
        for row in 0..trace.t.len() {
            assert_eq!(trace.row(row), [0.5], "{solver:?} at row {row}");
        }
    }
}

/// `pipeline` target, session 3 (timeout after 3 s): the R043 doubling tree with `A3`
/// misspelt `Aif3`, so every capsule from `A4` up holds only instances of an unknown
/// capsule. The size prediction counted elements only, found none, and flattening
/// built 2^37 empty instances with an unknown-name diagnostic each. Instances and
/// unknown declarations now count too: `A40` is refused (R043) before
/// it is flattened, with no flood of diagnostics.
#[test]
fn a_doubling_tree_of_unknown_capsules_is_refused_before_flattening() {
    let text = fuzz_input("timeout_unknown_capsule_tree.bg");
    let compiled = compile_text(&text);
    assert!(compiled.system.is_none());
    let codes: Vec<&str> = compiled.diags.iter().map(|d| d.code).collect();
    assert!(codes.contains(&"R043"), "{codes:?}");
    assert!(
        codes.len() <= 10,
        "a flood of {} diagnostics: {codes:?}",
        codes.len()
    );
    let too_large = compiled
        .diags
        .iter()
        .find(|d| d.code == "R043")
        .expect("R043");
    // A4 = 2 unknown declarations; A(k+1) = 2·(16 + A(k)): A40 = 34·2^36 − 32.
    assert!(
        too_large
            .message
            .contains(&format!("{}", 34 * (1u64 << 36) - 32)),
        "{}",
        too_large.message
    );
}

/// `pipeline` target, session 3 (timeout after 3 s): the doubling tree cut to A24…A40
/// with `A23` unknown. The tree is under the size cap (A40 = 2^18 − 2 units), but each
/// of the 2^16 `A24` instances reported R015 for both of its `A23`s, with a
/// did-you-mean search each: 131,072 diagnostics. A mistake in a capsule's text is now
/// reported once per place in the text: one R015 for each of the two declarations.
#[test]
fn an_unknown_kind_in_a_capsule_of_65536_instances_is_reported_once_per_declaration() {
    let text = fuzz_input("timeout_unknown_kind_per_instance.bg");
    let compiled = compile_text(&text);
    assert!(compiled.system.is_none());
    let codes: Vec<&str> = compiled.diags.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["R015", "R015"], "{codes:?}");
    let lines: Vec<u32> = compiled
        .diags
        .iter()
        .map(|d| d.primary.span.start)
        .collect();
    assert_ne!(lines[0], lines[1], "the two declarations `A23 a; A23 b;`");
}

/// `pipeline` target, session 3 (timeout after 3 s): the doubling tree with `A9`…`A19`
/// erased, so `A20` names an unknown `A19`. Counting an instance like an element, A40
/// came to 2^22 − 2, under the cap, and flattening its 2^21 empty instances took 20.8 s
/// and 1.2 GB. An instance now counts 16 (`INSTANCE_COST`): A20 = 2, A(k+1) = 2·(16 +
/// A(k)), so A40 = 34·2^20 − 32 = 35,651,552, past the cap, refused before flattening.
#[test]
fn a_tree_of_two_million_empty_instances_is_refused_before_flattening() {
    let text = fuzz_input("timeout_empty_instances_under_the_element_cap.bg");
    let compiled = compile_text(&text);
    let too_large = compiled
        .diags
        .iter()
        .find(|d| d.code == "R043")
        .expect("R043");
    assert!(
        too_large.message.contains("35651552"),
        "{}",
        too_large.message
    );
}
