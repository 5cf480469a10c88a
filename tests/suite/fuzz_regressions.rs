//! Inputs the fuzzers (fuzz/fuzz_targets) found crashing, kept as tests: each runs the
//! shape that crashed through the same path and asserts the right answer.

use bgc_compiler::interp::Program;
use bgc_runtime::{Options, SolverKind, simulate};
use bgc_tests::compile::compile_text;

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
