//! Exact first derivatives of an [`ode::System`] by forward-mode dual numbers: every
//! node carries its value and its derivative along one direction (a state, or an
//! input parameter), so `bgc freq`'s B, C and D are exact to round-off instead of the
//! six digits central differences give.
//!
//! Algebraic loops are differentiated by the implicit function theorem: with the loop
//! solved (`R(v) = 0`), `dv = −(∂R/∂v)⁻¹ ∂R/∂ε`, using the block's symbolic Jacobian.

use bgc_compiler::ode::{BinOp, Func, Node, NodeId, Step, System, UnOp};
use bgc_compiler::{equations::fold, ode_eval};
use nalgebra::{DMatrix, DVector};

/// A value and its derivative along the chosen direction.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dual {
    v: f64,
    d: f64,
}

impl Dual {
    fn constant(v: f64) -> Dual {
        Dual { v, d: 0.0 }
    }
}

/// Where the system is evaluated: time, states, parameter values and modes.
pub struct At<'a> {
    pub t: f64,
    pub x: &'a [f64],
    pub params: &'a [f64],
    pub modes: &'a [f64],
}

/// The direction of differentiation: a seed per state and per parameter. A
/// parameter's seed is its own derivative; parameters computed from seeded ones
/// follow through their expressions unless `fixed` (overridden on the command line).
pub struct Direction<'a> {
    pub states: &'a [f64],
    pub params: &'a [f64],
    pub fixed: &'a [bool],
}

/// The derivatives of the state derivatives and of the outputs along a direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Tangent {
    pub derivatives: Vec<f64>,
    pub outputs: Vec<f64>,
}

/// Differentiate every derivative and output of `sys` at `at` along `dir`.
pub fn tangent(sys: &System, at: &At<'_>, dir: &Direction<'_>) -> Tangent {
    let params = param_duals(sys, at.params, dir);
    let x: Vec<Dual> =
        at.x.iter()
            .zip(dir.states)
            .map(|(&v, &d)| Dual { v, d })
            .collect();
    // The loops' solutions come from the reference evaluator; only their derivatives
    // are computed here.
    let solved = ode_eval::evaluate(sys, at.t, at.x, at.params, at.modes).vars;
    let mut ev = Evaluator {
        sys,
        t: at.t,
        x: &x,
        params: &params,
        modes: at.modes,
        vars: vec![Dual::constant(f64::NAN); sys.vars.len()],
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
            } => ev.newton_tangent(vars, residuals, jacobian, &solved),
        }
    }
    Tangent {
        derivatives: sys.derivatives.iter().map(|&d| ev.eval(d).d).collect(),
        outputs: sys.outputs.iter().map(|o| ev.eval(o.value).d).collect(),
    }
}

fn param_duals(sys: &System, values: &[f64], dir: &Direction<'_>) -> Vec<Dual> {
    let mut duals: Vec<Dual> = Vec::with_capacity(sys.params.len());
    for (i, p) in sys.params.iter().enumerate() {
        let seed = dir.params[i];
        let d = if seed != 0.0 || dir.fixed[i] {
            seed
        } else {
            let mut ev = Evaluator {
                sys,
                t: 0.0,
                x: &[],
                params: &duals,
                modes: &[],
                vars: Vec::new(),
                cache: vec![None; sys.nodes.len()],
            };
            ev.eval(p.value).d
        };
        duals.push(Dual { v: values[i], d });
    }
    duals
}

struct Evaluator<'a> {
    sys: &'a System,
    t: f64,
    x: &'a [Dual],
    params: &'a [Dual],
    modes: &'a [f64],
    vars: Vec<Dual>,
    cache: Vec<Option<Dual>>,
}

impl Evaluator<'_> {
    fn eval(&mut self, id: NodeId) -> Dual {
        if let Some(v) = self.cache[id.index()] {
            return v;
        }
        let v = match self.sys.nodes[id.index()] {
            Node::Const(c) => Dual::constant(c),
            Node::Time => Dual::constant(self.t),
            Node::Param(i) => self.params[i as usize],
            Node::State(i) => self.x[i as usize],
            // Not cached: a loop's variables are set twice (see `newton_tangent`).
            Node::Var(i) => return self.vars[i as usize],
            Node::Mode(i) => Dual::constant(self.modes[i as usize]),
            // Held at the operating point: a step function has no slope there.
            Node::Held(i) => Dual::constant(self.modes[self.sys.relations.len() + i as usize]),
            Node::Unary(UnOp::Neg, a) => {
                let a = self.eval(a);
                Dual { v: -a.v, d: -a.d }
            }
            Node::Unary(UnOp::Not, a) => Dual::constant(f64::from(self.eval(a).v == 0.0)),
            Node::Binary(op, a, b) => {
                let a = self.eval(a);
                let b = self.eval(b);
                binary(op, a, b)
            }
            Node::Call1(f, a) => {
                let a = self.eval(a);
                call(f, a, Dual::constant(0.0))
            }
            Node::Call2(f, a, b) => {
                let a = self.eval(a);
                let b = self.eval(b);
                call(f, a, b)
            }
            Node::If(c, a, b) => {
                if self.eval(c).v != 0.0 {
                    self.eval(a)
                } else {
                    self.eval(b)
                }
            }
        };
        self.cache[id.index()] = Some(v);
        v
    }

    /// `dv = −J⁻¹ ∂R/∂ε` at the solution `solved`; NaN when J is singular there.
    fn newton_tangent(
        &mut self,
        vars: &[u32],
        residuals: &[NodeId],
        jacobian: &[NodeId],
        solved: &[f64],
    ) {
        let n = vars.len();
        for &v in vars {
            self.vars[v as usize] = Dual::constant(solved[v as usize]);
        }
        let r = DVector::from_iterator(n, residuals.iter().map(|&id| self.eval(id).d));
        let j = DMatrix::from_row_iterator(n, n, jacobian.iter().map(|&id| self.eval(id).v));
        // Nodes read through the loop's variables were cached with a zero derivative.
        self.cache.fill(None);
        let dv = j
            .lu()
            .solve(&r)
            .unwrap_or_else(|| DVector::from_element(n, f64::NAN));
        for (k, &v) in vars.iter().enumerate() {
            self.vars[v as usize] = Dual {
                v: solved[v as usize],
                d: -dv[k],
            };
        }
    }
}

