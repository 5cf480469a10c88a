//! Symbolic inversion of constitutive laws: given `y = g(x)`, find `x = g⁻¹(y)`.
//!
//! Two methods, tried at every level of the expression:
//! - along the single path to `x` when it occurs once (`r*f`, `f/r + e0`, `c*f^3`,
//!   `exp`, `log`, `sqrt`), undoing one operation at a time;
//! - when `x` occurs several times, matching the odd "signed power" form
//!   `K·sign(x)·|x|^a` (`k*f*abs(f)`, `k*f^2*sign(f)`, `Cd*A*sign(e)*sqrt(2*abs(e)/rho)`),
//!   whose inverse is `sign(y/K)·|y/K|^(1/a)`.
//!
//! Anything else is not inverted; the caller then solves numerically.

use super::context::negate;
use crate::graph::{BinOp, Expr, Func, UnOp};

/// Solve `y = expr` for the quantity `is_x` recognizes; `None` when no clean inverse
/// is known.
pub fn invert(expr: &Expr, is_x: &dyn Fn(&Expr) -> bool, y: Expr) -> Option<Expr> {
    if is_x(expr) {
        return Some(y);
    }
    if occurrences(expr, is_x) > 1 {
        return invert_signed_power(expr, is_x, y);
    }
    match expr {
        Expr::Unary(UnOp::Neg, a) => invert(a, is_x, negate(y)),
        Expr::Binary(op, a, b) => {
            let in_a = occurrences(a, is_x) > 0;
            let (inner, other) = if in_a { (a, b) } else { (b, a) };
            let other = (**other).clone();
            let y = match (op, in_a) {
                (BinOp::Add, _) => bin(BinOp::Sub, y, other),
                (BinOp::Sub, true) => bin(BinOp::Add, y, other),
                (BinOp::Sub, false) => bin(BinOp::Sub, other, y),
                (BinOp::Mul, _) => bin(BinOp::Div, y, other),
                (BinOp::Div, true) => bin(BinOp::Mul, y, other),
                (BinOp::Div, false) => bin(BinOp::Div, other, y),
                (BinOp::Pow, true) => root(y, &other)?,
                _ => return None,
            };
            invert(inner, is_x, y)
        }
        Expr::Call(f, args) if args.len() == 1 => {
            let y = match f {
                Func::Exp => call(Func::Log, y),
                Func::Log => call(Func::Exp, y),
                Func::Sqrt => bin(BinOp::Mul, y.clone(), y),
                Func::Tan => call(Func::Atan, y),
                Func::Atan => call(Func::Tan, y),
                _ => return None,
            };
            invert(&args[0], is_x, y)
        }
        _ => None,
    }
}

/// How many times `x` occurs in `expr`.
pub fn occurrences(expr: &Expr, is_x: &dyn Fn(&Expr) -> bool) -> usize {
    if is_x(expr) {
        return 1;
    }
    match expr {
        Expr::Unary(_, a) | Expr::NoEvent(a) => occurrences(a, is_x),
        Expr::Binary(_, a, b) => occurrences(a, is_x) + occurrences(b, is_x),
        Expr::Call(_, args) => args.iter().map(|a| occurrences(a, is_x)).sum(),
        Expr::If(c, a, b) => occurrences(c, is_x) + occurrences(a, is_x) + occurrences(b, is_x),
        _ => 0,
    }
}

/// `y = base^n` solved for `base`: the signed root for odd integer `n`, the plain root
/// for non-integer `n` (whose base must be non-negative anyway); even powers have none.
fn root(y: Expr, exponent: &Expr) -> Option<Expr> {
    let Expr::Const(n) = *exponent else {
        return None;
    };
    if n == 0.0 {
        return None;
    }
    if n.fract() == 0.0 {
        if n.rem_euclid(2.0) == 0.0 {
            return None;
        }
        return Some(signed_power(y, 1.0 / n));
    }
    Some(bin(BinOp::Pow, y, Expr::Const(1.0 / n)))
}

