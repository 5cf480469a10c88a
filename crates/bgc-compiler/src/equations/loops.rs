//! Algebraic loops: tearing, the symbolic solution of loops affine in their tearing
//! variables, and Newton blocks for the rest.

use bgc_parser::Diagnostic;

use super::codes;
use super::context::{Ctx, Def, UnknownKind};
use super::dag::{Dag, FastMap, children};
use super::derive::derive;
use super::rebuild::rebuild;
use super::sort::{Rows, components};
use crate::graph::BinOp::{Add, Div, Mul, Pow, Sub};
use crate::graph::{Func, UnOp};
use crate::ode::{Node, NodeId};

/// Loops with more tearing variables than this go to Newton even when affine: the
/// symbolic elimination grows quickly and is no cheaper than an LU at run time.
const MAX_SYMBOLIC_TEARS: usize = 4;

/// One step of the causal order, in terms of unknowns. A Newton block is boxed so
/// that a block is 16 bytes, not 80: a 10^5-cell model has over a million blocks,
/// nearly all assignments.
#[derive(Clone, Debug)]
pub enum Block {
    Assign(u32),
    Newton(Box<NewtonBlock>),
}

/// Solve `residuals = 0` for `tears` (in the first DAG; residuals read only the tears
/// and unknowns computed earlier).
#[derive(Clone, Debug)]
pub struct NewtonBlock {
    pub tears: Vec<u32>,
    pub residuals: Vec<NodeId>,
    pub jacobian: Vec<NodeId>,
}

/// Turn the loop `members` (a strongly connected component) into blocks.
pub fn solve_loop(ctx: &mut Ctx<'_>, deps: &Rows, members: &[u32]) -> Vec<Block> {
    let (tears, rest) = tear(ctx, deps, members);
    // Each non-tear member as an expression of the tears and of earlier unknowns.
    let mut expanded: FastMap<u32, NodeId> = FastMap::default();
    let mut memo = FastMap::default();
    for &v in &rest {
        let Some(Def::Explicit(def)) = ctx.unknowns[v as usize].def else {
            panic!("implicit unknown {} was not torn", ctx.name(v))
        };
        let value = substitute(&mut ctx.dag, def, &expanded, &mut memo);
        expanded.insert(v, value);
    }
    let residuals: Vec<NodeId> = tears
        .iter()
        .map(|&t| match ctx.unknowns[t as usize].def {
            Some(Def::Explicit(def)) => {
                let value = substitute(&mut ctx.dag, def, &expanded, &mut memo);
                let var = ctx.var(t);
                ctx.dag.sub(var, value)
            }
            Some(Def::Implicit(residual)) => {
                substitute(&mut ctx.dag, residual, &expanded, &mut memo)
            }
            None => panic!("loop member without definition"),
        })
        .collect();
    let jacobian = jacobian(&mut ctx.dag, &residuals, &tears);
    let names = tears
        .iter()
        .map(|&t| format!("`{}`", ctx.name(t)))
        .collect::<Vec<_>>()
        .join(", ");
    let span = ctx.origin_span(tears[0]);
    let near = [ctx.origin_instance(tears[0])];
    let differential = members.iter().any(|&m| {
        matches!(
            ctx.unknowns[m as usize].kind,
            UnknownKind::Derivative(_) | UnknownKind::DependentState(_)
        )
    });
    // Constant partials are not enough: a tear read by a condition, a comparison or a
    // step function (sign, floor, ceil) has a zero derivative but is no affine term,
    // and setting it to 0 to take the offsets would pick one branch for good.
    let affine = jacobian
        .iter()
        .all(|&entry| !reads_any(&ctx.dag, entry, &tears))
        && residuals
            .iter()
            .all(|&r| !reads_through_a_step(&ctx.dag, r, &tears));
    let mut blocks = Vec::with_capacity(members.len());
    if affine && tears.len() <= MAX_SYMBOLIC_TEARS {
        let zeros: FastMap<u32, NodeId> = tears.iter().map(|&t| (t, ctx.dag.zero())).collect();
        let mut zero_memo = FastMap::default();
        let offsets: Vec<NodeId> = residuals
            .iter()
            .map(|&r| substitute(&mut ctx.dag, r, &zeros, &mut zero_memo))
            .collect();
        let Some(solution) = solve_linear(&mut ctx.dag, &jacobian, &offsets) else {
            let diag = Diagnostic::error(
                codes::SINGULAR_LOOP,
                span,
                format!("the algebraic loop through {names} has no unique solution"),
            );
            ctx.diags.push(ctx.graph.in_instance(diag, near));
            return blocks;
        };
        for (&t, &value) in tears.iter().zip(&solution) {
            ctx.unknowns[t as usize].def = Some(Def::Explicit(value));
            blocks.push(Block::Assign(t));
            // An R law announced as solved numerically turned out affine: say what
            // was done instead (no iteration happens at run time).
            if let Some((index, symbolic)) = ctx.numeric_laws.remove(&t) {
                ctx.diags[index] = ctx.graph.in_instance(symbolic, [ctx.origin_instance(t)]);
            }
        }
        if !differential {
            // One member is an implicit law of its own, not a loop ("of 1 variables").
            let message = if members.len() == 1 {
                format!("the implicit equation of {names} is solved symbolically")
            } else {
                format!(
                    "algebraic loop of {} variables solved symbolically for {names}",
                    members.len()
                )
            };
            let note = Diagnostic::note(codes::LOOP_SOLVED, span, message);
            ctx.diags.push(ctx.graph.in_instance(note, near));
        }
    } else {
        let (message, why) = if members.len() == 1 {
            (
                format!("the implicit equation of {names} is solved by Newton iteration"),
                "the equation has no symbolic solution for it",
            )
        } else {
            (
                format!(
                    "algebraic loop of {} variables solved by Newton iteration on {names}",
                    members.len()
                ),
                "the loop is not affine in its tearing variables",
            )
        };
        let note = Diagnostic::note(codes::LOOP_NEWTON, span, message).with_note(why);
        ctx.diags.push(ctx.graph.in_instance(note, near));
        blocks.push(Block::Newton(Box::new(NewtonBlock {
            tears: tears.clone(),
            residuals,
            jacobian,
        })));
    }
    blocks.extend(rest.into_iter().map(Block::Assign));
    blocks
}

