//! The experiment's settings for one run (LANGUAGE.md §2, §7): `--param` overrides
//! are applied first, params defined from other params are computed from them, and
//! then each setting (`stop = T`, `interval = T/100`) is evaluated from those values.
//!
//! Settings are a handful of small expressions, and params are evaluated once each in
//! order, so this is linear in the nodes the params and settings read, whatever the
//! model's size (a sweep evaluates it once per grid point).

use std::collections::HashMap;

use crate::equations::fold;
use crate::interp::{ParamError, resolve_overrides};
use crate::ode::{Node, NodeId, Settings, System, UnOp};

/// The settings with `overrides` (by param name) applied; an unknown or computed param
/// is refused as `interp::Program::new` refuses it.
pub fn settings(sys: &System, overrides: &[(String, f64)]) -> Result<Settings, ParamError> {
    Ok(settings_at(sys, &param_values(sys, overrides)?))
}

/// Every param's value in order, overrides applied and derived params computed.
pub fn param_values(sys: &System, overrides: &[(String, f64)]) -> Result<Vec<f64>, ParamError> {
    let overridden = resolve_overrides(sys, overrides)?;
    let mut consts = Constants::new(sys);
    for (param, value) in sys.params.iter().zip(overridden) {
        let v = value.unwrap_or_else(|| consts.value(param.value));
        consts.params.push(v);
    }
    Ok(consts.params)
}

/// The settings for param values `params` (one per `sys.params`, in order).
pub fn settings_at(sys: &System, params: &[f64]) -> Settings {
    let mut consts = Constants::new(sys);
    consts.params.extend_from_slice(params);
    let e = &sys.experiment;
    let mut value = |node: Option<NodeId>| node.map(|n| consts.value(n));
    Settings {
        start: value(e.start),
        stop: value(e.stop),
        interval: value(e.interval),
        rtol: value(e.rtol),
        atol: value(e.atol),
        max_step: value(e.max_step),
        solver: e.solver.clone(),
    }
}

/// Values of nodes that read only constants and the params known so far, each
/// computed once.
struct Constants<'a> {
    nodes: &'a [Node],
    params: Vec<f64>,
    memo: HashMap<NodeId, f64>,
}

impl<'a> Constants<'a> {
    fn new(sys: &'a System) -> Constants<'a> {
        Constants {
            nodes: &sys.nodes,
            params: Vec::with_capacity(sys.params.len()),
            memo: HashMap::new(),
        }
    }

    /// The value of `root`, by an explicit stack (a long sum of params would overflow
    /// a recursive walk). A node reading time, a state, a variable or a mode has no
    /// value here: the frontend reports such settings and params, so it is NaN.
    fn value(&mut self, root: NodeId) -> f64 {
        let mut stack = vec![(root, false)];
        while let Some((id, ready)) = stack.pop() {
            if self.memo.contains_key(&id) {
                continue;
            }
            let node = self.nodes[id.index()];
            let kids = children(node);
            if !ready {
                stack.push((id, true));
                stack.extend(kids.iter().flatten().map(|&k| (k, false)));
                continue;
            }
            let arg = |k: usize| kids[k].map_or(f64::NAN, |c| self.memo[&c]);
            let v = match node {
                Node::Const(c) => c,
                Node::Param(i) => self.params.get(i as usize).copied().unwrap_or(f64::NAN),
                Node::Time | Node::State(_) | Node::Var(_) | Node::Mode(_) | Node::Held(_) => {
                    f64::NAN
                }
                Node::Unary(UnOp::Neg, _) => -arg(0),
                Node::Unary(UnOp::Not, _) => f64::from(arg(0) == 0.0),
                Node::Binary(op, _, _) => fold(op, arg(0), arg(1)),
                Node::Call1(f, _) => f.eval(&[arg(0)]),
                Node::Call2(f, _, _) => f.eval(&[arg(0), arg(1)]),
                Node::If(..) if arg(0) != 0.0 => arg(1),
                Node::If(..) => arg(2),
            };
            self.memo.insert(id, v);
        }
        self.memo[&root]
    }
}

fn children(node: Node) -> [Option<NodeId>; 3] {
    match node {
        Node::Unary(_, a) | Node::Call1(_, a) => [Some(a), None, None],
        Node::Binary(_, a, b) | Node::Call2(_, a, b) => [Some(a), Some(b), None],
        Node::If(c, a, b) => [Some(c), Some(a), Some(b)],
        _ => [None; 3],
    }
}
