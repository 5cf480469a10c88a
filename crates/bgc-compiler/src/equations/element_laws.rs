//! Each element's equations in causal form: which of its bond variables it defines,
//! given the strokes, and by what expression (LANGUAGE.md §3).

use bgc_parser::Diagnostic;

use super::codes;
use super::context::{Ctx, Def, Origin, StateRef};
use super::invert::invert;
use super::storage::time_derivative;
use crate::graph::{BinOp, BondId, Element, ElementId, ElementKind, Expr, InstanceId, Law, Var};
use crate::ode::NodeId;

/// Define every bond variable and signal of the graph.
#[inline(never)]
pub fn define_all(ctx: &mut Ctx<'_>) {
    let graph = ctx.graph;
    for i in 0..graph.elements.len() {
        let first_diag = ctx.diags.len();
        define_element(ctx, ElementId(i as u32));
        place_since(ctx, first_diag, graph.elements[i].instance);
    }
    for (i, signal) in graph.signals.iter().enumerate() {
        let u = ctx.signal(crate::graph::SignalId(i as u32));
        let first_diag = ctx.diags.len();
        let value = ctx.lower(&signal.value, &signal.name, signal.span);
        place_since(ctx, first_diag, signal.instance);
        ctx.define(
            u,
            Def::Explicit(value),
            Origin::Signal(crate::graph::SignalId(i as u32)),
        );
    }
}

/// Label the diagnostics from `first` on with the instance they were raised in (see
/// [`crate::graph::BondGraph::in_instance`]).
fn place_since(ctx: &mut Ctx<'_>, first: usize, instance: Option<InstanceId>) {
    for diag in &mut ctx.diags[first..] {
        ctx.graph.place(diag, [instance]);
    }
}

fn define_element(ctx: &mut Ctx<'_>, id: ElementId) {
    let graph = ctx.graph;
    let element = &graph.elements[id.index()];
    use ElementKind::*;
    match element.kind {
        Zero => junction(ctx, id, element, true),
        One => junction(ctx, id, element, false),
        I => storage(ctx, id, element, Var::F, Var::P),
        C => storage(ctx, id, element, Var::E, Var::Q),
        R | MR => resistor(ctx, id, element),
        Se | MSe => source(ctx, id, element, Var::E),
        Sf | MSf => source(ctx, id, element, Var::F),
        TF | MTF => two_port(ctx, id, element, false),
        GY | MGY => two_port(ctx, id, element, true),
        De => detector(ctx, id, element, Var::F),
        Df => detector(ctx, id, element, Var::E),
    }
}

fn imposes_effort(ctx: &Ctx<'_>, id: ElementId, bond: BondId) -> bool {
    ctx.assignment.imposes_effort(ctx.graph, id, bond)
}

/// Picks the effort or the flow unknown of a bond.
type BondVariable = fn(BondId) -> u32;

/// A 0-junction: the one bond that brings the effort sets it on all others, and its
/// flow is the signed sum of theirs (+ into the junction, − out). A 1-junction dually.
fn junction(ctx: &mut Ctx<'_>, id: ElementId, element: &Element, zero: bool) {
    // The strong bond of a 0-junction imposes effort on it; of a 1-junction, flow.
    let mut strong_bonds = element
        .ports
        .iter()
        .copied()
        .filter(|&b| imposes_effort(ctx, id, b) != zero);
    let first = strong_bonds.next();
    let more = strong_bonds.count();
    let (Some(strong), 0) = (first, more) else {
        let what = if zero { "effort" } else { "flow" };
        ctx.diags.push(Diagnostic::error(
            codes::INVALID_CAUSALITY,
            element.span,
            format!(
                "junction `{}` needs exactly one bond imposing its {what}, but has {}",
                element.name,
                usize::from(first.is_some()) + more
            ),
        ));
        return;
    };
    let (common, summed): (BondVariable, BondVariable) = if zero {
        (Ctx::effort, Ctx::flow)
    } else {
        (Ctx::flow, Ctx::effort)
    };
    let graph = ctx.graph;
    let sign = |b: BondId| {
        if graph.bonds[b.index()].to.element == id {
            1.0
        } else {
            -1.0
        }
    };
    let strong_sign = sign(strong);
    let given = ctx.var(common(strong));
    let zero = ctx.dag.zero();
    let mut sum = zero;
    for &b in element.ports.iter().filter(|&&b| b != strong) {
        ctx.define(common(b), Def::Explicit(given), Origin::Element(id));
        let term = ctx.var(summed(b));
        sum = if -strong_sign * sign(b) > 0.0 {
            // 0 + x is x: the first positive term without a trip through `add`.
            if sum == zero {
                term
            } else {
                ctx.dag.add(sum, term)
            }
        } else {
            ctx.dag.sub(sum, term)
        };
    }
    ctx.define(summed(strong), Def::Explicit(sum), Origin::Element(id));
}

