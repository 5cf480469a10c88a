//! Fuzz target: the fuzzer's bytes choose a generated bond graph (tests/src/generator.rs),
//! which is compiled and, when it compiles, interpreted for a short, step-capped run
//! with a solver the bytes also choose: no panic, no hang, and a run either reaches
//! its end or says why not.
#![no_main]

#[path = "../../tests/src/generator.rs"]
#[allow(dead_code)]
mod generator;

use bgc_compiler::interp::Program;
use bgc_compiler::{MemoryWorld, causality, equations, frontend};
use bgc_parser::has_errors;
use bgc_runtime::{Options, SolverKind, simulate};
use generator::{Draw, Shape, model};
use libfuzzer_sys::fuzz_target;

const SOLVERS: [SolverKind; 5] = [
    SolverKind::Dopri5,
    SolverKind::Rosenbrock23,
    SolverKind::Radau5,
    SolverKind::Rk4,
    SolverKind::Auto,
];

fuzz_target!(|data: &[u8]| {
    let mut draw = Draw::from_bytes(data);
    let solver = SOLVERS[draw.below(SOLVERS.len())];
    let shape = Shape {
        passive: draw.chance(50),
        max_junctions: 1 + draw.below(8),
        capsules: draw.chance(70),
    };
    let generated = model(&mut draw, shape);
    let mut world = MemoryWorld::new();
    let main = world.add_file("gen.bg", &generated.text);
    let (graph, diags) = frontend::lower(&mut world, main, None);
    assert!(!has_errors(&diags) || graph.is_none());
    let Some(graph) = graph else { return };
    let (assignment, diags) = causality::assign(&graph);
    let Some(assignment) = assignment.filter(|_| !has_errors(&diags)) else { return };
    let (system, _) = equations::generate(&graph, &assignment);
    let Some(system) = system else { return };
    let mut program = Program::new(&system, &[]).expect("no overrides");
    let options = Options {
        t_end: 0.2,
        solver,
        max_step: Some(0.01),
        max_steps: 2_000,
        ..Options::default()
    };
    let trace = simulate(&mut program, &options, &mut |_| {});
    if trace.status.is_ok() {
        assert_eq!(trace.t.last().copied(), Some(0.2), "{}", generated.text);
    }
});
