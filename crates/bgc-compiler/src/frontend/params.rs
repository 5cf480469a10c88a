//! Parameters after lowering: put them in dependency order (a cycle is an error that
//! names it), renumber every `Expr::Param` to match, and evaluate constants.

use bgc_parser::Diagnostic;

use super::codes;
use crate::graph::{BinOp, BondGraph, Expr, ParamId, UnOp};

/// Visit every parameter id an expression reads.
fn for_each_param(expr: &Expr, visit: &mut impl FnMut(ParamId)) {
    match expr {
        Expr::Param(id) => visit(*id),
        _ => expr.for_each_child(|child| for_each_param(child, visit)),
    }
}

fn remap(expr: &mut Expr, new_id: &[ParamId]) {
    match expr {
        Expr::Param(id) => *id = new_id[id.index()],
        _ => expr.for_each_child_mut(|child| remap(child, new_id)),
    }
}

/// Reorder `graph.params` so each reads only earlier ones (declaration order is kept
/// where the dependencies allow). On a cycle, reports it and leaves the order alone.
pub fn order_params(graph: &mut BondGraph, diags: &mut Vec<Diagnostic>) {
    let n = graph.params.len();
    let deps: Vec<Vec<ParamId>> = graph
        .params
        .iter()
        .map(|p| {
            let mut out = Vec::new();
            for_each_param(&p.value, &mut |id| out.push(id));
            out
        })
        .collect();
    // Iterative depth-first post-order; state 1 = on the stack, 2 = done.
    let mut state = vec![0u8; n];
    let mut order: Vec<usize> = Vec::with_capacity(n);
    let mut cyclic = false;
    for root in 0..n {
        if state[root] != 0 {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
        state[root] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some(dep) = deps[node].get(*next).map(|d| d.index()) {
                *next += 1;
                match state[dep] {
                    0 => {
                        state[dep] = 1;
                        stack.push((dep, 0));
                    }
                    1 => {
                        cyclic = true;
                        let start = stack.iter().position(|(p, _)| *p == dep).unwrap_or(0);
                        let mut names: Vec<&str> = stack[start..]
                            .iter()
                            .map(|(p, _)| graph.params[*p].name.as_str())
                            .collect();
                        names.push(&graph.params[dep].name);
                        let diag = Diagnostic::error(
                            codes::PARAM_CYCLE,
                            graph.params[dep].span,
                            format!("parameters are defined in a cycle: {}", names.join(" -> ")),
                        )
                        .with_hint("define one of them from numbers or other parameters");
                        diags.push(graph.in_instance(diag, [graph.params[dep].instance]));
                    }
                    _ => {}
                }
            } else {
                state[node] = 2;
                order.push(node);
                stack.pop();
            }
        }
    }
    if cyclic {
        return;
    }
    let mut new_id = vec![ParamId(0); n];
    for (position, old) in order.iter().enumerate() {
        new_id[*old] = ParamId(position as u32);
    }
    let mut old_params: Vec<Option<crate::graph::Param>> = std::mem::take(&mut graph.params)
        .into_iter()
        .map(Some)
        .collect();
    graph.params = order
        .iter()
        .map(|old| old_params[*old].take().expect("each param once"))
        .collect();
    for param in &mut graph.params {
        remap(&mut param.value, &new_id);
    }
    for element in &mut graph.elements {
        for law in &mut element.laws {
            remap(&mut law.rhs, &new_id);
        }
        for expr in element.modulus.iter_mut().chain(element.initial.iter_mut()) {
            remap(expr, &new_id);
        }
    }
    for signal in &mut graph.signals {
        remap(&mut signal.value, &new_id);
    }
}

/// The default value of every param, in order (NaN where it cannot be computed).
pub fn param_values(graph: &BondGraph) -> Vec<f64> {
    let mut values = Vec::with_capacity(graph.params.len());
    for param in &graph.params {
        let value = eval_const(&param.value, &values).unwrap_or(f64::NAN);
        values.push(value);
    }
    values
}

fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// Evaluate a constant expression; `None` if it reads anything variable.
pub fn eval_const(expr: &Expr, params: &[f64]) -> Option<f64> {
    Some(match expr {
        Expr::Const(v) => *v,
        Expr::Param(id) => *params.get(id.index())?,
        Expr::Time | Expr::Signal(_) | Expr::Effort(_) | Expr::Flow(_) | Expr::State(_) => {
            return None;
        }
        Expr::NoEvent(a) => eval_const(a, params)?,
        Expr::Unary(UnOp::Neg, a) => -eval_const(a, params)?,
        Expr::Unary(UnOp::Not, a) => truth(eval_const(a, params)? == 0.0),
        Expr::Binary(op, a, b) => {
            let (a, b) = (eval_const(a, params)?, eval_const(b, params)?);
            match op {
                BinOp::Add => a + b,
                BinOp::Sub => a - b,
                BinOp::Mul => a * b,
                BinOp::Div => a / b,
                BinOp::Pow => a.powf(b),
                BinOp::Lt => truth(a < b),
                BinOp::Le => truth(a <= b),
                BinOp::Gt => truth(a > b),
                BinOp::Ge => truth(a >= b),
                BinOp::Eq => truth(a == b),
                BinOp::Ne => truth(a != b),
                BinOp::And => truth(a != 0.0 && b != 0.0),
                BinOp::Or => truth(a != 0.0 || b != 0.0),
            }
        }
        Expr::Call(func, args) => {
            let values: Option<Vec<f64>> = args.iter().map(|a| eval_const(a, params)).collect();
            func.eval(&values?)
        }
        Expr::If(c, a, b) => {
            if eval_const(c, params)? != 0.0 {
                eval_const(a, params)?
            } else {
                eval_const(b, params)?
            }
        }
    })
}
