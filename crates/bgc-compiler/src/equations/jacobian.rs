//! The symbolic Jacobian d(derivatives)/d(states), through the algebraic variables by
//! the chain rule. Each derivative is differentiated only by the states it reads
//! (structurally), and each variable's partial derivative by a state is made once, so
//! chain-like models cost time linear in their size.

use super::dag::{Dag, FastMap, children, push_children};
use super::derive::{derive_binary, derive_call1, derive_call2, plain};
use super::memo::{DenseMemo, Memo};
use crate::ode::{BinOp, JacEntry, Node, NodeId, UnOp};

/// How algebraic variable k is computed, as far as its partial derivatives go.
#[derive(Clone, Copy, Debug)]
pub enum VarDef {
    /// `var = value`: the chain rule through `value`.
    Explicit(NodeId),
    /// The one unknown `var` of a scalar Newton block, `residual(var, …) = 0`, and
    /// `slope` = d residual / d var: by the implicit function theorem,
    /// d var / d x = −(∂ residual / ∂ x) / slope, the residual differentiated with
    /// `var` held fixed.
    Implicit {
        var: NodeId,
        residual: NodeId,
        slope: NodeId,
    },
    /// One of the unknowns of a Newton block of two or more: their partials need a
    /// linear solve with the block's Jacobian at run time, which the expression DAG
    /// cannot say, so the model has no symbolic Jacobian and the runtime differences
    /// numerically.
    Coupled,
}

/// The Jacobian entries, or `None` when a variable is [`VarDef::Coupled`].
pub fn jacobian(dag: &mut Dag, defs: &[VarDef], derivatives: &[NodeId]) -> Option<Vec<JacEntry>> {
    if defs.iter().any(|d| matches!(d, VarDef::Coupled)) {
        return None;
    }
    let mut stamp = vec![u32::MAX; dag.nodes.len()];
    let mut reads = Reads::with_capacity(defs.len());
    let mut scratch = Vec::new();
    let mut stack = Vec::new();
    for (k, def) in defs.iter().enumerate() {
        let root = match *def {
            VarDef::Explicit(value) => value,
            VarDef::Implicit { var, residual, .. } => {
                // The residual reads the variable itself, whose states are these.
                stamp[var.index()] = k as u32;
                residual
            }
            VarDef::Coupled => unreachable!("no Jacobian with coupled Newton variables"),
        };
        let pass = (k as u32, &mut stamp[..], &mut stack);
        states_read(dag, root, pass, &reads, &mut scratch);
        reads.push(&scratch);
    }
    // Each row's columns first, so the entries are allocated once, not by doubling.
    let mut columns = Reads::with_capacity(derivatives.len());
    for (row, &derivative) in derivatives.iter().enumerate() {
        let pass = ((defs.len() + row) as u32, &mut stamp[..], &mut stack);
        states_read(dag, derivative, pass, &reads, &mut scratch);
        columns.push(&scratch);
    }
    let masks = state_masks(dag, &reads);
    let zero = dag.zero();
    let mut chain = Chain {
        defs,
        partials: vec![None; reads.states.len()],
        reads,
        memo: DenseMemo::with_capacity(dag.nodes.len()),
        rules: FastMap::default(),
        masks,
        zero,
    };
    let mut entries = Vec::with_capacity(columns.states.len());
    for (row, &derivative) in derivatives.iter().enumerate() {
        for &col in columns.of(row as u32) {
            chain.memo.next_pass();
            let value = chain.partial(dag, derivative, col, 1u64 << (col % 64));
            if !dag.is_const(value, 0.0) {
                entries.push(JacEntry {
                    row: row as u32,
                    col,
                    value,
                });
            }
        }
    }
    // Rows in order and each row's columns sorted and distinct (`states_read`): the
    // entries come out in (row, col) order without a sort.
    debug_assert!(entries.is_sorted_by_key(|e| (e.row, e.col)));
    Some(entries)
}

