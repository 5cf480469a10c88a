//! `bgc compile --emit dot` read back by Graphviz itself: every bundled model renders
//! without a warning, and `dot -Tjson` sees one node per element, one edge per bond,
//! one cluster per capsule instance, and the causal stroke where the bond graph's
//! rules put it for sources and integral storage.
//!
//! Needs the `dot` program (Debian's `graphviz`). Without it the tests say so and pass,
//! unless `BGC_REQUIRE_DOT` is set, as `.ci/run` does after installing graphviz.

use std::collections::{HashMap, VecDeque};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use bgc_cli::args::ModelArgs;
use bgc_cli::pipeline::Session;
use bgc_compiler::causality::Assignment;
use bgc_compiler::dot;
use bgc_compiler::graph::{BondGraph, BondId, ElementKind};
use bgc_compiler::ode::StateKind;
use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// Whether `dot` can run; panics when it cannot and CI asked for it.
fn dot_available() -> bool {
    let found = Command::new("dot")
        .arg("-V")
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !found {
        assert!(
            std::env::var_os("BGC_REQUIRE_DOT").is_none(),
            "BGC_REQUIRE_DOT is set but `dot` does not run: install graphviz"
        );
        eprintln!("graphviz tests skipped: `dot` is not installed (apt-get install graphviz)");
    }
    found
}

/// Run `dot -T<format>` on `text`; panics on a non-zero exit or any message on stderr.
fn run_dot(format: &str, text: &str, what: &str) -> String {
    let mut child = Command::new("dot")
        .arg(format!("-T{format}"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dot starts");
    child
        .stdin
        .take()
        .expect("piped stdin")
        .write_all(text.as_bytes())
        .expect("dot reads its input");
    let out = child.wait_with_output().expect("dot finishes");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && stderr.trim().is_empty(),
        "dot -T{format} on {what}: {}\n{stderr}\n--- input ---\n{text}",
        out.status
    );
    String::from_utf8(out.stdout).expect("dot writes UTF-8")
}

/// The flat graph, its causality and the names of the elements that have a state.
fn lower(file: &Path) -> (BondGraph, Option<Assignment>, Vec<String>) {
    let args = ModelArgs {
        file: file.to_path_buf(),
        model: None,
        libs: Vec::new(),
        stdlib: None,
    };
    let mut session = Session::open(&args).expect("file opens");
    let graph = session
        .lower(None)
        .unwrap_or_else(|| panic!("{} lowers", file.display()));
    let causal = session.assign(&graph);
    let mut stored = Vec::new();
    if let Some(assignment) = &causal.assignment {
        let system = session
            .generate(&graph, assignment)
            .unwrap_or_else(|| panic!("{} generates equations", file.display()));
        stored = system
            .states
            .iter()
            .filter(|s| matches!(s.kind, StateKind::Momentum | StateKind::Displacement))
            .map(|s| s.element.clone())
            .collect();
        stored.sort();
    }
    (graph, causal.assignment, stored)
}

/// Where the causal stroke is on an edge, read from the arrow shapes Graphviz kept.
#[derive(Debug, PartialEq)]
enum Stroke {
    AtTo,
    AtFrom,
    None,
}

fn stroke(edge: &Value) -> Stroke {
    let head = edge["arrowhead"].as_str().unwrap_or("");
    let tail = edge["arrowtail"].as_str().unwrap_or("");
    match (head.starts_with("tee"), tail.starts_with("tee")) {
        (true, false) => Stroke::AtTo,
        (false, true) => Stroke::AtFrom,
        (false, false) => Stroke::None,
        (true, true) => panic!("a stroke at both ends: {edge}"),
    }
}

/// The end of `bond` that must carry the stroke when `kind` is at `at_to`'s end, for the
/// elements whose causality the rules fix: the stroke is at the end that receives the
/// effort, so away from an effort source or an integral C, at a flow source or an
/// integral I. `None` when the kind does not fix it.
fn expected_stroke(kind: ElementKind, integral: bool, element_is_to: bool) -> Option<Stroke> {
    use ElementKind::*;
    let stroke_at_element = match kind {
        Se | MSe => false,
        Sf | MSf => true,
        I if integral => true,
        C if integral => false,
        _ => return None,
    };
    Some(if stroke_at_element == element_is_to {
        Stroke::AtTo
    } else {
        Stroke::AtFrom
    })
}

#[test]
fn every_bundled_model_renders_in_graphviz_with_its_strokes_where_the_rules_put_them() {
    if !dot_available() {
        return;
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("models"))
        .expect("models/ exists")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "bg"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "only {} models", files.len());
    let mut checked_strokes = 0;
    for file in &files {
        let what = file.display().to_string();
        let (graph, assignment, stored) = lower(file);
        let assignment = assignment.unwrap_or_else(|| panic!("{what}: causality"));
        let text = dot::emit(&graph, Some(&assignment), &[]);
        run_dot("svg", &text, &what);
        let json: Value = serde_json::from_str(&run_dot("json", &text, &what)).expect("JSON");

        // Graphviz lists clusters first among its objects, then the nodes.
        let objects = json["objects"].as_array().expect("objects");
        let clusters = objects
            .iter()
            .filter(|o| {
                o["name"]
                    .as_str()
                    .is_some_and(|n| n.starts_with("cluster_"))
            })
            .count();
        assert_eq!(clusters, graph.instances.len(), "{what}: clusters");
        let nodes: Vec<&Value> = objects
            .iter()
            .filter(|o| o["name"].as_str().is_some_and(|n| n.starts_with('n')))
            .collect();
        assert_eq!(nodes.len(), graph.elements.len(), "{what}: nodes");
        // gvid → element index, through the node names `nI`.
        let mut element_of = vec![usize::MAX; objects.len()];
        for node in &nodes {
            let gvid = node["_gvid"].as_u64().expect("_gvid") as usize;
            let name = node["name"].as_str().expect("name");
            let index: usize = name[1..].parse().expect("node names are nI");
            let element = &graph.elements[index];
            let label = node["label"].as_str().expect("label");
            match element.kind {
                ElementKind::Zero | ElementKind::One => {
                    assert_eq!(label, element.kind.as_str(), "{what}: {name}")
                }
                kind => assert_eq!(label, format!("{}:{}", kind.as_str(), element.name)),
            }
            element_of[gvid] = index;
        }

        let edges = json["edges"].as_array().expect("edges");
        assert_eq!(edges.len(), graph.bonds.len(), "{what}: edges");
        // Integral storage is what has a state: checked against the equations below.
        let mut integral_storage = Vec::new();
        // Graphviz lists edges in its own order: match them to bonds by their ends
        // (bonds joining the same two elements in the same direction in input order).
        let mut bonds_between: HashMap<(usize, usize), VecDeque<usize>> = HashMap::new();
        for (index, bond) in graph.bonds.iter().enumerate() {
            bonds_between
                .entry((bond.from.element.index(), bond.to.element.index()))
                .or_default()
                .push_back(index);
        }
        for edge in edges {
            let tail = element_of[edge["tail"].as_u64().expect("tail") as usize];
            let head = element_of[edge["head"].as_u64().expect("head") as usize];
            let index = bonds_between
                .get_mut(&(tail, head))
                .and_then(VecDeque::pop_front)
                .unwrap_or_else(|| panic!("{what}: an edge n{tail} -> n{head} with no bond"));
            let bond = &graph.bonds[index];
            let drawn = stroke(edge);
            assert_ne!(drawn, Stroke::None, "{what}: edge {index} has a stroke");
            for (end, element_is_to) in [(bond.from.element, false), (bond.to.element, true)] {
                let kind = graph.elements[end.index()].kind;
                let storage_integral = match kind {
                    ElementKind::I => !assignment.imposes_effort(&graph, end, BondId(index as u32)),
                    ElementKind::C => assignment.imposes_effort(&graph, end, BondId(index as u32)),
                    _ => false,
                };
                if matches!(kind, ElementKind::I | ElementKind::C) && storage_integral {
                    integral_storage.push(graph.elements[end.index()].name.to_string());
                }
                if let Some(expected) = expected_stroke(kind, storage_integral, element_is_to) {
                    assert_eq!(drawn, expected, "{what}: edge {index} at {kind:?}");
                    checked_strokes += 1;
                }
            }
        }
        integral_storage.sort();
        assert!(!stored.is_empty(), "{what}: no storage state");
        assert_eq!(
            integral_storage, stored,
            "{what}: integral storage = states"
        );
    }
    assert!(
        checked_strokes > 50,
        "only {checked_strokes} strokes checked"
    );
}

