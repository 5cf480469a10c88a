//! The result: the causal blocks rebuilt into the final DAG, with each unknown either
//! an algebraic variable (used more than once, or named, and not trivial) or inlined
//! where it is read.

use bgc_parser::Diagnostic;

use super::Deps;
use super::codes;
use super::constants::lower_constant;
use super::context::{Ctx, Def, StateRef};
use super::dag::{Dag, FastMap, children};
use super::events;
use super::jacobian::{VarDef, jacobian};
use super::loops::{Block, NewtonBlock};
use super::memo::OnePassMemo;
use super::rebuild::rebuild;
use super::sort::read_vars;
use crate::frontend::{eval_const, param_values};
use crate::graph::{BondGraph, ElementKind, Expr};
use crate::ode::{self, Node, NodeId};

/// Build the `ode::System` from the ordered blocks.
pub fn assemble(ctx: &mut Ctx<'_>, blocks: &[Block], deps: &Deps) -> ode::System {
    let graph = ctx.graph;
    // The final DAG is about as big as the first one.
    let mut out = Dag::with_capacity(ctx.dag.nodes.len());
    let mut diags = Vec::new();
    let params = graph
        .params
        .iter()
        .map(|p| ode::Param {
            name: p.name.clone(),
            value: lower_constant(
                &mut out,
                &p.value,
                &|| format!("param `{}`", p.name),
                p.span,
                &mut diags,
            ),
            overridable: p.overridable,
        })
        .collect();
    // The drafts' names move into the result (the default outputs copy them from
    // there): 2·10^4 string copies fewer at 10^4 cells.
    let states: Vec<ode::State> = ctx
        .states
        .iter_mut()
        .map(|s| {
            let element = &graph.elements[s.element.index()];
            let init = match &element.initial {
                Some(expr) => lower_constant(
                    &mut out,
                    expr,
                    &|| format!("the initial value of `{}`", element.name),
                    element.span,
                    &mut diags,
                ),
                None => out.zero(),
            };
            ode::State {
                name: std::mem::take(&mut s.name),
                element: String::from(&*element.name),
                kind: s.kind,
                init,
            }
        })
        .collect();
    ctx.diags.extend(diags);

    let uses = count_uses(ctx, blocks, deps);
    let mut value_of: Vec<Option<NodeId>> = vec![None; ctx.unknowns.len()];
    let mut memo = OnePassMemo::with_capacity(ctx.dag.nodes.len());
    // Sized up front: at 10^5 cells these grow to 3·10^5 entries, and each doubling
    // copies megabytes that are no longer in cache.
    let most = most_vars(ctx, blocks, &uses);
    let mut vars: Vec<ode::VarInfo> = Vec::with_capacity(most);
    let mut defs: Vec<VarDef> = Vec::with_capacity(most);
    let mut steps = Vec::with_capacity(most);
    let new_var = |vars: &mut Vec<ode::VarInfo>, out: &mut Dag, name: String| {
        vars.push(ode::VarInfo { name });
        let k = (vars.len() - 1) as u32;
        (k, out.intern(Node::Var(k)))
    };
    for block in blocks {
        match block {
            Block::Assign(u) => {
                let unknown = &ctx.unknowns[*u as usize];
                let Some(Def::Explicit(def)) = unknown.def else {
                    panic!("assigned unknown without explicit definition")
                };
                if uses[*u as usize] == 0 && !unknown.named {
                    continue;
                }
                let value = translate(&ctx.dag, &mut out, def, &value_of, &mut memo);
                let trivial = matches!(
                    out.node(value),
                    Node::Const(_) | Node::Param(_) | Node::State(_) | Node::Var(_) | Node::Time
                );
                if trivial || (uses[*u as usize] < 2 && !unknown.named) {
                    value_of[*u as usize] = Some(value);
                } else {
                    let (k, node) = new_var(&mut vars, &mut out, ctx.name(*u));
                    steps.push(ode::Step::Assign { var: k, value });
                    defs.push(VarDef::Explicit(value));
                    value_of[*u as usize] = Some(node);
                }
            }
            Block::Newton(newton) => {
                let NewtonBlock {
                    tears,
                    residuals,
                    jacobian,
                } = &**newton;
                let mut newton_vars = Vec::new();
                let mut var_node = None;
                for &t in tears {
                    let (k, node) = new_var(&mut vars, &mut out, ctx.name(t));
                    defs.push(VarDef::Coupled);
                    newton_vars.push(k);
                    var_node = Some(node);
                    value_of[t as usize] = Some(node);
                }
                let residuals: Vec<NodeId> = residuals
                    .iter()
                    .map(|&r| translate(&ctx.dag, &mut out, r, &value_of, &mut memo))
                    .collect();
                let jacobian: Vec<NodeId> = jacobian
                    .iter()
                    .map(|&j| translate(&ctx.dag, &mut out, j, &value_of, &mut memo))
                    .collect();
                // One unknown: its partials by the states follow from the residual by
                // the implicit function theorem, symbolically (`jacobian::VarDef`).
                if let ([residual], [slope], Some(var)) = (&residuals[..], &jacobian[..], var_node)
                {
                    *defs.last_mut().expect("a tear was pushed") = VarDef::Implicit {
                        var,
                        residual: *residual,
                        slope: *slope,
                    };
                }
                steps.push(ode::Step::Newton {
                    vars: newton_vars,
                    residuals,
                    jacobian,
                });
            }
        }
    }
    let read = |u: u32, value_of: &[Option<NodeId>]| {
        value_of[u as usize]
            .unwrap_or_else(|| panic!("unknown {} read before it is computed", ctx.name(u)))
    };
    let derivatives: Vec<NodeId> = ctx
        .states
        .iter()
        .map(|s| read(s.derivative, &value_of))
        .collect();
    let relations = ctx
        .relations
        .iter()
        .map(|r| {
            let lhs = translate(&ctx.dag, &mut out, r.lhs, &value_of, &mut memo);
            let rhs = translate(&ctx.dag, &mut out, r.rhs, &value_of, &mut memo);
            events::relation(&mut out, r.op, lhs, rhs, r.origin.clone())
        })
        .collect();
    let outputs = if graph.outputs.is_empty() {
        states
            .iter()
            .enumerate()
            .map(|(i, s)| ode::Output {
                name: s.name.clone(),
                value: out.intern(Node::State(i as u32)),
            })
            .collect()
    } else {
        graph
            .outputs
            .iter()
            .map(|&s| ode::Output {
                name: graph.signals[s.index()].name.clone(),
                value: read(ctx.signal(s), &value_of),
            })
            .collect()
    };
    number_repeated_names(&mut vars);
    let jacobian = jacobian(&mut out, &defs, &derivatives);
    note_differential_causality(ctx);
    let experiment = experiment(&mut out, graph, &mut ctx.diags);
    ode::System {
        name: graph.name.clone(),
        nodes: out.nodes,
        params,
        states,
        vars,
        steps,
        derivatives,
        outputs,
        relations,
        helds: std::mem::take(&mut ctx.helds),
        jacobian,
        experiment,
    }
}

