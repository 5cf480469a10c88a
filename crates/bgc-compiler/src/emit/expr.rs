//! Infix text of DAG expressions with physical names, parenthesized by precedence.

use crate::ode::{BinOp, Node, NodeId, System, UnOp};

/// The expression `id` as text: params, states and variables by name, modes as
/// `ev<i>` (see the events list).
pub fn expression(sys: &System, id: NodeId) -> String {
    let mut out = String::new();
    write(sys, id, 0, &mut out);
    out
}

fn precedence(op: BinOp) -> u8 {
    match op {
        BinOp::Or => 1,
        BinOp::And => 2,
        BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne => 3,
        BinOp::Add | BinOp::Sub => 4,
        BinOp::Mul | BinOp::Div => 5,
        BinOp::Pow => 7,
    }
}

pub fn op_text(op: BinOp) -> &'static str {
    match op {
        BinOp::Add => "+",
        BinOp::Sub => "-",
        BinOp::Mul => "*",
        BinOp::Div => "/",
        BinOp::Pow => "^",
        BinOp::Lt => "<",
        BinOp::Le => "<=",
        BinOp::Gt => ">",
        BinOp::Ge => ">=",
        BinOp::Eq => "==",
        BinOp::Ne => "!=",
        BinOp::And => "and",
        BinOp::Or => "or",
    }
}

/// Write `id` where the surrounding operator binds with strength `context`.
fn write(sys: &System, id: NodeId, context: u8, out: &mut String) {
    let open = |out: &mut String, own: u8| {
        if own < context {
            out.push('(');
        }
    };
    let close = |out: &mut String, own: u8| {
        if own < context {
            out.push(')');
        }
    };
    match sys.nodes[id.index()] {
        Node::Const(c) => {
            let text = format!("{c}");
            let own = if c < 0.0 { 6 } else { 8 };
            open(out, own);
            out.push_str(&text);
            close(out, own);
        }
        Node::Time => out.push('t'),
        Node::Param(i) => out.push_str(&sys.params[i as usize].name),
        Node::State(i) => out.push_str(&sys.states[i as usize].name),
        Node::Var(i) => out.push_str(&sys.vars[i as usize].name),
        Node::Mode(i) => out.push_str(&format!("ev{i}")),
        Node::Held(i) => out.push_str(&format!("held{i}")),
        Node::Unary(op, a) => {
            open(out, 6);
            out.push_str(if op == UnOp::Neg { "-" } else { "not " });
            write(sys, a, 7, out);
            close(out, 6);
        }
        Node::Binary(op, a, b) => {
            let own = precedence(op);
            open(out, own);
            // Left-associative except `^`: the side that would regroup needs a tighter context.
            let (left, right) = if op == BinOp::Pow {
                (own + 1, own)
            } else {
                (own, own + 1)
            };
            write(sys, a, left, out);
            out.push_str(&format!(" {} ", op_text(op)));
            write(sys, b, right, out);
            close(out, own);
        }
        Node::Call1(f, a) => {
            out.push_str(f.name());
            out.push('(');
            write(sys, a, 0, out);
            out.push(')');
        }
        Node::Call2(f, a, b) => {
            out.push_str(f.name());
            out.push('(');
            write(sys, a, 0, out);
            out.push_str(", ");
            write(sys, b, 0, out);
            out.push(')');
        }
        Node::If(c, a, b) => {
            open(out, 0);
            out.push_str("if ");
            write(sys, c, 0, out);
            out.push_str(" then ");
            write(sys, a, 0, out);
            out.push_str(" else ");
            write(sys, b, 0, out);
            close(out, 0);
        }
    }
}
