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
/// in this pass.
pub fn read_vars(
    dag: &Dag,
    root: NodeId,
    pass: u32,
    stamp: &mut [u32],
    stack: &mut Vec<NodeId>,
    vars: &mut Vec<u32>,
) {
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

/// Strongly connected components of the graph `0..n` → `successors`, each emitted
/// after every component it reaches (so: dependencies first). Members of a
/// component come in discovery order.
pub fn components(successors: &Rows) -> Rows {
    const UNSEEN: u32 = u32::MAX;
    let n = successors.len();
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0u32; n];
    let mut on_stack = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut result = Rows::with_capacity(n, n);
    let mut next = 0u32;
    // Each frame: a node and how many of its successors are done.
    let mut frames: Vec<(u32, u32)> = Vec::new();
    for start in 0..n {
        if index[start] != UNSEEN {
            continue;
        }
        index[start] = next;
        low[start] = next;
        next += 1;
        stack.push(start as u32);
        on_stack[start] = true;
        frames.push((start as u32, 0));
        while let Some(frame) = frames.last_mut() {
            let v = frame.0 as usize;
            let out = successors.row(v);
            if (frame.1 as usize) < out.len() {
                let w = out[frame.1 as usize] as usize;
                frame.1 += 1;
                if index[w] == UNSEEN {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w as u32);
                    on_stack[w] = true;
                    frames.push((w as u32, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            frames.pop();
            if let Some(parent) = frames.last() {
                let p = parent.0 as usize;
                low[p] = low[p].min(low[v]);
            }
            if low[v] == index[v] {
                let first = result.items.len();
                loop {
                    let w = stack.pop().expect("Tarjan stack underflow");
                    on_stack[w as usize] = false;
                    result.items.push(w);
                    if w as usize == v {
                        break;
                    }
                }
                result.items[first..].reverse();
                result.end_row();
            }
        }
    }
    result
}

/// True when the single-member component `u` reads itself.
pub fn is_self_loop(deps: &Rows, u: usize) -> bool {
    deps.row(u).contains(&(u as u32))
}
