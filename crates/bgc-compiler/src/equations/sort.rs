//! Causal ordering: the dependency graph of the unknowns, its strongly connected
//! components in dependency order (Tarjan, iterative so that long chains do not
//! overflow the stack), and the blocks they become.

use super::context::{Ctx, Def};
use super::dag::{Dag, children};
use crate::ode::{Node, NodeId};

/// The unknowns read by each unknown's definition.
pub fn dependencies(ctx: &Ctx<'_>) -> Vec<Vec<u32>> {
    let mut stamp = vec![u32::MAX; ctx.dag.nodes.len()];
    let mut stack = Vec::new();
    ctx.unknowns
        .iter()
        .enumerate()
        .map(|(u, unknown)| match unknown.def {
            Some(Def::Explicit(root) | Def::Implicit(root)) => {
                read_vars(&ctx.dag, root, u as u32, &mut stamp, &mut stack)
            }
            None => Vec::new(),
        })
        .collect()
}

/// The distinct `Var` leaves under `root`; `stamp` marks nodes seen in this pass.
pub fn read_vars(
    dag: &Dag,
    root: NodeId,
    pass: u32,
    stamp: &mut [u32],
    stack: &mut Vec<NodeId>,
) -> Vec<u32> {
    let mut vars = Vec::new();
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
        stack.extend(children(node));
    }
    vars
}

/// Strongly connected components of the graph `0..n` → `successors`, each emitted
/// after every component it reaches (so: dependencies first). Members of a
/// component come in discovery order.
pub fn components(n: usize, successors: &dyn Fn(usize) -> Vec<usize>) -> Vec<Vec<usize>> {
    const UNSEEN: usize = usize::MAX;
    let mut index = vec![UNSEEN; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut result = Vec::new();
    let mut next = 0;
    // Each frame: a node, its successors, and how many of them are done.
    let mut frames: Vec<(usize, Vec<usize>, usize)> = Vec::new();
    for start in 0..n {
        if index[start] != UNSEEN {
            continue;
        }
        index[start] = next;
        low[start] = next;
        next += 1;
        stack.push(start);
        on_stack[start] = true;
        frames.push((start, successors(start), 0));
        while let Some(frame) = frames.last_mut() {
            let v = frame.0;
            if frame.2 < frame.1.len() {
                let w = frame.1[frame.2];
                frame.2 += 1;
                if index[w] == UNSEEN {
                    index[w] = next;
                    low[w] = next;
                    next += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    frames.push((w, successors(w), 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
                continue;
            }
            frames.pop();
            if let Some(parent) = frames.last() {
                let p = parent.0;
                low[p] = low[p].min(low[v]);
            }
            if low[v] == index[v] {
                let mut component = Vec::new();
                loop {
                    let w = stack.pop().expect("Tarjan stack underflow");
                    on_stack[w] = false;
                    component.push(w);
                    if w == v {
                        break;
                    }
                }
                component.reverse();
                result.push(component);
            }
        }
    }
    result
}

/// True when the single-member component `u` reads itself.
pub fn is_self_loop(deps: &[Vec<u32>], u: usize) -> bool {
    deps[u].contains(&(u as u32))
}
