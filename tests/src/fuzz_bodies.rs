//! The bodies of the cargo-fuzz targets (`fuzz/fuzz_targets/*.rs` include this file by
//! `#[path]`), shared with the CI smoke run (`tests/suite/fuzz_smoke.rs`) so that what
//! the fuzzer checks also compiles and runs on every `cargo test`.

use bgc_compiler::interp::Program;
use bgc_compiler::{MemoryWorld, World, causality, equations, frontend};
use bgc_parser::{Diagnostic, has_errors};
use bgc_runtime::{Options, SolverKind, simulate};

use crate::generator::{Draw, Shape, model};

/// Every diagnostic's primary span lies inside its file.
fn check_spans(world: &MemoryWorld, diags: &[Diagnostic]) {
    for diag in diags {
        let span = diag.primary.span;
        let text = &world.source(span.file).text;
        assert!(
            span.start <= span.end && span.end as usize <= text.len(),
            "span {span:?} outside its file: {diag:?}"
        );
    }
}

/// `pipeline` target: any bytes as a `.bg` main file go through parse → resolve/flatten
/// (an in-memory world with the embedded stdlib) → causality → equations without a
/// panic, a hang or a stack overflow; every diagnostic's span lies inside its file, and
/// a stage that reports no error hands a result on. `bgc check`'s front end (which also
/// flattens each capsule no model uses, alone) keeps to the same rules, and gives the
/// model's graph whenever `lower` does.
pub fn pipeline(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let mut world = MemoryWorld::new();
    let main = world.add_file("fuzz.bg", &text);
    let (graph, diags) = frontend::lower(&mut world, main, None);
    check_spans(&world, &diags);
    assert!(
        graph.is_some() || has_errors(&diags),
        "no graph and no error: {diags:?}"
    );
    let checked = frontend::check(&mut world, main, None);
    check_spans(&world, &checked.diags);
    check_spans(&world, &checked.capsules);
    assert_eq!(
        checked.graph.is_some(),
        graph.is_some(),
        "check and lower disagree: {:?}",
        checked.diags
    );
    let Some(graph) = graph else { return };
    let (assignment, diags) = causality::assign(&graph);
    check_spans(&world, &diags);
    let Some(assignment) = assignment.filter(|_| !has_errors(&diags)) else {
        return;
    };
    let (system, diags) = equations::generate(&graph, &assignment);
    check_spans(&world, &diags);
    assert!(
        system.is_some() || has_errors(&diags),
        "no equations and no error: {diags:?}"
    );
}

const SOLVERS: [SolverKind; 5] = [
    SolverKind::Dopri5,
    SolverKind::Rosenbrock23,
    SolverKind::Radau5,
    SolverKind::Rk4,
    SolverKind::Auto,
];

/// `interp` target: the bytes choose a generated bond graph (`generator.rs`), which is
/// compiled and, when it compiles, interpreted for a short, step-capped run with a
/// solver the bytes also choose: no panic, no hang, and a run either reaches its end
/// or says why not.
pub fn interp(data: &[u8]) {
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
    let Some(assignment) = assignment.filter(|_| !has_errors(&diags)) else {
        return;
    };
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
}
