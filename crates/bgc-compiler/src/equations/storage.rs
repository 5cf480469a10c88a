//! States, and storage elements in differential causality.
//!
//! An I receiving flow (or a C receiving effort) is dependent storage: its p (q) is
//! not a state but `φ⁻¹(f)` of the flow the graph imposes, and its effort (flow) is the
//! time derivative of that. Time derivatives are unknowns too, defined by
//! differentiating their operand's definition; the derivatives of states are their
//! right-hand sides, which read the very efforts being defined — an algebraic loop,
//! affine in the dependent efforts, that `loops` solves (giving the combined inertia).

use super::context::{Ctx, Def, Origin, StateDraft, StateRef, Unknown, UnknownKind, state_letter};
use super::dag::{Dag, FastMap};
use super::derive::derive;
use crate::graph::{ElementId, ElementKind};
use crate::ode::{Node, NodeId, StateKind};

/// Decide for every storage element and detector whether it holds a state, and
/// allocate the state (or the dependent-state unknown).
pub fn classify(ctx: &mut Ctx<'_>) {
    let graph = ctx.graph;
    for (i, element) in graph.elements.iter().enumerate() {
        let id = ElementId(i as u32);
        let kind = match element.kind {
            ElementKind::I => StateKind::Momentum,
            ElementKind::C => StateKind::Displacement,
            ElementKind::De => StateKind::DetectorEffort,
            ElementKind::Df => StateKind::DetectorFlow,
            _ => continue,
        };
        let Some(&bond) = element.ports.first() else {
            continue;
        };
        let imposes_effort = ctx.assignment.imposes_effort(graph, id, bond);
        let (integral, derivative) = match kind {
            StateKind::Momentum => (!imposes_effort, Ctx::effort(bond)),
            StateKind::Displacement => (imposes_effort, Ctx::flow(bond)),
            StateKind::DetectorEffort => (true, Ctx::effort(bond)),
            StateKind::DetectorFlow => (true, Ctx::flow(bond)),
        };
        ctx.state_of[i] = Some(if integral {
            // Pushed, not `format!`ted: a 10^5-cell chain names 2·10^5 states here.
            let letter = state_letter(element.kind);
            let mut name = String::with_capacity(element.name.len() + 1 + letter.len());
            name.push_str(&element.name);
            name.push('.');
            name.push_str(letter);
            ctx.states.push(StateDraft {
                element: id,
                name,
                kind,
                derivative,
            });
            StateRef::Integral(ctx.states.len() as u32 - 1)
        } else {
            let u = ctx.push_unknown(Unknown::new(
                UnknownKind::DependentState(id),
                Origin::Element(id),
                false,
            ));
            StateRef::Dependent(u)
        });
    }
}

/// The unknown that is d(unknown `u`)/dt, created on first use; its definition is
/// filled in by [`define_time_derivatives`].
pub fn time_derivative(ctx: &mut Ctx<'_>, u: u32) -> u32 {
    time_derivative_in(&mut ctx.unknowns, &mut ctx.derivative_of, u)
}

fn time_derivative_in(
    unknowns: &mut Vec<Unknown>,
    derivative_of: &mut FastMap<u32, u32>,
    u: u32,
) -> u32 {
    if let Some(&d) = derivative_of.get(&u) {
        return d;
    }
    let origin = unknowns[u as usize].origin;
    unknowns.push(Unknown::new(UnknownKind::Derivative(u), origin, false));
    let d = (unknowns.len() - 1) as u32;
    derivative_of.insert(u, d);
    d
}

/// Define every time-derivative unknown by differentiating its operand's definition
/// (which may create more of them: a worklist until none is left).
pub fn define_time_derivatives(ctx: &mut Ctx<'_>) {
    let mut done = 0;
    loop {
        let pending: Vec<(u32, u32)> = ctx
            .unknowns
            .iter()
            .enumerate()
            .skip(done)
            .filter_map(|(d, unknown)| match unknown.kind {
                UnknownKind::Derivative(u) if unknown.def.is_none() => Some((d as u32, u)),
                _ => None,
            })
            .collect();
        done = ctx.unknowns.len();
        if pending.is_empty() {
            break;
        }
        for (d, u) in pending {
            define_one(ctx, d, u);
        }
    }
}

fn define_one(ctx: &mut Ctx<'_>, d: u32, u: u32) {
    let operand = match ctx.unknowns[u as usize].def {
        Some(Def::Explicit(node)) => node,
        // An earlier error left it undefined; that error is already reported.
        None => return,
        Some(Def::Implicit(residual)) => {
            define_implicit(ctx, d, u, residual);
            return;
        }
    };
    let mut dag = std::mem::take(&mut ctx.dag);
    let states: Vec<u32> = ctx.states.iter().map(|s| s.derivative).collect();
    let unknowns = &mut ctx.unknowns;
    let derivative_of = &mut ctx.derivative_of;
    let mut memo = FastMap::default();
    let mut leaf = |dag: &mut Dag, node: Node| match node {
        Node::Time => dag.one(),
        Node::State(i) => dag.intern(Node::Var(states[i as usize])),
        Node::Var(v) => {
            let dv = time_derivative_in(unknowns, derivative_of, v);
            dag.intern(Node::Var(dv))
        }
        _ => dag.zero(),
    };
    let value = derive(&mut dag, operand, &mut memo, &mut leaf);
    ctx.dag = dag;
    let origin = ctx.unknowns[u as usize].origin;
    ctx.define(d, Def::Explicit(value), origin);
}

/// `u` is defined by `residual(u, …) = 0` (solved by Newton at run time): by the
/// implicit-function theorem its time derivative is `−(∂r/∂t with u̇ = 0) / (∂r/∂u)`,
/// where the numerator differentiates every other unknown, state and `t` through time.
/// This is how a storage element in differential causality whose law has no symbolic
/// inverse stays an ODE: its state is found by Newton, its rate from this.
fn define_implicit(ctx: &mut Ctx<'_>, d: u32, u: u32, residual: NodeId) {
    let mut dag = std::mem::take(&mut ctx.dag);
    let mut memo = FastMap::default();
    let mut partial_leaf = |dag: &mut Dag, node: Node| match node {
        Node::Var(v) if v == u => dag.one(),
        _ => dag.zero(),
    };
    let partial = derive(&mut dag, residual, &mut memo, &mut partial_leaf);
    let states: Vec<u32> = ctx.states.iter().map(|s| s.derivative).collect();
    let unknowns = &mut ctx.unknowns;
    let derivative_of = &mut ctx.derivative_of;
    let mut memo = FastMap::default();
    let mut rest_leaf = |dag: &mut Dag, node: Node| match node {
        Node::Time => dag.one(),
        Node::State(i) => dag.intern(Node::Var(states[i as usize])),
        Node::Var(v) if v == u => dag.zero(),
        Node::Var(v) => {
            let dv = time_derivative_in(unknowns, derivative_of, v);
            dag.intern(Node::Var(dv))
        }
        _ => dag.zero(),
    };
    let rest = derive(&mut dag, residual, &mut memo, &mut rest_leaf);
    let minus_rest = dag.neg(rest);
    let value = dag.div(minus_rest, partial);
    ctx.dag = dag;
    let origin = ctx.unknowns[u as usize].origin;
    ctx.define(d, Def::Explicit(value), origin);
}