/// The states each variable reads, directly or through earlier variables: variable
/// k's sorted list is `states[start[k]..start[k + 1]]` (one flat array, not a `Vec`
/// per variable).
struct Reads {
    start: Vec<u32>,
    states: Vec<u32>,
}

impl Reads {
    /// Room for `lists` lists (their states still grow as pushed).
    fn with_capacity(lists: usize) -> Reads {
        let mut start = Vec::with_capacity(lists + 1);
        start.push(0);
        Reads {
            start,
            states: Vec::new(),
        }
    }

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

/// The chain-rule differentiation by one column at a time: `derive`'s rules, with the
/// leaves, the state masks and the memo handled in place (no closure, no shared
/// borrow), since the Jacobian differentiates tens of thousands of times.
struct Chain<'a> {
    defs: &'a [VarDef],
    reads: Reads,
    /// d variable / d state, laid out as `reads.states`.
    partials: Vec<Option<NodeId>>,
    /// [`state_masks`]: a node whose mask lacks the column's bit has derivative zero.
    masks: Vec<u64>,
    /// The derivative by the current column of each node met. It does not depend on
    /// where the node is reached from, so a variable's definition differentiated for
    /// the expression that reads it shares the expression's pass.
    memo: DenseMemo,
    /// [`Chain::binary`]'s remembered rules.
    rules: FastMap<(u8, u32, u32), NodeId>,
    zero: NodeId,
}

/// The inputs `derive_binary` reads for a sum or a difference (the two partials), or
/// for a product or a quotient whose rule ignores some, as a tag (which case) and two
/// node ids; `None` where the rule reads all four operands.
fn rule_key(
    dag: &Dag,
    op: BinOp,
    (a, b): (NodeId, NodeId),
    da: NodeId,
    db: NodeId,
) -> Option<(u8, u32, u32)> {
    // The same case tests as `derive_binary`, in its order.
    match op {
        // a·db (plus the zero da when that is a constant).
        BinOp::Mul if dag.is_const(da, 0.0) && dag.constant(b).is_none() => Some((0, a.0, db.0)),
        // da·b (plus the zero db).
        BinOp::Mul if dag.is_const(db, 0.0) && dag.constant(a).is_none() => Some((1, b.0, da.0)),
        // da / b.
        BinOp::Div if dag.is_const(db, 0.0) && plain(dag, a) && plain(dag, b) => {
            Some((2, b.0, da.0))
        }
        // da ± db: one node, but often through a fold (a zero term, a negation) that
        // costs more than this lookup; chains repeat the same pairs cell after cell.
        BinOp::Add => Some((3, da.0, db.0)),
        BinOp::Sub => Some((4, da.0, db.0)),
        _ => None,
    }
}

