//! The lowered form of an `ode::System`: register instructions over one `f64` buffer.
//!
//! Both backends read this one form: the interpreter executes it, the code generator
//! prints it as Rust. Sharing it is what makes their results bit-identical: every
//! constant is folded, every fusion chosen and every operation ordered here, once.

use crate::ode::Func;

/// An index into the register buffer.
pub type Reg = u32;

/// What a register holds, so the code generator can name it and the interpreter can
/// preload it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RegKind {
    /// A folded constant, preloaded once.
    Const(f64),
    /// `params[i]`, set by the setup program.
    Param(u32),
    /// A param-only value computed once by the setup program and kept for the run
    /// (hoisted out of the right-hand side). The number is its slot among them.
    Derived(u32),
    Time,
    State(u32),
    /// Algebraic variable `vars[i]`.
    Var(u32),
    /// Truth of `relations[i]` (1.0 or 0.0); past the relations, the value of
    /// `helds[i - relations.len()]`.
    Mode(u32),
    /// A temporary holding the value of DAG node `n`.
    Temp(u32),
}

/// One register instruction. Operands are register indices; `d` is the destination.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instr {
    Copy {
        d: Reg,
        a: Reg,
    },
    Neg {
        d: Reg,
        a: Reg,
    },
    /// 1.0 when `a == 0`, else 0.0.
    Not {
        d: Reg,
        a: Reg,
    },
    Add {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Sub {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Mul {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Div {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Pow {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// `a * a` (from `a ^ 2`).
    Square {
        d: Reg,
        a: Reg,
    },
    /// `a * b + c`, rounded twice (not a fused multiply-add).
    MulAdd {
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    /// `a * b - c`.
    MulSub {
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    /// `c - a * b`.
    NegMulAdd {
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    Cmp {
        op: Cmp,
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// 1.0 when both are nonzero.
    And {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// 1.0 when either is nonzero.
    Or {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Call1 {
        f: Func,
        d: Reg,
        a: Reg,
    },
    Call2 {
        f: Func,
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// `if c != 0 { a } else { b }`.
    Select {
        d: Reg,
        c: Reg,
        a: Reg,
        b: Reg,
    },
    /// Solve Newton block `block` (an index into [`Lowered::blocks`]).
    Newton {
        block: u32,
    },
}

/// A direct comparison, giving 1.0 or 0.0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl Cmp {
    pub fn eval(self, a: f64, b: f64) -> bool {
        match self {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
            Cmp::Eq => a == b,
            Cmp::Ne => a != b,
        }
    }

    /// The Rust operator, for the code generator.
    pub fn symbol(self) -> &'static str {
        match self {
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
            Cmp::Eq => "==",
            Cmp::Ne => "!=",
        }
    }
}

/// A Newton block after lowering: `inner` recomputes everything that depends on the
/// block's variables (whatever does not was hoisted before the block's instruction).
#[derive(Clone, Debug)]
pub struct Block {
    /// Which Newton step of the system this is (counting Newton steps only). Every
    /// program solving it shares one start point and one name in messages.
    pub step: u32,
    /// The registers of the tearing variables (`RegKind::Var`).
    pub vars: Vec<Reg>,
    pub inner: Vec<Instr>,
    pub residuals: Vec<Reg>,
    /// Row-major `n × n`.
    pub jacobian: Vec<Reg>,
}

/// How one param gets its value in the setup program.
#[derive(Clone, Debug)]
pub struct ParamCode {
    pub reg: Reg,
    /// Runs unless the param was overridden; ends by writing `reg`. Temporaries made
    /// here are not reused by later code when the param is overridable.
    pub code: Vec<Instr>,
    pub overridable: bool,
}

/// A whole lowered system.
#[derive(Clone, Debug)]
pub struct Lowered {
    pub regs: Vec<RegKind>,
    pub time: Reg,
    pub states: Vec<Reg>,
    pub modes: Vec<Reg>,
    pub params: Vec<ParamCode>,
    /// After the params: every hoisted param-only value, initial states and event times.
    pub setup: Vec<Instr>,
    /// Per state, the register holding its initial value after setup.
    pub init: Vec<Reg>,
    /// Per relation, the register of its event time after setup, if time-only.
    pub event_times: Vec<Option<Reg>>,
    pub rhs: Vec<Instr>,
    pub derivatives: Vec<Reg>,
    /// Computes the guards `g = lhs - rhs`.
    pub roots: Vec<Instr>,
    pub guards: Vec<Reg>,
    pub outputs: Vec<Instr>,
    pub output_values: Vec<Reg>,
    pub jacobian: Vec<Instr>,
    pub jacobian_values: Vec<Reg>,
    pub blocks: Vec<Block>,
    /// The number of `RegKind::Derived` slots.
    pub n_derived: usize,
    /// Per Newton step, its number of variables.
    pub newton_sizes: Vec<usize>,
}

/// The built-in functions of one argument, exactly as `graph::Func::eval` computes them.
pub fn call1(f: Func, x: f64) -> f64 {
    match f {
        Func::Sin => x.sin(),
        Func::Cos => x.cos(),
        Func::Tan => x.tan(),
        Func::Asin => x.asin(),
        Func::Acos => x.acos(),
        Func::Atan => x.atan(),
        Func::Sinh => x.sinh(),
        Func::Cosh => x.cosh(),
        Func::Tanh => x.tanh(),
        Func::Exp => x.exp(),
        Func::Log => x.ln(),
        Func::Log10 => x.log10(),
        Func::Sqrt => x.sqrt(),
        Func::Abs => x.abs(),
        Func::Sign => {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
        Func::Floor => x.floor(),
        Func::Ceil => x.ceil(),
        // Two-argument functions never reach here (the lowering checks arity); fall
        // back to the reference evaluator so the result is still the defined one.
        Func::Atan2 | Func::Min | Func::Max | Func::Hypot => f.eval(&[x, f64::NAN]),
    }
}

/// The built-in functions of two arguments, exactly as `graph::Func::eval` computes them.
pub fn call2(f: Func, x: f64, y: f64) -> f64 {
    match f {
        Func::Atan2 => x.atan2(y),
        Func::Min => x.min(y),
        Func::Max => x.max(y),
        Func::Hypot => x.hypot(y),
        _ => call1(f, x),
    }
}
