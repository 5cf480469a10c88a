//! The symbolic Jacobian d(derivatives)/d(states), through the algebraic variables by
//! the chain rule. Each derivative is differentiated only by the states it reads
//! (structurally), and each variable's partial derivative by a state is made once, so
//! chain-like models cost time linear in their size.

use std::cell::RefCell;

use super::dag::{Dag, children, push_children};
use super::derive::derive;
use super::memo::{DenseMemo, Memo};
use crate::ode::{BinOp, JacEntry, Node, NodeId};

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
    let mut stack = Vec::new();
    for (k, &def) in defs.iter().enumerate() {
        let pass = (k as u32, &mut stamp[..], &mut stack);
        states_read(dag, def, pass, &reads, &mut scratch);
        reads.push(&scratch);
    }
    let masks = state_masks(dag, &reads);
    let zero = dag.zero();
    let mut chain = Chain {
        defs: &defs,
        partials: vec![None; reads.states.len()],
        reads,
        zero,
    };
    let memo = RefCell::new(DenseMemo::with_capacity(dag.nodes.len()));
    let mut entries = Vec::new();
    for (row, &derivative) in derivatives.iter().enumerate() {
        let pass = (defs.len() + row) as u32;
        let pass = (pass, &mut stamp[..], &mut stack);
        states_read(dag, derivative, pass, &chain.reads, &mut scratch);
        for &col in &scratch {
            memo.borrow_mut().next_pass();
            let value = chain.partial(dag, derivative, col, (&memo, &masks));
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
/// `pass` is the pass number, the nodes' stamps and a reusable stack.
fn states_read(
    dag: &Dag,
    root: NodeId,
    (pass, stamp, stack): (u32, &mut [u32], &mut Vec<NodeId>),
    reads: &Reads,
    states: &mut Vec<u32>,
) {
    states.clear();
    stack.clear();
    stack.push(root);
    while let Some(id) = stack.pop() {
        if stamp[id.index()] == pass {
            continue;
        }
        stamp[id.index()] = pass;
        match dag.node(id) {
            Node::State(s) => states.push(s),
            Node::Var(k) => states.extend_from_slice(reads.of(k)),
            node => push_children(node, stack),
        }
    }
    states.sort_unstable();
    states.dedup();
}

/// Bit `s % 64` of a node's mask is set when it may read state `s` (directly or
/// through a variable): a node whose mask lacks the column's bit has derivative zero
/// there, without a walk through it. Nodes made later (derivatives) have no mask.
fn state_masks(dag: &Dag, reads: &Reads) -> Vec<u64> {
    let bit = |s: u32| 1u64 << (s % 64);
    let mut masks: Vec<u64> = Vec::with_capacity(dag.nodes.len());
    for node in &dag.nodes {
        let mask = match *node {
            Node::State(s) => bit(s),
            Node::Var(k) => reads.of(k).iter().fold(0, |m, &s| m | bit(s)),
            // `derive` folds (0 - q·0) / 0 to NaN, not zero: never skip such a node.
            Node::Binary(BinOp::Div, _, b) if dag.is_const(b, 0.0) => u64::MAX,
            node => children(node).fold(0, |m, c| m | masks[c.index()]),
        };
        masks.push(mask);
    }
    masks
}

struct Chain<'a> {
    defs: &'a [NodeId],
    reads: Reads,
    /// d variable / d state, laid out as `reads.states`.
    partials: Vec<Option<NodeId>>,
    zero: NodeId,
}

/// The derivative by the current column of each node met. The derivative of a node by
/// one state does not depend on where it is reached from, so the nested
/// differentiation of a variable's definition shares the pass of the expression that
/// reads it (a `RefCell`: the leaf rule recurses while `derive` holds the memo, and
/// each borrow lasts one lookup).
type Memos = RefCell<DenseMemo>;

/// The memo and the nodes' state masks ([`state_masks`]).
type Memos2<'a> = (&'a Memos, &'a [u64]);

/// The shared memo seen through [`Memo`]; it also answers zero for the nodes whose
/// mask shows they cannot read the column (`bit`), so `derive` does not enter them.
struct Shared<'m> {
    memo: &'m Memos,
    masks: &'m [u64],
    bit: u64,
    zero: NodeId,
}

impl Memo for Shared<'_> {
    fn get(&self, id: NodeId) -> Option<NodeId> {
        match self.masks.get(id.index()) {
            Some(&mask) if mask & self.bit == 0 => Some(self.zero),
            _ => self.memo.borrow().get(id),
        }
    }
    fn insert(&mut self, id: NodeId, value: NodeId) {
        self.memo.borrow_mut().insert(id, value);
    }
}

impl Chain<'_> {
    fn partial(&mut self, dag: &mut Dag, root: NodeId, col: u32, memos: Memos2<'_>) -> NodeId {
        let mut shared = Shared {
            memo: memos.0,
            masks: memos.1,
            bit: 1u64 << (col % 64),
            zero: self.zero,
        };
        let mut leaf = |dag: &mut Dag, node: Node| match node {
            Node::State(s) if s == col => dag.one(),
            Node::Var(k) => self.variable(dag, k, col, memos),
            _ => dag.zero(),
        };
        derive(dag, root, &mut shared, &mut leaf)
    }

    fn variable(&mut self, dag: &mut Dag, k: u32, col: u32, memos: Memos2<'_>) -> NodeId {
        let range = self.reads.range(k);
        let Ok(at) = self.reads.states[range.clone()].binary_search(&col) else {
            return dag.zero();
        };
        let slot = range.start + at;
        if let Some(d) = self.partials[slot] {
            return d;
        }
        let d = self.partial(dag, self.defs[k as usize], col, memos);
        self.partials[slot] = Some(d);
        d
    }
}