#[test]
fn hostile_names_and_a_conflict_render_in_graphviz() {
    if !dot_available() {
        return;
    }
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("hostile.bg");
    // Two flow sources on one 1-junction: a conflict, drawn red. Names with quotes
    // cannot be written in .bg, but bond names and capsule paths reach the labels.
    std::fs::write(
        &file,
        "model M {\n  Sf a (f = 1);\n  Sf b (f = 2);\n  1 j;\n  I m (m = 1);\n  \
         first: a -> j;\n  second: b -> j;\n  j -> m;\n}\n",
    )
    .expect("write model");
    let args = ModelArgs {
        file: file.clone(),
        model: None,
        libs: Vec::new(),
        stdlib: None,
    };
    let mut session = Session::open(&args).expect("file opens");
    let graph = session.lower(None).expect("lowers");
    let causal = session.assign(&graph);
    assert!(
        !causal.conflicts.is_empty(),
        "the two flow sources conflict"
    );
    let text = dot::emit(&graph, causal.assignment.as_ref(), &causal.conflicts);
    let json: Value =
        serde_json::from_str(&run_dot("json", &text, "conflict")).expect("dot -Tjson output");
    let red: Vec<&Value> = json["edges"]
        .as_array()
        .expect("edges")
        .iter()
        .filter(|e| e["color"].as_str() == Some("red"))
        .collect();
    assert_eq!(
        red.len(),
        causal.conflicts.len(),
        "every conflicting bond is red"
    );
    let labels: Vec<&str> = json["edges"]
        .as_array()
        .expect("edges")
        .iter()
        .filter_map(|e| e["label"].as_str())
        .collect();
    assert!(
        labels.contains(&"first") && labels.contains(&"second"),
        "{labels:?}"
    );
}