/// Choose tearing variables so that the rest of the loop is acyclic: implicit
/// unknowns first (they must be iterated), then greedily the member of a remaining
/// cycle that is an R variable and read most often. Returns the tears and the other
/// members in causal order.
fn tear(ctx: &Ctx<'_>, deps: &Rows, members: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let local: FastMap<u32, usize> = members.iter().enumerate().map(|(i, &m)| (m, i)).collect();
    let mut torn = vec![false; members.len()];
    for (i, &m) in members.iter().enumerate() {
        torn[i] = matches!(ctx.unknowns[m as usize].def, Some(Def::Implicit(_)));
    }
    loop {
        let successors = Rows::from_fn(members.len(), |i, row| {
            if torn[i] {
                return;
            }
            row.extend(
                deps.row(members[i] as usize)
                    .iter()
                    .filter_map(|d| local.get(d).copied())
                    .filter(|&j| !torn[j])
                    .map(|j| j as u32),
            );
        });
        let order = components(&successors);
        let cyclic = order
            .iter()
            .find(|c| c.len() > 1 || successors.row(c[0] as usize).contains(&c[0]));
        let Some(cycle) = cyclic else {
            let tears = members
                .iter()
                .zip(&torn)
                .filter(|(_, t)| **t)
                .map(|(&m, _)| m)
                .collect();
            let rest = order
                .iter()
                .flatten()
                .filter(|&&i| !torn[i as usize])
                .map(|&i| members[i as usize])
                .collect();
            return (tears, rest);
        };
        let readers = |i: u32| {
            cycle
                .iter()
                .filter(|&&j| successors.row(j as usize).contains(&i))
                .count()
        };
        let best = cycle
            .iter()
            .copied()
            .max_by_key(|&i| {
                (
                    ctx.unknowns[members[i as usize] as usize].of_resistor,
                    readers(i),
                    std::cmp::Reverse(i),
                )
            })
            .expect("a cycle has members") as usize;
        torn[best] = true;
    }
}