impl Chain<'_> {
    /// d `root` / d state `col` (`bit` is the column's mask bit), the nodes and their
    /// creation order exactly as `derive` with the equivalent leaf rule makes them.
    #[inline(always)]
    fn partial(&mut self, dag: &mut Dag, root: NodeId, col: u32, bit: u64) -> NodeId {
        if let Some(&mask) = self.masks.get(root.index())
            && mask & bit == 0
        {
            return self.zero;
        }
        let node = dag.node(root);
        // Leaves are not memoized: their rule is as cheap as a lookup (a variable's
        // partial is kept in `partials`), and it gives the same node every time.
        match node {
            Node::Const(_) | Node::Mode(_) | Node::Held(_) | Node::Time | Node::Param(_) => {
                self.zero
            }
            Node::State(s) => {
                if s == col {
                    dag.one()
                } else {
                    self.zero
                }
            }
            Node::Var(k) => self.variable(dag, k, col, bit),
            _ => self.interior(dag, root, node, col, bit),
        }
    }

    /// [`Chain::partial`] of an operator node `node` (at `root`), memoized. The mask
    /// test and the leaves above are inlined into each operand's visit, so only
    /// operators cost a call.
    #[inline(never)]
    fn interior(&mut self, dag: &mut Dag, root: NodeId, node: Node, col: u32, bit: u64) -> NodeId {
        if let Some(d) = self.memo.get(root) {
            return d;
        }
        let d = match node {
            Node::Unary(UnOp::Neg, a) => {
                let da = self.partial(dag, a, col, bit);
                dag.neg(da)
            }
            Node::Unary(UnOp::Not, _) => self.zero,
            Node::Binary(op, a, b) => {
                let da = self.partial(dag, a, col, bit);
                let db = self.partial(dag, b, col, bit);
                self.binary(dag, (op, a, b), da, db)
            }
            Node::Call1(f, a) => {
                let da = self.partial(dag, a, col, bit);
                if dag.is_const(da, 0.0) {
                    self.zero
                } else {
                    let outer = derive_call1(dag, f, a, root);
                    dag.mul(outer, da)
                }
            }
            Node::Call2(f, a, b) => {
                let da = self.partial(dag, a, col, bit);
                let db = self.partial(dag, b, col, bit);
                derive_call2(dag, f, a, b, root, da, db)
            }
            Node::If(c, a, b) => {
                let da = self.partial(dag, a, col, bit);
                let db = self.partial(dag, b, col, bit);
                dag.if_(c, da, db)
            }
            Node::Const(_) | Node::Mode(_) | Node::Held(_) | Node::Time | Node::Param(_) => {
                self.zero
            }
            Node::State(_) | Node::Var(_) => unreachable!("leaves are handled by partial"),
        };
        self.memo.insert(root, d);
        d
    }

    /// `derive_binary`, remembered by the operands its rule actually reads where it
    /// ignores some ([`rule_key`]): each cell of a chain differentiates its own
    /// `c·v` or `p/m`, but by the same partials of the same parameters, so the
    /// result is found here instead of rebuilt through several interned nodes. The
    /// rule only reads the DAG, which only grows, so a remembered result is exactly
    /// what the rule would make again (no node is skipped that it would create).
    fn binary(
        &mut self,
        dag: &mut Dag,
        (op, a, b): (BinOp, NodeId, NodeId),
        da: NodeId,
        db: NodeId,
    ) -> NodeId {
        let Some(key) = rule_key(dag, op, (a, b), da, db) else {
            return derive_binary(dag, op, a, b, da, db);
        };
        if let Some(&d) = self.rules.get(&key) {
            return d;
        }
        let d = derive_binary(dag, op, a, b, da, db);
        self.rules.insert(key, d);
        d
    }

    fn variable(&mut self, dag: &mut Dag, k: u32, col: u32, bit: u64) -> NodeId {
        let range = self.reads.range(k);
        let Ok(at) = self.reads.states[range.clone()].binary_search(&col) else {
            return self.zero;
        };
        let slot = range.start + at;
        if let Some(d) = self.partials[slot] {
            return d;
        }
        let d = match self.defs[k as usize] {
            VarDef::Explicit(value) => self.partial(dag, value, col, bit),
            VarDef::Implicit {
                residual, slope, ..
            } => self.implicit(dag, slot, residual, slope, (col, bit)),
            VarDef::Coupled => unreachable!("no Jacobian with coupled Newton variables"),
        };
        self.partials[slot] = Some(d);
        d
    }

    /// d var / d state `col` of a [`VarDef::Implicit`] variable (partial `slot`):
    /// −(∂ residual / ∂ col) / slope, the residual walked while the variable's own
    /// partial reads as 0.
    fn implicit(
        &mut self,
        dag: &mut Dag,
        slot: usize,
        residual: NodeId,
        slope: NodeId,
        (col, bit): (u32, u64),
    ) -> NodeId {
        self.partials[slot] = Some(self.zero);
        let explicit = self.partial(dag, residual, col, bit);
        // Nodes met on that walk that read the variable were memoized with its partial
        // as 0: forget the pass (the memo is a cache; the results do not change).
        self.memo.next_pass();
        if dag.is_const(explicit, 0.0) {
            return self.zero;
        }
        let ratio = dag.div(explicit, slope);
        dag.neg(ratio)
    }
}