/// The experiment's numeric settings as nodes of `out` that read only constants and
/// params, so they follow overrides (`--param`) as derived params do.
fn experiment(out: &mut Dag, graph: &BondGraph, diags: &mut Vec<Diagnostic>) -> ode::Experiment {
    let e = &graph.experiment;
    let mut node = |name: &str, setting: &Option<Expr>| {
        setting.as_ref().map(|expr| {
            let what = || format!("the experiment setting `{name}`");
            lower_constant(out, expr, &what, graph.span, diags)
        })
    };
    ode::Experiment {
        start: node("start", &e.start),
        stop: node("stop", &e.stop),
        interval: node("interval", &e.interval),
        solver: e.solver.clone(),
        rtol: node("rtol", &e.rtol),
        atol: node("atol", &e.atol),
        max_step: node("max_step", &e.max_step),
    }
}

/// A node of the first DAG in the final one, unknowns replaced by their values.
fn translate(
    src: &Dag,
    out: &mut Dag,
    root: NodeId,
    value_of: &[Option<NodeId>],
    memo: &mut OnePassMemo,
) -> NodeId {
    let mut leaf = |_: &mut Dag, node: Node| match node {
        Node::Var(u) => Some(
            value_of[u as usize]
                .unwrap_or_else(|| panic!("unknown {u} read before it is computed")),
        ),
        _ => None,
    };
    rebuild(Some(&src.nodes), out, root, memo, &mut leaf)
}

