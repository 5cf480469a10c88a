//! A simple reference evaluator of an [`ode::System`]: slow and obvious, for tests
//! and as the specification the interpreter and generated code must agree with.

use crate::equations::fold;
use crate::ode::{Node, NodeId, Step, System, UnOp};

/// Everything one right-hand-side call computes at (t, x).
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    pub vars: Vec<f64>,
    pub derivatives: Vec<f64>,
    pub outputs: Vec<f64>,
    /// `g = lhs - rhs` of every relation.
    pub guards: Vec<f64>,
}

/// Newton iterations allowed per block before giving up (the values are then NaN).
const NEWTON_ITERATIONS: usize = 60;

/// Evaluate the system at time `t`, states `x`, parameter values `params` (see
/// [`param_values`]) and modes `modes` (1.0 or 0.0 per relation, then the value of
/// each held `floor`/`ceil`, as [`initial_modes`] gives them).
pub fn evaluate(sys: &System, t: f64, x: &[f64], params: &[f64], modes: &[f64]) -> Evaluation {
    let mut ev = Evaluator {
        sys,
        t,
        x,
        params,
        modes,
        vars: vec![f64::NAN; sys.vars.len()],
        cache: vec![None; sys.nodes.len()],
    };
    for step in &sys.steps {
        match step {
            Step::Assign { var, value } => {
                let v = ev.eval(*value);
                ev.vars[*var as usize] = v;
            }
            Step::Newton {
                vars,
                residuals,
                jacobian,
            } => ev.newton(vars, residuals, jacobian),
        }
    }
    let derivatives = sys.derivatives.iter().map(|&d| ev.eval(d)).collect();
    let outputs = sys.outputs.iter().map(|o| ev.eval(o.value)).collect();
    let guards = sys
        .relations
        .iter()
        .map(|r| ev.eval(r.lhs) - ev.eval(r.rhs))
        .collect();
    Evaluation {
        vars: ev.vars,
        derivatives,
        outputs,
        guards,
    }
}

/// Parameter values in order: `overrides` replace overridable params by name, and
/// derived params are computed from them.
pub fn param_values(sys: &System, overrides: &[(String, f64)]) -> Result<Vec<f64>, String> {
    for (name, _) in overrides {
        match sys.params.iter().find(|p| &p.name == name) {
            None => return Err(format!("no parameter `{name}`")),
            Some(p) if !p.overridable => return Err(format!("parameter `{name}` cannot be set")),
            Some(_) => {}
        }
    }
    let mut values = Vec::with_capacity(sys.params.len());
    for p in &sys.params {
        let value = match overrides.iter().rev().find(|(name, _)| *name == p.name) {
            Some((_, v)) => *v,
            None => {
                let mut ev = Evaluator {
                    sys,
                    t: 0.0,
                    x: &[],
                    params: &values,
                    modes: &[],
                    vars: Vec::new(),
                    cache: vec![None; sys.nodes.len()],
                };
                ev.eval(p.value)
            }
        };
        values.push(value);
    }
    Ok(values)
}

/// The initial states from their `init` expressions.
pub fn initial_states(sys: &System, params: &[f64]) -> Vec<f64> {
    let mut ev = Evaluator {
        sys,
        t: 0.0,
        x: &[],
        params,
        modes: &[],
        vars: Vec::new(),
        cache: vec![None; sys.nodes.len()],
    };
    sys.states.iter().map(|s| ev.eval(s.init)).collect()
}

/// Modes consistent with (t, x): each relation's truth, then each held value
/// (`ode::Held::refreshed`), iterated to a fixed point because a relation may read
/// other modes.
pub fn initial_modes(sys: &System, t: f64, x: &[f64], params: &[f64]) -> Vec<f64> {
    let n = sys.relations.len();
    let mut modes = vec![0.0; n + sys.helds.len()];
    for _ in 0..=modes.len() {
        let guards = evaluate(sys, t, x, params, &modes).guards;
        let held = sys
            .helds
            .iter()
            .enumerate()
            .map(|(i, h)| h.refreshed(modes[n + i], guards[h.mid as usize]));
        let next: Vec<f64> = sys
            .relations
            .iter()
            .zip(&guards)
            .map(|(r, &g)| f64::from(r.op.holds(g)))
            .chain(held)
            .collect();
        if next == modes {
            break;
        }
        modes = next;
    }
    modes
}

struct Evaluator<'a> {
    sys: &'a System,
    t: f64,
    x: &'a [f64],
    params: &'a [f64],
    modes: &'a [f64],
    vars: Vec<f64>,
    cache: Vec<Option<f64>>,
}

impl Evaluator<'_> {
    fn eval(&mut self, id: NodeId) -> f64 {
        if let Some(v) = self.cache[id.index()] {
            return v;
        }
        let v = match self.sys.nodes[id.index()] {
            Node::Const(c) => c,
            Node::Time => self.t,
            Node::Param(i) => self.params[i as usize],
            Node::State(i) => self.x[i as usize],
            // Not cached: a Newton block changes its variables between iterations.
            Node::Var(i) => return self.vars[i as usize],
            Node::Mode(i) => self.modes[i as usize],
            Node::Held(i) => self.modes[self.sys.relations.len() + i as usize],
            Node::Unary(UnOp::Neg, a) => -self.eval(a),
            Node::Unary(UnOp::Not, a) => f64::from(self.eval(a) == 0.0),
            Node::Binary(op, a, b) => {
                let a = self.eval(a);
                let b = self.eval(b);
                fold(op, a, b)
            }
            Node::Call1(f, a) => {
                let a = self.eval(a);
                f.eval(&[a])
            }
            Node::Call2(f, a, b) => {
                let a = self.eval(a);
                let b = self.eval(b);
                f.eval(&[a, b])
            }
            Node::If(c, a, b) => {
                if self.eval(c) != 0.0 {
                    self.eval(a)
                } else {
                    self.eval(b)
                }
            }
        };
        self.cache[id.index()] = Some(v);
        v
    }

    /// Damped Newton from zero; on failure the block's variables are NaN.
    fn newton(&mut self, vars: &[u32], residuals: &[NodeId], jacobian: &[NodeId]) {
        let n = vars.len();
        let snapshot = self.cache.clone();
        let mut x = vec![0.0; n];
        let mut converged = false;
        for _ in 0..NEWTON_ITERATIONS {
            for (k, &v) in vars.iter().enumerate() {
                self.vars[v as usize] = x[k];
            }
            self.cache.clone_from(&snapshot);
            let r: Vec<f64> = residuals.iter().map(|&id| self.eval(id)).collect();
            let scale = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            if r.iter().all(|v| v.abs() <= 1e-12 * scale) {
                converged = true;
                break;
            }
            let j: Vec<f64> = jacobian.iter().map(|&id| self.eval(id)).collect();
            let a = nalgebra::DMatrix::from_row_slice(n, n, &j);
            let b = nalgebra::DVector::from_vec(r);
            let Some(step) = a.lu().solve(&b) else { break };
            for k in 0..n {
                x[k] -= step[k];
            }
        }
        for (k, &v) in vars.iter().enumerate() {
            self.vars[v as usize] = if converged { x[k] } else { f64::NAN };
        }
        self.cache = snapshot;
    }
}
