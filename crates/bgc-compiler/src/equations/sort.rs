//! Causal ordering: the dependency graph of the unknowns, its strongly connected
//! components in dependency order (Tarjan, iterative so that long chains do not
//! overflow the stack), and the blocks they become.
//!
//! Graphs and components are flat arrays with row starts (compressed sparse rows),
//! not a `Vec` per unknown: a 10^5-cell model has over a million unknowns.

use super::context::{Ctx, Def};
use super::dag::{Dag, push_children};
use crate::ode::{Node, NodeId};

/// Rows of `u32`s: row `i` is `items[start[i]..start[i + 1]]`.
#[derive(Clone, Debug)]
pub struct Rows {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Rows {
    pub fn with_capacity(rows: usize, items: usize) -> Rows {
        let mut start = Vec::with_capacity(rows + 1);
        start.push(0);
        Rows {
            start,
            items: Vec::with_capacity(items),
        }
    }

    /// Rows built by `fill(i, row)` appending row `i`'s items.
    pub fn from_fn(n: usize, mut fill: impl FnMut(usize, &mut Vec<u32>)) -> Rows {
        let mut rows = Rows::with_capacity(n, n);
        for i in 0..n {
            fill(i, &mut rows.items);
            rows.end_row();
        }
        rows
    }

    /// Close the row being appended to `items`.
    fn end_row(&mut self) {
        let end = u32::try_from(self.items.len()).expect("more than 2^32 dependencies");
        self.start.push(end);
    }

    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    pub fn row(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    pub fn iter(&self) -> impl Iterator<Item = &[u32]> {
        (0..self.len()).map(|i| self.row(i))
    }
}

/// The unknowns read by each unknown's definition.
pub fn dependencies(ctx: &Ctx<'_>) -> Rows {
    let mut stamp = vec![u32::MAX; ctx.dag.nodes.len()];
    let mut stack = Vec::new();
    let n = ctx.unknowns.len();
    let mut rows = Rows::with_capacity(n, 2 * n);
    for (u, unknown) in ctx.unknowns.iter().enumerate() {
        if let Some(Def::Explicit(root) | Def::Implicit(root)) = unknown.def {
            // A definition that is another unknown (a junction's common effort or
            // flow, about a third of them) needs no walk.
            if let Node::Var(v) = ctx.dag.node(root) {
                rows.items.push(v);
                rows.end_row();
                continue;
            }
            read_vars(
                &ctx.dag,
                root,
                u as u32,
                &mut stamp,
                &mut stack,
                &mut rows.items,
            );
        }
        rows.end_row();
    }
    rows
}

/// Append the distinct `Var` leaves under `root` to `vars`; `stamp` marks nodes seen
/// in this pass (each pass is one call: an operator on two leaves is answered without
/// stamping them).
pub fn read_vars(
    dag: &Dag,
    root: NodeId,
    pass: u32,
    stamp: &mut [u32],
    stack: &mut Vec<NodeId>,
    vars: &mut Vec<u32>,
) {
    // An operator on two leaves (a junction's sum of two flows, `x / m`): the walk's
    // result without the walk, in its order (the second operand is popped first).
    if let Node::Binary(_, a, b) | Node::Call2(_, a, b) = dag.node(root)
        && let (Some(va), Some(vb)) = (leaf_var(dag, a), leaf_var(dag, b))
    {
        vars.extend(vb);
        if a != b {
            vars.extend(va);
        }
        return;
    }
    stack.push(root);
    while let Some(id) = stack.pop() {
        if stamp[id.index()] == pass {
            continue;
        }
        stamp[id.index()] = pass;
        let node = dag.node(id);
        if let Node::Var(v) = node {
            vars.push(v);
        }
        push_children(node, stack);
    }
}

/// For a leaf node, the unknown it reads if any (`Some(None)` for a constant, param,
/// state, time or mode); `None` for an operator.
fn leaf_var(dag: &Dag, id: NodeId) -> Option<Option<u32>> {
    match dag.node(id) {
        Node::Var(v) => Some(Some(v)),
        Node::Const(_)
        | Node::Time
        | Node::Param(_)
        | Node::State(_)
        | Node::Mode(_)
        | Node::Held(_) => Some(None),
        _ => None,
    }
}

/// Strongly connected components of the graph `0..n` → `successors`, each emitted
/// after every component it reaches (so: dependencies first). Members of a
/// component come in discovery order.
///
/// One `(index, low)` pair per node, and "on the stack" read from it: a node whose
/// component is emitted gets index `DONE`, so a visited node is on the stack exactly
/// when its index is not `DONE` (no separate flag array to keep up). Each frame keeps
/// its successors' position in the flat item array, not the row to look up again.
pub fn components(successors: &Rows) -> Rows {
    let mut result = Rows::with_capacity(successors.len(), successors.len());
    for_each_component(successors, |members| {
        result.items.extend_from_slice(members);
        result.end_row();
    });
    result
}

/// [`components`], each handed to `emit` as it is found instead of collected (the
/// causal order takes them one by one: no second pass over a table of them).
pub fn for_each_component(successors: &Rows, mut emit: impl FnMut(&[u32])) {
    const UNSEEN: u32 = u32::MAX;
    const DONE: u32 = u32::MAX - 1;
    let n = successors.len();
    assert!(n < DONE as usize, "more than 2^32 - 2 unknowns");
    // Per node: (discovery index, lowest index reachable on the stack).
    let mut marks = vec![(UNSEEN, 0u32); n];
    let mut stack: Vec<u32> = Vec::new();
    let mut next = 0u32;
    let start_of = &successors.start;
    let items = &successors.items;
    // Each frame: a node, the position of its next successor in `items`, and the end
    // of its row.
    let mut frames: Vec<(u32, u32, u32)> = Vec::new();
    for root in 0..n {
        if marks[root].0 != UNSEEN {
            continue;
        }
        marks[root] = (next, next);
        next += 1;
        stack.push(root as u32);
        frames.push((root as u32, start_of[root], start_of[root + 1]));
        while let Some(frame) = frames.last_mut() {
            let v = frame.0 as usize;
            if frame.1 < frame.2 {
                let w = items[frame.1 as usize] as usize;
                frame.1 += 1;
                let (index_w, _) = marks[w];
                if index_w == UNSEEN {
                    marks[w] = (next, next);
                    next += 1;
                    stack.push(w as u32);
                    frames.push((w as u32, start_of[w], start_of[w + 1]));
                } else if index_w != DONE {
                    let low = &mut marks[v].1;
                    *low = (*low).min(index_w);
                }
                continue;
            }
            frames.pop();
            let (index_v, low_v) = marks[v];
            if let Some(parent) = frames.last() {
                let low = &mut marks[parent.0 as usize].1;
                *low = (*low).min(low_v);
            }
            if low_v == index_v {
                // Most components are one unknown: `v` on top of the stack.
                if stack.last() == Some(&(v as u32)) {
                    stack.pop();
                    marks[v].0 = DONE;
                    emit(&[v as u32]);
                    continue;
                }
                // Members are the stack above `v`, `v` first (discovery order).
                let at = stack
                    .iter()
                    .rposition(|&w| w as usize == v)
                    .expect("Tarjan stack holds the root");
                for &w in &stack[at..] {
                    marks[w as usize].0 = DONE;
                }
                emit(&stack[at..]);
                stack.truncate(at);
            }
        }
    }
}

/// True when the single-member component `u` reads itself.
pub fn is_self_loop(deps: &Rows, u: usize) -> bool {
    // A plain loop: rows are short, and `contains` is a call here.
    deps.row(u).iter().any(|&v| v as usize == u)
}