/// I (output `f`, state `p`) or C (output `e`, state `q`).
fn storage(ctx: &mut Ctx<'_>, id: ElementId, element: &Element, output: Var, state: Var) {
    let bond = element.ports[0];
    let Some(law) = element.laws.iter().find(|l| l.lhs == output) else {
        missing_law(ctx, element, output);
        return;
    };
    let (out, other) = if output == Var::F {
        (Ctx::flow(bond), Ctx::effort(bond))
    } else {
        (Ctx::effort(bond), Ctx::flow(bond))
    };
    match ctx.state_of[id.index()] {
        Some(StateRef::Integral(_)) => {
            let value = ctx.lower(&law.rhs, &element.name, law.span);
            ctx.define(out, Def::Explicit(value), Origin::Element(id));
        }
        Some(StateRef::Dependent(u)) => {
            // The graph imposes `out`; the state follows from the law's inverse, and
            // the conjugate variable is the state's time derivative.
            let given = if output == Var::F {
                Expr::Flow(bond)
            } else {
                Expr::Effort(bond)
            };
            let is_state = |e: &Expr| *e == Expr::State(id);
            let Some(inverse) = invert(&law.rhs, &is_state, given) else {
                dependent_without_inverse(ctx, id, element, law, (u, out, other), state);
                return;
            };
            let value = ctx.lower(&inverse, &element.name, law.span);
            ctx.define(u, Def::Explicit(value), Origin::Element(id));
            let derivative = time_derivative(ctx, u);
            let value = ctx.var(derivative);
            ctx.define(other, Def::Explicit(value), Origin::Element(id));
        }
        None => panic!("storage element `{}` was not classified", element.name),
    }
}

/// A storage element in differential causality whose law `out = φ(state)` has no
/// symbolic inverse: the state is the root of `φ(state) − out = 0` (Newton at run
/// time), and its rate, the conjugate variable, follows by implicit differentiation
/// (`storage::define_time_derivatives`). Only a law that does not involve the state
/// at all cannot give it (E008).
fn dependent_without_inverse(
    ctx: &mut Ctx<'_>,
    id: ElementId,
    element: &Element,
    law: &Law,
    (u, out, other): (u32, u32, u32),
    state: Var,
) {
    let state_name = if state == Var::P { "p" } else { "q" };
    let is_state = |e: &Expr| *e == Expr::State(id);
    if !mentions(&law.rhs, &is_state) {
        ctx.diags.push(
            Diagnostic::error(
                codes::DIFFERENTIAL_NOT_INVERTIBLE,
                law.span,
                format!(
                    "`{}` is in differential causality, but its law does not depend on {state_name}, so {state_name} cannot follow from it",
                    element.name
                ),
            )
            .with_hint("make the law depend on the state, or change the graph so that the element gets integral causality"),
        );
        return;
    }
    let law_value = ctx.lower(&law.rhs, &element.name, law.span);
    let given_value = ctx.var(out);
    let residual = ctx.dag.sub(law_value, given_value);
    ctx.define(u, Def::Implicit(residual), Origin::Element(id));
    let derivative = time_derivative(ctx, u);
    let value = ctx.var(derivative);
    ctx.define(other, Def::Explicit(value), Origin::Element(id));
    ctx.diags.push(
        Diagnostic::warning(
            codes::NUMERIC_INVERSION,
            law.span,
            format!(
                "the law of `{}` cannot be solved for {state_name} symbolically: {state_name} is solved numerically at run time",
                element.name
            ),
        )
        .with_note(format!(
            "`{}` is in differential causality; the rate of {state_name} follows by implicit differentiation of its law",
            element.name
        ))
        .with_hint(format!("add the law in the form `{state_name} = …` to avoid the iteration")),
    );
    // As for R laws: an affine law (`f = p/2 + p/4`) is solved symbolically by the
    // loop stage after all, and then this warning gives way to a note.
    let symbolic = Diagnostic::note(
        codes::LOOP_SOLVED,
        law.span,
        format!(
            "the law of `{}` is solved for {state_name} symbolically",
            element.name
        ),
    );
    ctx.numeric_laws.insert(u, (ctx.diags.len() - 1, symbolic));
}

