//! The symbolic Jacobian d(derivatives)/d(states), through the algebraic variables by
//! the chain rule. Each derivative is differentiated only by the states it reads
//! (structurally), and each variable's partial derivative by a state is made once, so
//! chain-like models cost time linear in their size.

use std::cell::RefCell;

use super::dag::{Dag, children};
use super::derive::derive;
use super::memo::{DenseMemo, Memo};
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
    let mut reads = Reads::default();
    let mut scratch = Vec::new();
    for (k, &def) in defs.iter().enumerate() {
        states_read(dag, def, k as u32, &mut stamp, &reads, &mut scratch);
        reads.push(&scratch);
    }
    let mut chain = Chain {
        defs: &defs,
        partials: vec![None; reads.states.len()],
        reads,
    };
    let memo = RefCell::new(DenseMemo::with_capacity(dag.nodes.len()));
    let mut entries = Vec::new();
    for (row, &derivative) in derivatives.iter().enumerate() {
        let pass = (defs.len() + row) as u32;
        states_read(
            dag,
            derivative,
            pass,
            &mut stamp,
            &chain.reads,
            &mut scratch,
        );
        for &col in &scratch {
            memo.borrow_mut().next_pass();
            let value = chain.partial(dag, derivative, col, &memo);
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

/// The states each variable reads, directly or through earlier variables: variable
/// k's sorted list is `states[start[k]..start[k + 1]]` (one flat array, not a `Vec`
/// per variable).
struct Reads {
    start: Vec<u32>,
    states: Vec<u32>,
}

impl Default for Reads {
    fn default() -> Reads {
        Reads {
            start: vec![0],
            states: Vec::new(),
        }
    }
}

impl Reads {
    fn push(&mut self, states: &[u32]) {
        self.states.extend_from_slice(states);
        self.start.push(self.states.len() as u32);
    }

    fn range(&self, k: u32) -> std::ops::Range<usize> {
        self.start[k as usize] as usize..self.start[k as usize + 1] as usize
    }

    fn of(&self, k: u32) -> &[u32] {
        &self.states[self.range(k)]
    }
}

/// The states `root` reads, directly or through variables (`reads` covers every
/// variable it may read: variables only read earlier ones), sorted, into `states`.
fn states_read(
    dag: &Dag,
    root: NodeId,
    pass: u32,
    stamp: &mut [u32],
    reads: &Reads,
    states: &mut Vec<u32>,
) {
    states.clear();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        if stamp[id.index()] == pass {
            continue;
        }
        stamp[id.index()] = pass;
        match dag.node(id) {
            Node::State(s) => states.push(s),
            Node::Var(k) => states.extend_from_slice(reads.of(k)),
            node => stack.extend(children(node)),
        }
    }
    states.sort_unstable();
    states.dedup();
}

struct Chain<'a> {
    defs: &'a [NodeId],
    reads: Reads,
    /// d variable / d state, laid out as `reads.states`.
    partials: Vec<Option<NodeId>>,
}

/// The derivative by the current column of each node met. The derivative of a node by
/// one state does not depend on where it is reached from, so the nested
/// differentiation of a variable's definition shares the pass of the expression that
/// reads it (a `RefCell`: the leaf rule recurses while `derive` holds the memo, and
/// each borrow lasts one lookup).
type Memos = RefCell<DenseMemo>;

/// The shared memo seen through [`Memo`].
struct Shared<'m>(&'m Memos);

impl Memo for Shared<'_> {
    fn get(&self, id: NodeId) -> Option<NodeId> {
        self.0.borrow().get(id)
    }
    fn insert(&mut self, id: NodeId, value: NodeId) {
        self.0.borrow_mut().insert(id, value);
    }
}

impl Chain<'_> {
    fn partial(&mut self, dag: &mut Dag, root: NodeId, col: u32, memo: &Memos) -> NodeId {
        let mut leaf = |dag: &mut Dag, node: Node| match node {
            Node::State(s) if s == col => dag.one(),
            Node::Var(k) => self.variable(dag, k, col, memo),
            _ => dag.zero(),
        };
        derive(dag, root, &mut Shared(memo), &mut leaf)
    }

    fn variable(&mut self, dag: &mut Dag, k: u32, col: u32, memo: &Memos) -> NodeId {
        let range = self.reads.range(k);
        let Ok(at) = self.reads.states[range.clone()].binary_search(&col) else {
            return dag.zero();
        };
        let slot = range.start + at;
        if let Some(d) = self.partials[slot] {
            return d;
        }
        let d = self.partial(dag, self.defs[k as usize], col, memo);
        self.partials[slot] = Some(d);
        d
    }
}