/// An upper bound on the algebraic variables (and steps) `assemble` makes: assigned
/// unknowns read twice or more, or named, and every Newton block's tears.
#[inline(never)]
fn most_vars(ctx: &Ctx<'_>, blocks: &[Block], uses: &[u32]) -> usize {
    blocks
        .iter()
        .map(|block| match block {
            Block::Assign(u) => {
                usize::from(uses[*u as usize] >= 2 || ctx.unknowns[*u as usize].named)
            }
            Block::Newton(newton) => newton.tears.len() + 1,
        })
        .sum()
}

/// Two unnamed bonds between the same junctions share a name: the second becomes
/// `name#2`, the third `name#3`, in variable order.
#[inline(never)]
fn number_repeated_names(vars: &mut [ode::VarInfo]) {
    let mut taken: FastMap<&str, u32> =
        FastMap::with_capacity_and_hasher(vars.len(), Default::default());
    let mut repeats = Vec::new();
    for (k, var) in vars.iter().enumerate() {
        let count = taken.entry(var.name.as_str()).or_insert(0);
        *count += 1;
        if *count > 1 {
            repeats.push((k, *count));
        }
    }
    for (k, count) in repeats {
        vars[k].name = format!("{}#{count}", vars[k].name);
    }
}

/// How many distinct expressions read each unknown: definitions of others, state
/// derivatives, outputs, relations and Newton blocks.
#[inline(never)]
fn count_uses(ctx: &Ctx<'_>, blocks: &[Block], deps: &Deps) -> Vec<u32> {
    let mut uses = vec![0u32; ctx.unknowns.len()];
    // Made on first use: with the dependency rows, most models never walk.
    let mut stamp = Vec::new();
    let mut stack = Vec::new();
    let mut pass = 0u32;
    let mut read = Vec::new();
    let mut count = |root: NodeId, uses: &mut Vec<u32>| {
        read.clear();
        if stamp.is_empty() {
            stamp = vec![u32::MAX; ctx.dag.nodes.len()];
        }
        read_vars(&ctx.dag, root, pass, &mut stamp, &mut stack, &mut read);
        for &v in &read {
            uses[v as usize] += 1;
        }
        pass += 1;
    };
    for block in blocks {
        match block {
            Block::Assign(u) => {
                if let Some(Def::Explicit(def)) = ctx.unknowns[*u as usize].def {
                    // The dependency rows hold the very set a walk would find.
                    match deps.row(*u) {
                        Some(read) => read.iter().for_each(|&v| uses[v as usize] += 1),
                        None => count(def, &mut uses),
                    }
                }
            }
            Block::Newton(newton) => {
                for &r in newton.residuals.iter().chain(&newton.jacobian) {
                    count(r, &mut uses);
                }
            }
        }
    }
    for s in &ctx.states {
        uses[s.derivative as usize] += 1;
    }
    for r in &ctx.relations {
        count(r.lhs, &mut uses);
        count(r.rhs, &mut uses);
    }
    for &s in &ctx.graph.outputs {
        uses[ctx.signal(s) as usize] += 1;
    }
    uses
}

