//! What a resistor's laws say about the causality it prefers.

use crate::graph::{BinOp, Element, Expr, UnOp, Var};

/// The law forms an R (or MR) was given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct ResistorLaws {
    /// It has a law `e = φ(f)` (it can impose effort).
    pub effort_form: bool,
    /// It has a law `f = ψ(e)` (it can impose flow).
    pub flow_form: bool,
    /// Its only law is linear in its own variable (`e = r·f`), so the other form is a
    /// division away and either causality is equally good.
    pub linear: bool,
}

impl ResistorLaws {
    /// A single nonlinear law form: honour it when the graph allows, since the other
    /// causality would need a symbolic or numerical inversion.
    pub fn is_preferred(self) -> bool {
        self.effort_form != self.flow_form && !self.linear
    }

    /// An `f = ψ(e)`-only resistor wants to receive effort; every other one (including
    /// the linear `e = r·f` the front end makes of `R (r = …)`) imposes it.
    pub fn prefers_imposing_effort(self) -> bool {
        self.effort_form || !self.flow_form
    }

    /// True when the causality is the opposite of the only law form given.
    pub fn is_against(self, imposes_effort: bool) -> bool {
        self.effort_form != self.flow_form && imposes_effort != self.effort_form
    }
}

pub(super) fn resistor_laws(element: &Element) -> ResistorLaws {
    let effort_form = element.laws.iter().any(|law| law.lhs == Var::E);
    let flow_form = element.laws.iter().any(|law| law.lhs == Var::F);
    let linear = matches!(&*element.laws, [law] if is_linear(&law.rhs));
    ResistorLaws {
        effort_form,
        flow_form,
        linear,
    }
}

/// `k·x`, `x·k`, `x/k`, `-x` or `x`, where `x` is the element's own effort or flow
/// and `k` reads no bond variable or state.
fn is_linear(rhs: &Expr) -> bool {
    match rhs {
        Expr::Effort(_) | Expr::Flow(_) => true,
        Expr::Unary(UnOp::Neg, inner) => is_linear(inner),
        Expr::Binary(BinOp::Mul, a, b) => {
            (is_linear(a) && is_coefficient(b)) || (is_coefficient(a) && is_linear(b))
        }
        Expr::Binary(BinOp::Div, a, b) => is_linear(a) && is_coefficient(b),
        _ => false,
    }
}

/// An expression free of bond variables and states.
fn is_coefficient(expr: &Expr) -> bool {
    match expr {
        Expr::Const(_) | Expr::Time | Expr::Param(_) | Expr::Signal(_) => true,
        Expr::Effort(_) | Expr::Flow(_) | Expr::State(_) => false,
        Expr::Unary(_, a) | Expr::NoEvent(a) => is_coefficient(a),
        Expr::Binary(_, a, b) => is_coefficient(a) && is_coefficient(b),
        Expr::Call(_, args) => args.iter().all(is_coefficient),
        Expr::If(c, a, b) => is_coefficient(c) && is_coefficient(a) && is_coefficient(b),
    }
}
