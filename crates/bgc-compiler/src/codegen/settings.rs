//! The generated `Model::experiment()`: the `experiment` settings computed from the
//! model's current params, so the binary's `--param T=4` moves `stop = T` as
//! `bgc sim` does (`crate::settings`). Each node the settings read is one `let`, in
//! id order (children before parents), mirroring `crate::settings`'s arithmetic.

use std::collections::BTreeSet;

use super::code::{Printer, call1, method};
use super::mangle::float_literal;
use crate::ode::{self, BinOp, Node, NodeId, UnOp};

/// Print `impl Model { pub fn experiment(&self) -> Experiment { … } }`.
pub fn experiment_method(p: &mut Printer, sys: &ode::System) {
    let e = &sys.experiment;
    let settings = [
        ("start", e.start),
        ("stop", e.stop),
        ("interval", e.interval),
        ("rtol", e.rtol),
        ("atol", e.atol),
        ("max_step", e.max_step),
    ];
    p.line("impl Model {");
    p.line("    /// The `experiment` settings for the current params (after `set_param`).");
    p.line("    pub fn experiment(&self) -> Experiment {");
    p.line("        let p = &self.params;");
    for id in reached(&sys.nodes, settings.iter().filter_map(|(_, n)| *n)) {
        p.line(&format!(
            "        let n{} = {};",
            id.0,
            value(sys.nodes[id.index()])
        ));
    }
    let fields: Vec<String> = settings
        .iter()
        .map(|(name, node)| match node {
            Some(id) => format!("{name}: Some(n{})", id.0),
            None => format!("{name}: None"),
        })
        .chain([format!(
            "solver: {}",
            e.solver
                .as_ref()
                .map_or("None".to_string(), |s| format!("Some({s:?})"))
        )])
        .collect();
    p.line(&format!("        Experiment {{ {} }}", fields.join(", ")));
    p.line("    }");
    p.line("}");
    p.line("");
}

/// Every node `roots` read, in increasing id order.
fn reached(nodes: &[Node], roots: impl Iterator<Item = NodeId>) -> BTreeSet<NodeId> {
    let mut seen = BTreeSet::new();
    let mut stack: Vec<NodeId> = roots.collect();
    while let Some(id) = stack.pop() {
        if seen.insert(id) {
            match nodes[id.index()] {
                Node::Unary(_, a) | Node::Call1(_, a) => stack.push(a),
                Node::Binary(_, a, b) | Node::Call2(_, a, b) => stack.extend([a, b]),
                Node::If(c, a, b) => stack.extend([c, a, b]),
                _ => {}
            }
        }
    }
    seen
}

/// One node as a Rust expression of `p` and earlier `n<id>`s.
fn value(node: Node) -> String {
    let n = |id: NodeId| format!("n{}", id.0);
    let truth = |cond: String| format!("if {cond} {{ 1.0_f64 }} else {{ 0.0_f64 }}");
    match node {
        Node::Const(c) => float_literal(c),
        Node::Param(i) => format!("p[{i}]"),
        // The frontend reports settings that read these; NaN as `crate::settings`.
        Node::Time | Node::State(_) | Node::Var(_) | Node::Mode(_) | Node::Held(_) => {
            "f64::NAN".into()
        }
        Node::Unary(UnOp::Neg, a) => format!("-{}", n(a)),
        Node::Unary(UnOp::Not, a) => truth(format!("{} == 0.0", n(a))),
        Node::Binary(op, a, b) => {
            let (a, b) = (n(a), n(b));
            match op {
                BinOp::Add => format!("{a} + {b}"),
                BinOp::Sub => format!("{a} - {b}"),
                BinOp::Mul => format!("{a} * {b}"),
                BinOp::Div => format!("{a} / {b}"),
                // Hidden from LLVM, which rewrites `powf` by some constants.
                BinOp::Pow => format!("{a}.powf(std::hint::black_box({b}))"),
                BinOp::Lt => truth(format!("{a} < {b}")),
                BinOp::Le => truth(format!("{a} <= {b}")),
                BinOp::Gt => truth(format!("{a} > {b}")),
                BinOp::Ge => truth(format!("{a} >= {b}")),
                BinOp::Eq => truth(format!("{a} == {b}")),
                BinOp::Ne => truth(format!("{a} != {b}")),
                BinOp::And => truth(format!("{a} != 0.0 && {b} != 0.0")),
                BinOp::Or => truth(format!("{a} != 0.0 || {b} != 0.0")),
            }
        }
        Node::Call1(f, a) => call1(f, &n(a)),
        Node::Call2(f, a, b) => format!("{}.{}({})", n(a), method(f), n(b)),
        Node::If(c, a, b) => format!("if {} != 0.0 {{ {} }} else {{ {} }}", n(c), n(a), n(b)),
    }
}