/// A note per storage element in differential causality, naming the storage
/// elements whose states it follows.
#[inline(never)]
fn note_differential_causality(ctx: &mut Ctx<'_>) {
    let graph = ctx.graph;
    let mut notes = Vec::new();
    let mut defaults: Option<Vec<f64>> = None;
    for (i, state) in ctx.state_of.iter().enumerate() {
        let Some(StateRef::Dependent(u)) = state else {
            continue;
        };
        let element = &graph.elements[i];
        let coupled: Vec<String> = states_behind(ctx, *u)
            .into_iter()
            .map(|s| {
                format!(
                    "`{}`",
                    graph.elements[ctx.states[s as usize].element.index()].name
                )
            })
            .collect();
        let quantity = if element.kind == ElementKind::I {
            "inertia"
        } else {
            "compliance"
        };
        let message = if coupled.is_empty() {
            format!(
                "`{}` is in differential causality: its state follows from the graph, and its {quantity} is eliminated symbolically",
                element.name
            )
        } else {
            format!(
                "`{}` is rigidly coupled to {} (differential causality): its {quantity} is combined with theirs symbolically",
                element.name,
                coupled.join(", ")
            )
        };
        let near = [element.instance];
        let note = Diagnostic::note(codes::DIFFERENTIAL_CAUSALITY, element.span, message);
        notes.push(graph.in_instance(note, near));
        // A dependent element has no state of its own, so its `p0`/`q0` was dropped
        // without a word (two rigidly coupled masses, each given a start velocity,
        // ran at the first one's). Warn unless it is zero at the defaults, as the
        // stdlib's `p0 = m*v0` is when `v0` is not set.
        if let Some(init) = &element.initial {
            let values = defaults.get_or_insert_with(|| param_values(graph));
            if eval_const(init, values) != Some(0.0) {
                let (arg, state) = if element.kind == ElementKind::I {
                    ("p0", "momentum")
                } else {
                    ("q0", "displacement")
                };
                let (from, hint) = match coupled.len() {
                    0 => (
                        "the graph".to_string(),
                        format!("remove `{arg}`: the sources around it fix this state"),
                    ),
                    1 => (
                        format!("the state of {}", coupled[0]),
                        format!("give the initial state on {} instead", coupled[0]),
                    ),
                    _ => (
                        format!("the states of {}", coupled.join(", ")),
                        format!("give the initial state on {} instead", coupled.join(" or ")),
                    ),
                };
                let warning = Diagnostic::warning(
                    codes::DEPENDENT_INITIAL_STATE,
                    element.span,
                    format!(
                        "the initial state `{arg}` of `{}` is not used: in differential causality its {state} follows from {from}",
                        element.name
                    ),
                )
                .with_hint(hint);
                notes.push(graph.in_instance(warning, near));
            }
        }
    }
    ctx.diags.extend(notes);
}

/// The states an unknown depends on, through the definitions of the unknowns it reads
/// (a bounded search: the note is a courtesy, not worth quadratic time).
fn states_behind(ctx: &Ctx<'_>, u: u32) -> Vec<u32> {
    const BUDGET: usize = 10_000;
    let mut seen: FastMap<NodeId, ()> = FastMap::default();
    let mut stack: Vec<NodeId> = Vec::new();
    let push_def = |u: u32, stack: &mut Vec<NodeId>| {
        if let Some(Def::Explicit(d) | Def::Implicit(d)) = ctx.unknowns[u as usize].def {
            stack.push(d);
        }
    };
    push_def(u, &mut stack);
    let mut states = Vec::new();
    while let Some(id) = stack.pop() {
        if seen.len() > BUDGET {
            break;
        }
        if seen.insert(id, ()).is_some() {
            continue;
        }
        match ctx.dag.node(id) {
            Node::State(s) => states.push(s),
            Node::Var(v) => push_def(v, &mut stack),
            node => stack.extend(children(node)),
        }
    }
    states.sort_unstable();
    states.dedup();
    states
}
