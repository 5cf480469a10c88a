//! Parameter values and initial states: expressions of constants and params only,
//! lowered straight into the result's DAG.

use bgc_parser::{Diagnostic, Span};

use super::codes;
use super::dag::Dag;
use crate::graph::Expr;
use crate::ode::{Node, NodeId};

/// Lower a constant expression; a read of time, a state or a bond variable is
/// reported (a parameter or initial value must be known before the run starts).
/// `what` names the value in that message (made only when there is one).
pub fn lower_constant(
    dag: &mut Dag,
    expr: &Expr,
    what: &dyn Fn() -> String,
    span: Span,
    diags: &mut Vec<Diagnostic>,
) -> NodeId {
    match expr {
        Expr::Const(c) => dag.num(*c),
        Expr::Param(p) => dag.intern(Node::Param(p.0)),
        Expr::Unary(op, a) => {
            let a = lower_constant(dag, a, what, span, diags);
            dag.unary(*op, a)
        }
        Expr::Binary(op, a, b) => {
            let a = lower_constant(dag, a, what, span, diags);
            let b = lower_constant(dag, b, what, span, diags);
            dag.binary(*op, a, b)
        }
        Expr::Call(f, args) => {
            let args: Vec<NodeId> = args
                .iter()
                .map(|a| lower_constant(dag, a, what, span, diags))
                .collect();
            match args.as_slice() {
                [a] => dag.call1(*f, *a),
                [a, b] => dag.call2(*f, *a, *b),
                _ => panic!(
                    "call of {} with {} arguments reached equations",
                    f.name(),
                    args.len()
                ),
            }
        }
        Expr::If(c, a, b) => {
            let c = lower_constant(dag, c, what, span, diags);
            let a = lower_constant(dag, a, what, span, diags);
            let b = lower_constant(dag, b, what, span, diags);
            dag.if_(c, a, b)
        }
        Expr::NoEvent(inner) => lower_constant(dag, inner, what, span, diags),
        Expr::Time | Expr::Signal(_) | Expr::Effort(_) | Expr::Flow(_) | Expr::State(_) => {
            diags.push(
                Diagnostic::error(
                    codes::UNDEFINED_QUANTITY,
                    span,
                    format!("{} must be a constant expression", what()),
                )
                .with_hint("use only numbers, params and functions of them"),
            );
            dag.zero()
        }
    }
}