fn binary(op: BinOp, a: Dual, b: Dual) -> Dual {
    let v = fold(op, a.v, b.v);
    let d = match op {
        BinOp::Add => a.d + b.d,
        BinOp::Sub => a.d - b.d,
        BinOp::Mul => a.d * b.v + a.v * b.d,
        BinOp::Div => (a.d - v * b.d) / b.v,
        BinOp::Pow => {
            // d(a^b) = b a^(b−1) da + a^b ln(a) db; each term only when its seed is
            // nonzero, so 0^2 or (−1)^3 do not produce NaN from ln.
            let base = if a.d == 0.0 {
                0.0
            } else {
                b.v * a.v.powf(b.v - 1.0) * a.d
            };
            let exponent = if b.d == 0.0 { 0.0 } else { v * a.v.ln() * b.d };
            base + exponent
        }
        // Comparisons and logic are piecewise constant.
        _ => 0.0,
    };
    Dual { v, d }
}

fn call(f: Func, a: Dual, b: Dual) -> Dual {
    let x = a.v;
    let v = if f.arity() == 1 {
        f.eval(&[x])
    } else {
        f.eval(&[x, b.v])
    };
    let slope = |s: f64| s * a.d;
    let d = match f {
        Func::Sin => slope(x.cos()),
        Func::Cos => slope(-x.sin()),
        Func::Tan => slope(1.0 + v * v),
        Func::Asin => slope(1.0 / (1.0 - x * x).sqrt()),
        Func::Acos => slope(-1.0 / (1.0 - x * x).sqrt()),
        Func::Atan => slope(1.0 / (1.0 + x * x)),
        // atan2(y = a, x = b).
        Func::Atan2 => (b.v * a.d - x * b.d) / (x * x + b.v * b.v),
        Func::Sinh => slope(x.cosh()),
        Func::Cosh => slope(x.sinh()),
        Func::Tanh => slope(1.0 - v * v),
        Func::Exp => slope(v),
        Func::Log => slope(1.0 / x),
        Func::Log10 => slope(1.0 / (x * std::f64::consts::LN_10)),
        Func::Sqrt => slope(0.5 / v),
        Func::Abs => slope(x.signum()),
        Func::Sign | Func::Floor | Func::Ceil => 0.0,
        // The branch that gives the value; at a tie the first argument's.
        Func::Min => {
            if x <= b.v {
                a.d
            } else {
                b.d
            }
        }
        Func::Max => {
            if x >= b.v {
                a.d
            } else {
                b.d
            }
        }
        Func::Hypot => (x * a.d + b.v * b.d) / v,
    };
    Dual { v, d }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference of `f` at `x`, step 1e-6: about 1e-9 relative accuracy for
    /// these smooth functions, an independent check of the hand-written derivatives.
    fn central(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-6;
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn every_function_derivative_matches_central_differences() {
        // Points inside every domain (asin/acos need |x| < 1, log x > 0) and away
        // from kinks (abs, min, max at 0.3 vs 0.7).
        let (x, y) = (0.3, 0.7);
        for f in Func::ALL {
            for (da, db) in [(1.0, 0.0), (0.0, 1.0)] {
                if f.arity() == 1 && db != 0.0 {
                    continue;
                }
                let dual = call(f, Dual { v: x, d: da }, Dual { v: y, d: db }).d;
                let eval = |s: f64| {
                    let (a, b) = (x + s * da, y + s * db);
                    if f.arity() == 1 {
                        f.eval(&[a])
                    } else {
                        f.eval(&[a, b])
                    }
                };
                let numeric = central(eval, 0.0);
                assert!(
                    (dual - numeric).abs() < 1e-7 * numeric.abs().max(1.0),
                    "{f:?} along ({da}, {db}): {dual} vs {numeric}"
                );
            }
        }
    }

    #[test]
    fn arithmetic_and_power_derivatives() {
        let (a, b) = (Dual { v: 1.5, d: 1.0 }, Dual { v: 2.5, d: 0.0 });
        // d(a·b) = b, d(a/b) = 1/b, d(a^b) = b a^(b−1), all with da = 1.
        assert_eq!(binary(BinOp::Mul, a, b).d, 2.5);
        assert_eq!(binary(BinOp::Div, a, b).d, 1.0 / 2.5);
        let pow = binary(BinOp::Pow, a, b).d;
        assert!((pow - 2.5 * 1.5_f64.powf(1.5)).abs() < 1e-14);
        // d(b^a)/da = b^a ln b; a constant base 0 to a constant power has slope 0.
        let exp = binary(BinOp::Pow, b, a).d;
        assert!((exp - 2.5_f64.powf(1.5) * 2.5_f64.ln()).abs() < 1e-13);
        let zero = Dual::constant(0.0);
        assert_eq!(binary(BinOp::Pow, zero, Dual::constant(2.0)).d, 0.0);
        assert_eq!(binary(BinOp::Lt, a, b), Dual::constant(1.0));
    }
}