/// Replace `Var(u)` by `values[u]` where given.
fn substitute(
    dag: &mut Dag,
    root: NodeId,
    values: &FastMap<u32, NodeId>,
    memo: &mut FastMap<NodeId, NodeId>,
) -> NodeId {
    // Memo entries stay valid while `values` only grows with unknowns not yet read
    // (members are expanded in causal order).
    let mut leaf = |_: &mut Dag, node: Node| match node {
        Node::Var(u) => values.get(&u).copied(),
        _ => None,
    };
    rebuild(None, dag, root, memo, &mut leaf)
}

/// Row-major d residual_i / d tear_j.
fn jacobian(dag: &mut Dag, residuals: &[NodeId], tears: &[u32]) -> Vec<NodeId> {
    let mut entries = Vec::with_capacity(residuals.len() * tears.len());
    for &r in residuals {
        for &t in tears {
            let mut memo = FastMap::default();
            let mut leaf = |dag: &mut Dag, node: Node| {
                if node == Node::Var(t) {
                    dag.one()
                } else {
                    dag.zero()
                }
            };
            entries.push(derive(dag, r, &mut memo, &mut leaf));
        }
    }
    entries
}

fn reads_any(dag: &Dag, root: NodeId, vars: &[u32]) -> bool {
    let mut seen: FastMap<NodeId, ()> = FastMap::default();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        if seen.insert(id, ()).is_some() {
            continue;
        }
        match dag.node(id) {
            Node::Var(v) if vars.contains(&v) => return true,
            node => stack.extend(children(node)),
        }
    }
    false
}

/// Whether `root` reads one of `vars` where its value jumps: in an `if` condition, a
/// comparison, `and`/`or`/`not`, or `sign`/`floor`/`ceil`.
fn reads_through_a_step(dag: &Dag, root: NodeId, vars: &[u32]) -> bool {
    let mut seen: FastMap<NodeId, ()> = FastMap::default();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        if seen.insert(id, ()).is_some() {
            continue;
        }
        let step_input = match dag.node(id) {
            Node::If(c, _, _) => Some(c),
            Node::Binary(op, _, _) if !matches!(op, Add | Sub | Mul | Div | Pow) => Some(id),
            Node::Unary(UnOp::Not, a) | Node::Call1(Func::Sign | Func::Floor | Func::Ceil, a) => {
                Some(a)
            }
            _ => None,
        };
        if step_input.is_some_and(|input| reads_any(dag, input, vars)) {
            return true;
        }
        stack.extend(children(dag.node(id)));
    }
    false
}

/// Solve `A·x + b = 0` symbolically by Gaussian elimination (pivots chosen among
/// entries not known to be zero, constants preferred); `None` when a column has no
/// possible pivot.
fn solve_linear(dag: &mut Dag, a: &[NodeId], b: &[NodeId]) -> Option<Vec<NodeId>> {
    let n = b.len();
    let mut m: Vec<Vec<NodeId>> = (0..n)
        .map(|i| {
            let mut row = a[i * n..(i + 1) * n].to_vec();
            row.push(dag.neg(b[i]));
            row
        })
        .collect();
    for c in 0..n {
        let candidates = (c..n).filter(|&r| !dag.is_const(m[r][c], 0.0));
        let pivot = candidates
            .clone()
            .find(|&r| dag.constant(m[r][c]).is_some())
            .or_else(|| candidates.clone().next())?;
        m.swap(c, pivot);
        for r in c + 1..n {
            if dag.is_const(m[r][c], 0.0) {
                continue;
            }
            let factor = dag.div(m[r][c], m[c][c]);
            let pivot_row = m[c].clone();
            for (entry, &above) in m[r].iter_mut().zip(&pivot_row).skip(c) {
                let scaled = dag.mul(factor, above);
                *entry = dag.sub(*entry, scaled);
            }
        }
    }
    let mut x = vec![dag.zero(); n];
    for c in (0..n).rev() {
        let mut acc = m[c][n];
        for j in c + 1..n {
            let known = dag.mul(m[c][j], x[j]);
            acc = dag.sub(acc, known);
        }
        x[c] = dag.div(acc, m[c][c]);
    }
    Some(x)
}
