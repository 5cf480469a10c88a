//! Every example model under `models/` must get a causality without conflicts (they
//! are meant to simulate), and an assignment with a stroke on every bond.

use bgc_compiler::causality::assign_with_report;
use bgc_compiler::{MemoryWorld, frontend};

#[test]
fn every_example_model_assigns_without_conflict() {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut paths: Vec<_> = std::fs::read_dir(&folder)
        .expect("models folder")
        .map(|entry| entry.expect("entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "bg"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty(), "no models found in {}", folder.display());
    for path in paths {
        let name = path
            .file_name()
            .expect("a file")
            .to_string_lossy()
            .into_owned();
        let text = std::fs::read_to_string(&path).expect("readable");
        let mut world = MemoryWorld::new();
        let main = world.add_file(&name, &text);
        let (graph, diagnostics) = frontend::lower(&mut world, main, None);
        let Some(graph) = graph else {
            panic!("{name}: front-end errors {diagnostics:#?}")
        };
        let outcome = assign_with_report(&graph);
        assert!(
            outcome.diagnostics.is_empty(),
            "{name}: {:#?}",
            outcome.diagnostics
        );
        let assignment = outcome.assignment.expect("no conflict, so an assignment");
        assert_eq!(assignment.effort_by.len(), graph.bonds.len(), "{name}");
    }
}
