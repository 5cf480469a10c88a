//! The integration methods behind one interface: attempt a step from (t, x) with
//! f(t, x) known, and on acceptance expose the new state, its derivative and the dense
//! output of the step.
// The kernels combine several parallel arrays per component; index loops say that
// more plainly than zipped iterators.
#![allow(clippy::needless_range_loop)]

mod dense;
mod dopri5;
mod radau5;
mod rk4;
mod rosenbrock;
pub(crate) mod step_control;

pub(crate) use dense::{Dense, StepDense};
pub(crate) use step_control::Tolerance;

use crate::field::Field;
use crate::options::SolverKind;

/// Why a step was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RejectCause {
    /// The error estimate exceeded the tolerance.
    Error,
    /// The implicit method's Newton iteration diverged or stalled.
    Newton,
    /// The iteration matrix could not be factored.
    Singular,
}

/// The outcome of one step attempt.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Attempt {
    Accepted {
        h_next: f64,
    },
    Rejected {
        h_next: f64,
        cause: RejectCause,
    },
    /// A stage derivative was NaN or infinite at time `t`.
    NonFinite {
        t: f64,
        state: usize,
        value: f64,
    },
}

/// One integration method.
pub(crate) trait Stepper {
    /// The order used for the initial step guess.
    fn order(&self) -> i32;
    /// Forget the history (FSAL, controller memory) after a discontinuity.
    fn reset(&mut self);
    /// Try a step of size `h` from (t, x), where `f0` = f(t, x).
    fn attempt(
        &mut self,
        field: &mut dyn Field,
        t: f64,
        x: &[f64],
        f0: &[f64],
        h: f64,
        tol: &Tolerance,
    ) -> Attempt;
    /// After `Accepted`: the new state.
    fn x_new(&self) -> &[f64];
    /// After `Accepted`: f at the new state.
    fn f_new(&self) -> &[f64];
    /// After `Accepted`: the interpolant over the step.
    fn dense(&self) -> &StepDense;
    /// The fixed step, for fixed-step methods.
    fn fixed_step(&self) -> Option<f64> {
        None
    }
    /// The end of the step on which the method first found the problem stiff (Dopri5's
    /// test), and the accepted steps from that one on; `None` for methods without a test.
    fn stiff_since(&self) -> Option<(f64, u64)> {
        None
    }
    fn lu_decompositions(&self) -> u64 {
        0
    }
}

/// The method for a kind; `Auto` starts as Dopri5 (whose stiffness test always runs).
pub(crate) fn new_stepper(kind: SolverKind, n: usize, fixed_step: f64) -> Box<dyn Stepper> {
    // A model without states (only sources and resistors) has nothing to integrate,
    // and an implicit method would factor a 0×0 matrix, which nalgebra's LU solve does
    // not support (it panics). Any explicit step is exact there.
    let kind = match kind {
        SolverKind::Rosenbrock23 | SolverKind::Radau5 | SolverKind::Auto if n == 0 => {
            SolverKind::Dopri5
        }
        other => other,
    };
    match kind {
        SolverKind::Dopri5 | SolverKind::Auto => Box::new(dopri5::Dopri5::new(n)),
        SolverKind::Rosenbrock23 => Box::new(rosenbrock::Rosenbrock23::new(n)),
        SolverKind::Radau5 => Box::new(radau5::Radau5::new(n)),
        SolverKind::Rk4 => Box::new(rk4::Rk4::new(n, fixed_step)),
    }
}

/// The first non-finite entry of `values`, if any.
pub(crate) fn first_non_finite(values: &[f64]) -> Option<(usize, f64)> {
    // A branch-free pass first (it runs on every stage of every step): an exponent
    // of all ones is what makes a value infinite or NaN.
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let any = values
        .iter()
        .fold(false, |acc, v| acc | (v.to_bits() & EXPONENT == EXPONENT));
    if !any {
        return None;
    }
    values
        .iter()
        .position(|v| !v.is_finite())
        .map(|i| (i, values[i]))
}
