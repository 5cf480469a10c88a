//! The readable equations printout: parameters, states, algebraic equations in causal
//! order, derivatives, outputs and events, each line traced to where it came from.

use std::fmt::Write;

use super::expr::expression;
use crate::ode::{CmpOp, StateKind, Step, System};

/// The equations of `sys` as text (stable: golden files compare it).
pub fn text(sys: &System) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "model {}", sys.name);
    if !sys.params.is_empty() {
        out.push_str("\nparameters:\n");
        for p in &sys.params {
            let flag = if p.overridable { "" } else { "  // derived" };
            let _ = writeln!(out, "  {} = {}{flag}", p.name, expression(sys, p.value));
        }
    }
    if !sys.states.is_empty() {
        out.push_str("\nstates:\n");
        for s in &sys.states {
            let _ = writeln!(
                out,
                "  {}(0) = {}  // {} ({})",
                s.name,
                expression(sys, s.init),
                s.element,
                kind(s.kind)
            );
        }
    }
    if !sys.steps.is_empty() {
        out.push_str("\nalgebraic equations:\n");
        for step in &sys.steps {
            match step {
                Step::Assign { var, value } => {
                    let name = &sys.vars[*var as usize].name;
                    let _ = writeln!(
                        out,
                        "  {name} = {}  // {}",
                        expression(sys, *value),
                        origin(name)
                    );
                }
                Step::Newton {
                    vars, residuals, ..
                } => {
                    let names: Vec<&str> = vars
                        .iter()
                        .map(|&v| sys.vars[v as usize].name.as_str())
                        .collect();
                    let _ = writeln!(out, "  solve for {} (Newton):", names.join(", "));
                    for r in residuals {
                        let _ = writeln!(out, "    0 = {}", expression(sys, *r));
                    }
                }
            }
        }
    }
    if !sys.derivatives.is_empty() {
        out.push_str("\nderivatives:\n");
        for (s, &d) in sys.states.iter().zip(&sys.derivatives) {
            let _ = writeln!(
                out,
                "  d({})/dt = {}  // {}",
                s.name,
                expression(sys, d),
                s.element
            );
        }
    }
    if !sys.outputs.is_empty() {
        out.push_str("\noutputs:\n");
        for o in &sys.outputs {
            let _ = writeln!(out, "  {} = {}", o.name, expression(sys, o.value));
        }
    }
    if !sys.relations.is_empty() {
        out.push_str("\nevents:\n");
        for (i, r) in sys.relations.iter().enumerate() {
            let timing = if r.time.is_some() {
                "time event"
            } else {
                "zero crossing"
            };
            let _ = writeln!(
                out,
                "  ev{i}: {} {} {}  // {timing}, from {}",
                expression(sys, r.lhs),
                cmp_text(r.op),
                expression(sys, r.rhs),
                r.origin
            );
        }
    }
    if !sys.helds.is_empty() {
        out.push_str("\nheld between events:\n");
        for (i, h) in sys.helds.iter().enumerate() {
            let r = &sys.relations[h.mid as usize];
            let _ = writeln!(
                out,
                "  held{i}: {} rounded at the last event, for its {}  // steps at ev{}, ev{} and ev{}",
                expression(sys, r.lhs),
                h.func.name(),
                h.mid,
                h.above,
                h.below
            );
        }
    }
    match &sys.jacobian {
        Some(entries) => {
            let _ = writeln!(out, "\njacobian: {} structural non-zeros", entries.len());
        }
        None => out.push_str("\njacobian: numerical\n"),
    }
    out
}

pub fn cmp_text(op: CmpOp) -> &'static str {
    match op {
        CmpOp::Lt => "<",
        CmpOp::Le => "<=",
        CmpOp::Gt => ">",
        CmpOp::Ge => ">=",
        CmpOp::Eq => "==",
        CmpOp::Ne => "!=",
    }
}

pub fn kind(kind: StateKind) -> &'static str {
    match kind {
        StateKind::Momentum => "momentum",
        StateKind::Displacement => "displacement",
        StateKind::DetectorEffort => "effort detector",
        StateKind::DetectorFlow => "flow detector",
    }
}

/// The element or signal a variable comes from, read off its name
/// (`front.damper.e` → `front.damper`; signals are their own origin).
fn origin(name: &str) -> String {
    match name.rsplit_once('.') {
        Some((element, "e" | "f")) => format!("from {element}"),
        Some((element, "p" | "q")) => format!("state of {element}"),
        _ => format!("signal {name}"),
    }
}
