//! The symbolic Jacobian d(derivatives)/d(states), through the algebraic variables by
//! the chain rule. Each derivative is differentiated only by the states it reads
//! (structurally), and each variable's partial derivative by a state is made once, so
//! chain-like models cost time linear in their size.

use super::dag::{Dag, FastMap, children};
use super::derive::derive;
use crate::ode::{JacEntry, Node, NodeId};

/// `defs[k]` is the value of algebraic variable k (`None` for Newton variables, whose
/// presence means no symbolic Jacobian: the runtime then differences numerically).
pub fn jacobian(
    dag: &mut Dag,
    defs: &[Option<NodeId>],
    derivatives: &[NodeId],
) -> Option<Vec<JacEntry>> {
    let defs: Vec<NodeId> = defs.iter().copied().collect::<Option<Vec<_>>>()?;
    let mut stamp = vec![u32::MAX; dag.nodes.len()];
    let mut reads: Vec<Vec<u32>> = Vec::with_capacity(defs.len());
    for (k, &def) in defs.iter().enumerate() {
        let states = states_read(dag, def, k as u32, &mut stamp, &reads);
        reads.push(states);
    }
    let mut chain = Chain {
        defs: &defs,
        reads: &reads,
        partials: FastMap::default(),
    };
    let mut entries = Vec::new();
    for (row, &derivative) in derivatives.iter().enumerate() {
        let pass = (defs.len() + row) as u32;
        for col in states_read(dag, derivative, pass, &mut stamp, &reads) {
            let value = chain.partial(dag, derivative, col);
            if !dag.is_const(value, 0.0) {
                entries.push(JacEntry {
                    row: row as u32,
                    col,
                    value,
                });
            }
        }
    }
    entries.sort_by_key(|e| (e.row, e.col));
    Some(entries)
}

/// The states `root` reads, directly or through variables (`reads` covers every
/// variable it may read: variables only read earlier ones). Sorted.
fn states_read(
    dag: &Dag,
    root: NodeId,
    pass: u32,
    stamp: &mut [u32],
    reads: &[Vec<u32>],
) -> Vec<u32> {
    let mut states = Vec::new();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        if stamp[id.index()] == pass {
            continue;
        }
        stamp[id.index()] = pass;
        match dag.node(id) {
            Node::State(s) => states.push(s),
            Node::Var(k) => states.extend_from_slice(&reads[k as usize]),
            node => stack.extend(children(node)),
        }
    }
    states.sort_unstable();
    states.dedup();
    states
}

struct Chain<'a> {
    defs: &'a [NodeId],
    reads: &'a [Vec<u32>],
    /// (variable, state) → d variable / d state.
    partials: FastMap<(u32, u32), NodeId>,
}

impl Chain<'_> {
    fn partial(&mut self, dag: &mut Dag, root: NodeId, col: u32) -> NodeId {
        let mut memo = FastMap::default();
        let mut leaf = |dag: &mut Dag, node: Node| match node {
            Node::State(s) if s == col => dag.one(),
            Node::Var(k) => self.variable(dag, k, col),
            _ => dag.zero(),
        };
        derive(dag, root, &mut memo, &mut leaf)
    }

    fn variable(&mut self, dag: &mut Dag, k: u32, col: u32) -> NodeId {
        if let Some(&d) = self.partials.get(&(k, col)) {
            return d;
        }
        let d = if self.reads[k as usize].binary_search(&col).is_ok() {
            self.partial(dag, self.defs[k as usize], col)
        } else {
            dag.zero()
        };
        self.partials.insert((k, col), d);
        d
    }
}
