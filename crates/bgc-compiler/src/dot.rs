//! The Graphviz view of a bond graph, with causal strokes (`bgc compile --emit dot`).
//!
//! Encoding:
//! - every element is a node `nI` (I its index) labelled `KIND:name` (box shape);
//!   junctions are small circles labelled `0` or `1`, their name as the tooltip;
//! - every bond is an edge `from -> to` with `dir=both`; the half arrow
//!   (`lnormal`) at the `to` end shows the direction of positive power;
//! - the causal stroke (`tee`) is drawn at the end that *receives* the effort: with a
//!   causality, the `to` end's arrowhead is `teelnormal` (stroke plus half arrow) when
//!   the `from` end imposes the effort, else the `from` end's arrowtail is `tee`; with
//!   no causality there is no stroke;
//! - named bonds carry their name as the edge label;
//! - capsule instances are `subgraph cluster_K` (K the instance index), nested along
//!   `Instance::parent`, labelled with the instance path and capsule;
//! - conflicting bonds are drawn red and bold.
//!
//! Every name goes through [`quote`], so quotes, backslashes and newlines in names
//! cannot break the output.

use std::fmt::Write;

use crate::causality::{Assignment, Side};
use crate::graph::{BondGraph, BondId, ElementKind, InstanceId};

/// The whole graph as one `digraph`, deterministic for a given input.
pub fn emit(graph: &BondGraph, assignment: Option<&Assignment>, conflicts: &[BondId]) -> String {
    let mut out = String::new();
    writeln!(out, "digraph {} {{", quote(&graph.name)).expect("writing to a String");
    out.push_str("  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n  edge [fontname=\"Helvetica\"];\n");
    let children = instance_children(graph);
    let members = instance_members(graph);
    for &id in &members[0] {
        out.push_str(&node(graph, id, 1));
    }
    for (index, instance) in graph.instances.iter().enumerate() {
        if instance.parent.is_none() {
            write_cluster(
                graph,
                &children,
                &members,
                InstanceId(index as u32),
                1,
                &mut out,
            );
        }
    }
    let mut in_conflict = vec![false; graph.bonds.len()];
    for bond in conflicts {
        in_conflict[bond.index()] = true;
    }
    for (index, &red) in in_conflict.iter().enumerate() {
        out.push_str(&edge(graph, BondId(index as u32), assignment, red));
    }
    out.push_str("}\n");
    out
}

/// A DOT quoted string: backslashes and quotes escaped, line breaks as `\n`.
pub fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 2);
    out.push('"');
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => {}
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn write_cluster(
    graph: &BondGraph,
    children: &[Vec<InstanceId>],
    members: &[Vec<crate::graph::ElementId>],
    id: InstanceId,
    depth: usize,
    out: &mut String,
) {
    let indent = "  ".repeat(depth);
    let instance = &graph.instances[id.index()];
    let label = format!("{}: {}", instance.path, instance.capsule);
    writeln!(out, "{indent}subgraph cluster_{} {{", id.index()).expect("writing to a String");
    writeln!(out, "{indent}  label={}; style=rounded;", quote(&label))
        .expect("writing to a String");
    for &element in &members[id.index() + 1] {
        out.push_str(&node(graph, element, depth + 1));
    }
    for &child in &children[id.index()] {
        write_cluster(graph, children, members, child, depth + 1, out);
    }
    writeln!(out, "{indent}}}").expect("writing to a String");
}

/// Child instances of each instance, in index order.
fn instance_children(graph: &BondGraph) -> Vec<Vec<InstanceId>> {
    let mut children = vec![Vec::new(); graph.instances.len()];
    for (index, instance) in graph.instances.iter().enumerate() {
        if let Some(parent) = instance.parent {
            children[parent.index()].push(InstanceId(index as u32));
        }
    }
    children
}

/// Elements directly in each instance: slot 0 is the model itself, slot k+1 instance k.
fn instance_members(graph: &BondGraph) -> Vec<Vec<crate::graph::ElementId>> {
    let mut members = vec![Vec::new(); graph.instances.len() + 1];
    for (index, element) in graph.elements.iter().enumerate() {
        let slot = element.instance.map_or(0, |instance| instance.index() + 1);
        members[slot].push(crate::graph::ElementId(index as u32));
    }
    members
}