/// `K·sign(x)^s·|x|^a`: the factor `K` free of x, the parity `s` and the exponent `a`.
struct PowerForm {
    factor: Expr,
    odd: bool,
    exponent: f64,
}

fn invert_signed_power(expr: &Expr, is_x: &dyn Fn(&Expr) -> bool, y: Expr) -> Option<Expr> {
    let form = power_form(expr, is_x)?;
    if !form.odd || form.exponent <= 0.0 {
        return None;
    }
    let scaled = bin(BinOp::Div, y, form.factor);
    if form.exponent == 1.0 {
        return Some(scaled);
    }
    Some(signed_power(scaled, 1.0 / form.exponent))
}

fn power_form(expr: &Expr, is_x: &dyn Fn(&Expr) -> bool) -> Option<PowerForm> {
    if is_x(expr) {
        return Some(PowerForm {
            factor: Expr::Const(1.0),
            odd: true,
            exponent: 1.0,
        });
    }
    if occurrences(expr, is_x) == 0 {
        return Some(PowerForm {
            factor: expr.clone(),
            odd: false,
            exponent: 0.0,
        });
    }
    match expr {
        Expr::Unary(UnOp::Neg, a) => {
            let f = power_form(a, is_x)?;
            Some(PowerForm {
                factor: negate(f.factor),
                ..f
            })
        }
        Expr::Binary(op @ (BinOp::Mul | BinOp::Div), a, b) => {
            let fa = power_form(a, is_x)?;
            let fb = power_form(b, is_x)?;
            let exponent = if *op == BinOp::Mul {
                fa.exponent + fb.exponent
            } else {
                fa.exponent - fb.exponent
            };
            Some(PowerForm {
                factor: bin(*op, fa.factor, fb.factor),
                odd: fa.odd != fb.odd,
                exponent,
            })
        }
        Expr::Binary(BinOp::Pow, a, b) => {
            let Expr::Const(n) = **b else { return None };
            let fa = power_form(a, is_x)?;
            let integer = n.fract() == 0.0;
            if fa.odd && !integer {
                return None;
            }
            let odd = fa.odd && integer && n.rem_euclid(2.0) == 1.0;
            Some(PowerForm {
                factor: bin(BinOp::Pow, fa.factor, Expr::Const(n)),
                odd,
                exponent: fa.exponent * n,
            })
        }
        Expr::Call(Func::Abs, args) => {
            let f = power_form(&args[0], is_x)?;
            Some(PowerForm {
                factor: call(Func::Abs, f.factor),
                odd: false,
                exponent: f.exponent,
            })
        }
        Expr::Call(Func::Sign, args) => {
            let f = power_form(&args[0], is_x)?;
            Some(PowerForm {
                factor: call(Func::Sign, f.factor),
                odd: f.odd,
                exponent: 0.0,
            })
        }
        Expr::Call(Func::Sqrt, args) => {
            let f = power_form(&args[0], is_x)?;
            if f.odd {
                return None;
            }
            Some(PowerForm {
                factor: call(Func::Sqrt, f.factor),
                odd: false,
                exponent: f.exponent / 2.0,
            })
        }
        _ => None,
    }
}

/// `sign(y)·|y|^a`, the odd extension of a power. It is continuous (a > 0), so its
/// `sign` is read without an event.
fn signed_power(y: Expr, a: f64) -> Expr {
    let magnitude = bin(BinOp::Pow, call(Func::Abs, y.clone()), Expr::Const(a));
    let sign = Expr::NoEvent(Box::new(call(Func::Sign, y)));
    bin(BinOp::Mul, sign, magnitude)
}

fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
    Expr::Binary(op, Box::new(a), Box::new(b))
}

fn call(f: Func, a: Expr) -> Expr {
    Expr::Call(f, vec![a])
}
