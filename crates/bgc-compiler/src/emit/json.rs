//! The equations as a JSON document (`bgc compile --emit json`).
//!
//! Schema (version 1; see docs/json-schema.md):
//! ```text
//! { "schema": "bgc-equations/1", "name": str,
//!   "parameters": [{ "name", "overridable": bool, "value": Expr }],
//!   "states": [{ "name", "element", "kind": "momentum"|"displacement"|"effort detector"|"flow detector", "init": Expr }],
//!   "variables": [{ "name" }],
//!   "equations": [ { "kind": "assign", "var": int, "name", "value": Expr }
//!                | { "kind": "newton", "vars": [int], "residuals": [Expr], "jacobian": [Expr] (row-major) } ],
//!   "derivatives": [{ "state": int, "name", "value": Expr }],
//!   "outputs": [{ "name", "value": Expr }],
//!   "events": [{ "index": int, "op": "<"|"<="|">"|">="|"=="|"!=", "lhs": Expr, "rhs": Expr, "time": Expr|null, "origin" }],
//!   "jacobian": null | { "pattern": [[row, col]], "entries": [{ "row", "col", "value": Expr }] },
//!   "experiment": { "start", "stop", "interval", "solver", "rtol", "atol", "max_step" } (null when unset;
//!                   numbers at the params' defaults),
//!   "held": [{ "index": int, "call": "floor"|"ceil", "mid": int, "above": int, "below": int }] }
//! Expr = { "text": str, "tree": Tree }
//! Tree = {"const": num} | {"time": true} | {"param": int} | {"state": int} | {"var": int} | {"mode": int} | {"held": int}
//!      | {"op": "neg"|"not", "args": [Tree]} | {"op": "+"|"-"|"*"|"/"|"^"|"<"|…|"and"|"or", "args": [Tree, Tree]}
//!      | {"call": fname, "args": [Tree…]} | {"op": "if", "args": [cond, then, else]}
//! ```
//! Trees repeat shared subexpressions (they are trees, not the DAG); a non-finite
//! constant is written as the string "inf", "-inf" or "nan".

use serde_json::{Value, json};

use super::expr::{expression, op_text};
use super::text::{cmp_text, kind};
use crate::ode::{Node, NodeId, Step, System, UnOp};

/// The equations of `sys` as JSON.
pub fn json(sys: &System) -> Value {
    // The settings at the params' defaults (a `--param` run evaluates its own).
    let e = crate::settings::settings(sys, &[]).expect("no overrides to refuse");
    json!({
        "schema": "bgc-equations/1",
        "name": sys.name,
        "parameters": sys.params.iter().map(|p| json!({
            "name": p.name, "overridable": p.overridable, "value": expr(sys, p.value),
        })).collect::<Vec<_>>(),
        "states": sys.states.iter().map(|s| json!({
            "name": s.name, "element": s.element, "kind": kind(s.kind), "init": expr(sys, s.init),
        })).collect::<Vec<_>>(),
        "variables": sys.vars.iter().map(|v| json!({ "name": v.name })).collect::<Vec<_>>(),
        "equations": sys.steps.iter().map(|step| match step {
            Step::Assign { var, value } => json!({
                "kind": "assign", "var": var, "name": sys.vars[*var as usize].name, "value": expr(sys, *value),
            }),
            Step::Newton { vars, residuals, jacobian } => json!({
                "kind": "newton", "vars": vars,
                "residuals": residuals.iter().map(|&r| expr(sys, r)).collect::<Vec<_>>(),
                "jacobian": jacobian.iter().map(|&j| expr(sys, j)).collect::<Vec<_>>(),
            }),
        }).collect::<Vec<_>>(),
        "derivatives": sys.derivatives.iter().enumerate().map(|(i, &d)| json!({
            "state": i, "name": sys.states[i].name, "value": expr(sys, d),
        })).collect::<Vec<_>>(),
        "outputs": sys.outputs.iter().map(|o| json!({ "name": o.name, "value": expr(sys, o.value) })).collect::<Vec<_>>(),
        "events": sys.relations.iter().enumerate().map(|(i, r)| json!({
            "index": i, "op": cmp_text(r.op), "lhs": expr(sys, r.lhs), "rhs": expr(sys, r.rhs),
            "time": r.time.map(|t| expr(sys, t)), "origin": r.origin,
        })).collect::<Vec<_>>(),
        "jacobian": sys.jacobian.as_ref().map(|entries| json!({
            "pattern": entries.iter().map(|e| json!([e.row, e.col])).collect::<Vec<_>>(),
            "entries": entries.iter().map(|e| json!({ "row": e.row, "col": e.col, "value": expr(sys, e.value) })).collect::<Vec<_>>(),
        })),
        "experiment": {
            "start": e.start, "stop": e.stop, "interval": e.interval, "solver": e.solver,
            "rtol": e.rtol, "atol": e.atol, "max_step": e.max_step,
        },
        "held": sys.helds.iter().enumerate().map(|(i, h)| json!({
            "index": i, "call": h.func.name(), "mid": h.mid, "above": h.above, "below": h.below,
        })).collect::<Vec<_>>(),
    })
}

fn expr(sys: &System, id: NodeId) -> Value {
    json!({ "text": expression(sys, id), "tree": tree(sys, id) })
}

fn tree(sys: &System, id: NodeId) -> Value {
    match sys.nodes[id.index()] {
        Node::Const(c) if c.is_finite() => json!({ "const": c }),
        Node::Const(c) => json!({ "const": format!("{c}").to_lowercase() }),
        Node::Time => json!({ "time": true }),
        Node::Param(i) => json!({ "param": i }),
        Node::State(i) => json!({ "state": i }),
        Node::Var(i) => json!({ "var": i }),
        Node::Mode(i) => json!({ "mode": i }),
        Node::Held(i) => json!({ "held": i }),
        Node::Unary(op, a) => {
            json!({ "op": if op == UnOp::Neg { "neg" } else { "not" }, "args": [tree(sys, a)] })
        }
        Node::Binary(op, a, b) => {
            json!({ "op": op_text(op), "args": [tree(sys, a), tree(sys, b)] })
        }
        Node::Call1(f, a) => json!({ "call": f.name(), "args": [tree(sys, a)] }),
        Node::Call2(f, a, b) => json!({ "call": f.name(), "args": [tree(sys, a), tree(sys, b)] }),
        Node::If(c, a, b) => {
            json!({ "op": "if", "args": [tree(sys, c), tree(sys, a), tree(sys, b)] })
        }
    }
}