fn node(graph: &BondGraph, id: crate::graph::ElementId, depth: usize) -> String {
    let element = &graph.elements[id.index()];
    let indent = "  ".repeat(depth);
    match element.kind {
        ElementKind::Zero | ElementKind::One => format!(
            "{indent}n{} [shape=circle, width=0.3, fixedsize=true, label={}, tooltip={}];\n",
            id.index(),
            quote(element.kind.as_str()),
            quote(&element.name)
        ),
        kind => {
            let label = format!("{}:{}", kind.as_str(), element.name);
            format!("{indent}n{} [label={}];\n", id.index(), quote(&label))
        }
    }
}

fn edge(
    graph: &BondGraph,
    id: BondId,
    assignment: Option<&Assignment>,
    in_conflict: bool,
) -> String {
    let bond = &graph.bonds[id.index()];
    let (head, tail) = match assignment.map(|a| a.effort_by[id.index()]) {
        Some(Side::From) => ("teelnormal", "none"),
        Some(Side::To) => ("lnormal", "tee"),
        None => ("lnormal", "none"),
    };
    let mut attributes = vec![format!("dir=both, arrowhead={head}, arrowtail={tail}")];
    if let Some(name) = &bond.name {
        attributes.push(format!("label={}", quote(name)));
    }
    if in_conflict {
        attributes.push("color=red, style=bold, penwidth=2".to_owned());
    }
    format!(
        "  n{} -> n{} [{}];\n",
        bond.from.element.index(),
        bond.to.element.index(),
        attributes.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use expect_test::expect;

    use super::{emit, quote};
    use crate::causality::{assign_with_report, test_graph::TestGraph};
    use crate::graph::ElementKind::*;

    #[test]
    fn quote_escapes_quotes_backslashes_and_newlines() {
        assert_eq!(quote("a\"b\\c\nd"), "\"a\\\"b\\\\c\\nd\"");
    }

    // Se → 1 {I, C} with the C inside capsule `strut` (nested in `front`): the Se
    // imposes effort (stroke at the junction end, the arrowhead), the junction gives
    // effort to the I (stroke at the I, again the head), the C gives effort back to
    // the junction (stroke at the junction, the `from` end: a tail tee).
    #[test]
    fn golden_dot_for_a_small_model() {
        let mut t = TestGraph::new("small \"one\"");
        let front = t.instance("front", None);
        let strut = t.instance("front.strut", Some(front));
        let (src, j, mass) = (t.add(Se, "src"), t.add(One, "j"), t.add(I, "mass"));
        let spring = t.add_in(strut, C, "spring");
        t.bond(src, j);
        t.named_bond("b\\1", j, mass);
        t.bond(j, spring);
        let outcome = assign_with_report(&t.graph);
        let dot = emit(&t.graph, outcome.assignment.as_ref(), &[]);
        expect![[r#"
            digraph "small \"one\"" {
              rankdir=LR;
              node [shape=box, fontname="Helvetica"];
              edge [fontname="Helvetica"];
              n0 [label="Se:src"];
              n1 [shape=circle, width=0.3, fixedsize=true, label="1", tooltip="j"];
              n2 [label="I:mass"];
              subgraph cluster_0 {
                label="front: Cap"; style=rounded;
                subgraph cluster_1 {
                  label="front.strut: Cap"; style=rounded;
                  n3 [label="C:spring"];
                }
              }
              n0 -> n1 [dir=both, arrowhead=teelnormal, arrowtail=none];
              n1 -> n2 [dir=both, arrowhead=teelnormal, arrowtail=none, label="b\\1"];
              n1 -> n3 [dir=both, arrowhead=lnormal, arrowtail=tee];
            }
        "#]]
        .assert_eq(&dot);
    }

    #[test]
    fn conflicting_bonds_are_red_and_unassigned_bonds_have_no_stroke() {
        let mut t = TestGraph::new("c");
        let (a, j, b) = (t.add(Sf, "a"), t.add(One, "j"), t.add(Sf, "b"));
        t.bond(a, j);
        t.bond(b, j);
        let outcome = assign_with_report(&t.graph);
        assert!(outcome.assignment.is_none());
        let dot = emit(&t.graph, None, &outcome.report.conflicts);
        assert_eq!(dot.matches("color=red").count(), 2);
        assert_eq!(dot.matches("tee").count(), 0);
    }
}
