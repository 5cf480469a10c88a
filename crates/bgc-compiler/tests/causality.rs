//! Causality assignment on models written as `.bg` text: the files in
//! `tests/data/causality/` (each states `// expect: ok` or `// expect: error CNNN` on
//! its first line), and a few checks of strokes and of the dot view.

use std::path::Path;

use bgc_compiler::causality::{Outcome, assign_with_report};
use bgc_compiler::graph::{BondGraph, ElementId};
use bgc_compiler::{MemoryWorld, dot, frontend};

fn lower(name: &str, text: &str) -> (BondGraph, MemoryWorld) {
    let mut world = MemoryWorld::new();
    let main = world.add_file(name, text);
    let (graph, diagnostics) = frontend::lower(&mut world, main, None);
    let errors: Vec<_> = diagnostics.iter().filter(|d| d.is_error()).collect();
    assert!(errors.is_empty(), "{name}: front-end errors {errors:#?}");
    (graph.expect("no front-end errors"), world)
}

fn element(graph: &BondGraph, name: &str) -> ElementId {
    let index = graph.elements.iter().position(|e| *e.name == *name);
    ElementId(index.unwrap_or_else(|| panic!("no element `{name}`")) as u32)
}

/// True when the named one-port element imposes the effort on its bond.
fn imposes_effort(graph: &BondGraph, outcome: &Outcome, name: &str) -> bool {
    let id = element(graph, name);
    let bond = graph.elements[id.index()].ports[0];
    outcome
        .assignment
        .as_ref()
        .expect("no conflict")
        .imposes_effort(graph, id, bond)
}

#[test]
fn data_files_give_the_expected_codes() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/causality");
    let mut paths: Vec<_> = std::fs::read_dir(&folder)
        .expect("data folder")
        .map(|e| e.expect("entry").path())
        .collect();
    paths.sort();
    assert!(paths.len() >= 5);
    for path in paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "bg"))
    {
        let text = std::fs::read_to_string(path).expect("readable");
        let name = path
            .file_name()
            .expect("a file")
            .to_string_lossy()
            .into_owned();
        let header = text.lines().next().unwrap_or_default();
        let expected = header
            .strip_prefix("// expect: ")
            .unwrap_or_else(|| panic!("{name}: no expect header"));
        let (graph, _) = lower(&name, &text);
        let outcome = assign_with_report(&graph);
        let codes: Vec<&str> = outcome.diagnostics.iter().map(|d| d.code).collect();
        match expected.strip_prefix("error ") {
            Some(code) => {
                assert_eq!(codes, [code], "{name}");
                assert!(outcome.assignment.is_none(), "{name}");
            }
            None => {
                assert_eq!(expected, "ok", "{name}");
                assert!(codes.is_empty(), "{name}: {:#?}", outcome.diagnostics);
            }
        }
    }
}

// RLC on one 1-junction: the inductor receives effort (integral), the capacitor and
// the resistor impose effort, the source imposes effort.
#[test]
fn rlc_from_text_is_integral() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/causality/rlc_integral.bg"),
    )
    .expect("readable");
    let (graph, _) = lower("rlc.bg", &text);
    let outcome = assign_with_report(&graph);
    assert!(!imposes_effort(&graph, &outcome, "inductor"));
    assert!(imposes_effort(&graph, &outcome, "capacitor"));
    assert!(imposes_effort(&graph, &outcome, "resistor"));
    assert!(imposes_effort(&graph, &outcome, "supply"));
    assert!(outcome.report.derivative.is_empty());
}

// The second of two rigidly coupled inertias (declaration order) is derivative.
#[test]
fn coupled_inertias_from_text_report_the_second_as_derivative() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/causality/derivative_inertias.bg"),
    )
    .expect("readable");
    let (graph, _) = lower("coupled.bg", &text);
    let outcome = assign_with_report(&graph);
    assert_eq!(outcome.report.derivative, [element(&graph, "right")]);
}

// The conflict's primary label sits on the second source's bond in the text.
#[test]
fn a_conflict_points_at_the_bond_in_the_text() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/causality/two_flow_sources.bg"),
    )
    .expect("readable");
    let (graph, world) = lower("two.bg", &text);
    let outcome = assign_with_report(&graph);
    let diag = &outcome.diagnostics[0];
    let source = bgc_compiler::World::source(&world, diag.primary.span.file);
    let snippet = &source.text[diag.primary.span.range()];
    assert!(
        snippet.contains("wheel_speed"),
        "primary span covers `{snippet}`"
    );
    assert!(
        diag.notes
            .iter()
            .any(|n| n.contains("`road` (Sf) fixes the flow of 1-junction `hub`"))
    );
    let dot = dot::emit(&graph, None, &outcome.report.conflicts);
    assert_eq!(
        dot.matches("color=red").count(),
        2,
        "both source bonds drawn red"
    );
}

// Sf road → Tyre (0 node {→ 1 rel {C spring, R damper}}) → 1 wheel {I mass}. By hand:
// the Sf gets its effort from `node` (stroke at road: tail tee); mass takes wheel's
// effort (stroke at mass: head); so `node` gives wheel its effort (stroke at wheel),
// spring gives rel its effort (tail tee), and node's last bond must receive its effort
// from rel (tail tee at node), which fixes rel's flow, so damper gives effort too.
// The tyre's elements sit in `cluster_0`.
#[test]
fn golden_dot_of_a_model_with_a_capsule() {
    let text = "use stdlib::vehicle::Tyre;
model Drop {
    Sf road (f = 0);
    Tyre tyre (k = 1000);
    1 wheel;
    I mass (m = 10);
    road -> tyre.road;
    tyre.hub -> wheel;
    b_mass: wheel -> mass;
}
";
    let (graph, _) = lower("drop.bg", text);
    let outcome = assign_with_report(&graph);
    let dot = dot::emit(&graph, outcome.assignment.as_ref(), &[]);
    expect_test::expect![[r#"
        digraph "Drop" {
          rankdir=LR;
          node [shape=box, fontname="Helvetica"];
          edge [fontname="Helvetica"];
          n0 [label="Sf:road"];
          n5 [shape=circle, width=0.3, fixedsize=true, label="1", tooltip="wheel"];
          n6 [label="I:mass"];
          subgraph cluster_0 {
            label="tyre: Tyre"; style=rounded;
            n1 [shape=circle, width=0.3, fixedsize=true, label="0", tooltip="tyre.node"];
            n2 [shape=circle, width=0.3, fixedsize=true, label="1", tooltip="tyre.rel"];
            n3 [label="C:tyre.spring"];
            n4 [label="R:tyre.damper"];
          }
          n1 -> n2 [dir=both, arrowhead=lnormal, arrowtail=tee];
          n2 -> n3 [dir=both, arrowhead=lnormal, arrowtail=tee];
          n2 -> n4 [dir=both, arrowhead=lnormal, arrowtail=tee];
          n0 -> n1 [dir=both, arrowhead=lnormal, arrowtail=tee];
          n1 -> n5 [dir=both, arrowhead=teelnormal, arrowtail=none];
          n5 -> n6 [dir=both, arrowhead=teelnormal, arrowtail=none, label="b_mass"];
        }
    "#]]
    .assert_eq(&dot);
}
