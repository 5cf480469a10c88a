//! What native code calls back into: the built-in functions, as the interpreter
//! computes them (so both give the same bits), and the Newton solver.

#![allow(unsafe_code)]

use crate::interp::exec::Solver;
use crate::interp::program::{call1, call2};
use crate::ode::Func;

/// A function of one argument, by C ABI.
pub(super) type One = extern "C" fn(f64) -> f64;
/// A function of two arguments, by C ABI.
pub(super) type Two = extern "C" fn(f64, f64) -> f64;
/// The Newton callback.
pub(super) type Newton = unsafe extern "C" fn(*mut Context, u32);

/// One C-ABI wrapper per built-in function, each calling `call1` or `call2` with its
/// function fixed.
macro_rules! wrappers {
    ($($f:ident),*) => {
        /// `f` of one argument.
        pub(super) fn one(f: Func) -> One {
            match f {
                $(Func::$f => {
                    extern "C" fn g(x: f64) -> f64 {
                        call1(Func::$f, x)
                    }
                    g
                })*
            }
        }

        /// `f` of two arguments.
        pub(super) fn two(f: Func) -> Two {
            match f {
                $(Func::$f => {
                    extern "C" fn g(x: f64, y: f64) -> f64 {
                        call2(Func::$f, x, y)
                    }
                    g
                })*
            }
        }
    };
}

wrappers!(
    Sin, Cos, Tan, Asin, Acos, Atan, Atan2, Sinh, Cosh, Tanh, Exp, Log, Log10, Sqrt, Abs, Sign,
    Min, Max, Floor, Ceil, Hypot
);

/// `a ^ b`, as the interpreter's `Pow` step.
pub(super) extern "C" fn pow(a: f64, b: f64) -> f64 {
    a.powf(b)
}

/// The registers and solver a native call runs with, passed to it as one pointer so
/// that the Newton callback can reach both.
pub(in crate::interp) struct Context<'a> {
    pub solver: &'a mut Solver,
    pub regs: *mut f64,
    pub n_regs: usize,
}

/// Solve Newton block `block` on the registers of the call running.
///
/// # Safety
/// Called only by native code, with the `Context` pointer its caller passed in (see
/// `NativeCode::run`): valid and not otherwise borrowed for the duration of the call,
/// its `regs` pointing at `n_regs` initialised values, the buffer the native code runs
/// on, which that code holds no value of across this call.
pub(super) unsafe extern "C" fn newton(context: *mut Context, block: u32) {
    // SAFETY: see the function's contract; `run` keeps the context alive and
    // exclusively borrowed until the native call returns.
    let context = unsafe { &mut *context };
    // SAFETY: `regs` and `n_regs` describe the live buffer of the call (as above).
    let regs = unsafe { std::slice::from_raw_parts_mut(context.regs, context.n_regs) };
    context.solver.newton(block, regs);
}