/// Whether `expr` is `x`, `c·x`, `x·c` or `x/c` with `c` free of `x`.
fn proportional(expr: &Expr, is_x: &impl Fn(&Expr) -> bool) -> bool {
    let free = |e: &Expr| !mentions(e, is_x);
    match expr {
        Expr::Binary(BinOp::Mul, a, b) => (is_x(a) && free(b)) || (free(a) && is_x(b)),
        Expr::Binary(BinOp::Div, a, b) => is_x(a) && free(b),
        other => is_x(other),
    }
}

/// Whether `expr` contains a leaf for which `is_leaf` holds.
fn mentions(expr: &Expr, is_leaf: &impl Fn(&Expr) -> bool) -> bool {
    if is_leaf(expr) {
        return true;
    }
    let mut found = false;
    expr.for_each_child(|child| found = found || mentions(child, is_leaf));
    found
}

fn resistor(ctx: &mut Ctx<'_>, id: ElementId, element: &Element) {
    let bond = element.ports[0];
    for u in [Ctx::effort(bond), Ctx::flow(bond)] {
        ctx.unknowns[u as usize].of_resistor = true;
    }
    let (output, input, out, inp) = if imposes_effort(ctx, id, bond) {
        (Var::E, Var::F, Ctx::effort(bond), Expr::Flow(bond))
    } else {
        (Var::F, Var::E, Ctx::flow(bond), Expr::Effort(bond))
    };
    if let Some(law) = element.laws.iter().find(|l| l.lhs == output) {
        let value = ctx.lower(&law.rhs, &element.name, law.span);
        ctx.define(out, Def::Explicit(value), Origin::Element(id));
        return;
    }
    let Some(law) = element.laws.iter().find(|l| l.lhs == input) else {
        missing_law(ctx, element, output);
        return;
    };
    let own_output = if output == Var::E {
        Expr::Effort(bond)
    } else {
        Expr::Flow(bond)
    };
    let is_output = |e: &Expr| *e == own_output;
    let (have, need) = if output == Var::E {
        ("f", "e")
    } else {
        ("e", "f")
    };
    let inverted_symbolically = Diagnostic::warning(
        codes::SYMBOLIC_INVERSION,
        law.span,
        format!(
            "the law of `{}` gives {have}, but causality needs its {need}: it is inverted symbolically",
            element.name
        ),
    )
    .with_note(format!("causality gives `{}` its {have} and needs its {need}", element.name))
    .with_hint(format!("add the law in the form `{need} = …` to use your own"));
    if let Some(inverse) = invert(&law.rhs, &is_output, inp.clone()) {
        let value = ctx.lower(&inverse, &element.name, law.span);
        ctx.define(out, Def::Explicit(value), Origin::Element(id));
        // LANGUAGE.md §3: a law forced into the other causality is said so, even when
        // the inverse is exact (it may not be the branch the author meant). A
        // proportional law (the linear form `r`) reads the same both ways.
        if proportional(&law.rhs, &is_output) {
            return;
        }
        ctx.diags.push(inverted_symbolically);
        return;
    }
    // No clean inverse: `law.rhs(out) - input = 0`, solved for `out` at run time.
    let law_value = ctx.lower(&law.rhs, &element.name, law.span);
    let input_value = match inp {
        Expr::Flow(b) => ctx.var(Ctx::flow(b)),
        _ => ctx.var(Ctx::effort(bond)),
    };
    let residual = ctx.dag.sub(law_value, input_value);
    ctx.define(out, Def::Implicit(residual), Origin::Element(id));
    ctx.diags.push(
        Diagnostic::warning(
            codes::NUMERIC_INVERSION,
            law.span,
            format!("the law of `{}` cannot be solved for {need} symbolically: it is solved numerically at run time", element.name),
        )
        .with_note(format!("causality gives `{}` its {have} and needs its {need}", element.name))
        .with_hint(format!("add the law in the form `{need} = …` to avoid the iteration")),
    );
    // `invert` knows one occurrence of the unknown; `e = 2*f + 3*f` is affine all
    // the same, and the loop stage then solves it symbolically (see `numeric_laws`).
    ctx.numeric_laws
        .insert(out, (ctx.diags.len() - 1, inverted_symbolically));
}

