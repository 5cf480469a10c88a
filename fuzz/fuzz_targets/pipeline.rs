//! Fuzz target: any bytes as a `.bg` main file go through parse → resolve/flatten
//! (an in-memory world with the embedded stdlib) → causality → equations without a
//! panic, a hang or a stack overflow; every diagnostic's span lies inside its file.
#![no_main]

use bgc_compiler::{MemoryWorld, World, causality, equations, frontend};
use bgc_parser::{Diagnostic, has_errors};
use libfuzzer_sys::fuzz_target;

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

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let mut world = MemoryWorld::new();
    let main = world.add_file("fuzz.bg", &text);
    let (graph, diags) = frontend::lower(&mut world, main, None);
    check_spans(&world, &diags);
    let Some(graph) = graph else { return };
    let (assignment, diags) = causality::assign(&graph);
    check_spans(&world, &diags);
    let Some(assignment) = assignment.filter(|_| !has_errors(&diags)) else { return };
    let (_system, diags) = equations::generate(&graph, &assignment);
    check_spans(&world, &diags);
});