fn source(ctx: &mut Ctx<'_>, id: ElementId, element: &Element, imposed: Var) {
    let bond = element.ports[0];
    let effort = imposed == Var::E;
    if imposes_effort(ctx, id, bond) != effort {
        let what = if effort { "effort" } else { "flow" };
        ctx.diags.push(Diagnostic::error(
            codes::SOURCE_CAUSALITY,
            element.span,
            format!(
                "source `{}` must impose its {what}, but causality gives it the other way",
                element.name
            ),
        ));
        return;
    }
    let Some(law) = element.laws.iter().find(|l| l.lhs == imposed) else {
        missing_law(ctx, element, imposed);
        return;
    };
    let value = ctx.lower(&law.rhs, &element.name, law.span);
    let u = if effort {
        Ctx::effort(bond)
    } else {
        Ctx::flow(bond)
    };
    ctx.define(u, Def::Explicit(value), Origin::Element(id));
}

/// De imposes zero flow, Df zero effort; their pseudo-states integrate the other.
fn detector(ctx: &mut Ctx<'_>, id: ElementId, element: &Element, imposed: Var) {
    let bond = element.ports[0];
    let effort = imposed == Var::E;
    if imposes_effort(ctx, id, bond) != effort {
        ctx.diags.push(Diagnostic::error(
            codes::SOURCE_CAUSALITY,
            element.span,
            format!(
                "detector `{}` must impose a zero {}, but causality gives it the other way",
                element.name,
                if effort { "effort" } else { "flow" }
            ),
        ));
        return;
    }
    let zero = ctx.dag.zero();
    let u = if effort {
        Ctx::effort(bond)
    } else {
        Ctx::flow(bond)
    };
    ctx.define(u, Def::Explicit(zero), Origin::Element(id));
}

/// TF (`e1 = n·e2`, `f2 = n·f1`) or GY (`e1 = r·f2`, `e2 = r·f1`), solved for the
/// side the strokes make the output.
fn two_port(ctx: &mut Ctx<'_>, id: ElementId, element: &Element, gyrator: bool) {
    let (b1, b2) = (element.ports[0], element.ports[1]);
    let Some(modulus) = &element.modulus else {
        ctx.diags.push(Diagnostic::error(
            codes::MISSING_LAW,
            element.span,
            format!("`{}` has no modulus", element.name),
        ));
        return;
    };
    let n = ctx.lower(modulus, &element.name, element.span);
    let (e1, f1, e2, f2) = (
        Ctx::effort(b1),
        Ctx::flow(b1),
        Ctx::effort(b2),
        Ctx::flow(b2),
    );
    let name = Origin::Element(id);
    match (
        gyrator,
        imposes_effort(ctx, id, b1),
        imposes_effort(ctx, id, b2),
    ) {
        (false, true, false) => {
            scaled(ctx, e1, e2, n, true, name);
            scaled(ctx, f2, f1, n, true, name);
        }
        (false, false, true) => {
            scaled(ctx, e2, e1, n, false, name);
            scaled(ctx, f1, f2, n, false, name);
        }
        (true, true, true) => {
            scaled(ctx, e1, f2, n, true, name);
            scaled(ctx, e2, f1, n, true, name);
        }
        (true, false, false) => {
            scaled(ctx, f2, e1, n, false, name);
            scaled(ctx, f1, e2, n, false, name);
        }
        _ => {
            let kind = element.kind.as_str();
            ctx.diags.push(Diagnostic::error(
                codes::INVALID_CAUSALITY,
                element.span,
                format!(
                    "the strokes at {kind} `{}` are inconsistent with its law",
                    element.name
                ),
            ));
        }
    }
}

/// `target := modulus · source` (or `source / modulus`).
fn scaled(
    ctx: &mut Ctx<'_>,
    target: u32,
    source: u32,
    modulus: NodeId,
    multiply: bool,
    origin: Origin,
) {
    let s = ctx.var(source);
    let value = if multiply {
        ctx.dag.mul(modulus, s)
    } else {
        ctx.dag.div(s, modulus)
    };
    ctx.define(target, Def::Explicit(value), origin);
}

fn missing_law(ctx: &mut Ctx<'_>, element: &Element, needed: Var) {
    let var = match needed {
        Var::E => "e",
        Var::F => "f",
        Var::P => "p",
        Var::Q => "q",
    };
    ctx.diags.push(
        Diagnostic::error(
            codes::MISSING_LAW,
            element.span,
            format!(
                "`{}` has no law giving its {var}, which its causality needs",
                element.name
            ),
        )
        .with_hint(format!("add a law `{var} = …`")),
    );
}
