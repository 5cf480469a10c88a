//! The interpreter's executable form of a plan: one flat enum, operands inline, and
//! the previous step's value kept in a machine register.
//!
//! Every scalar step stores its value and also leaves it in `x`, a local of the run
//! loop. A step reading the register the step just before it wrote reads `x` instead
//! (the `…X…` variants): one load fewer, and no store-to-load round trip on the
//! chain of dependent operations that makes up most of a right-hand side. The value
//! is the same `f64` either way and every operation keeps its operand order, so
//! results stay bit-identical. Comparisons and the common functions are their own
//! variants rather than a second dispatch on `Cmp` or `Func`.

use super::plan::Op;
use super::program::{Cmp, Instr, Reg};
use crate::ode::Func;

/// One executable step. `X` in a name marks the operand taken from the previous
/// step's value; the letters follow the operand order (`SubRX` is `r[a] - x`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Step {
    Copy {
        d: Reg,
        a: Reg,
    },
    Neg {
        d: Reg,
        a: Reg,
    },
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
    Square {
        d: Reg,
        a: Reg,
    },
    MulAdd {
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    MulSub {
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    NegMulAdd {
        d: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
    },
    Lt {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Le {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Gt {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Ge {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Eq {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Ne {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    And {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Or {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    Sqrt {
        d: Reg,
        a: Reg,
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
    Select {
        d: Reg,
        c: Reg,
        a: Reg,
        b: Reg,
    },
    NegX {
        d: Reg,
    },
    SquareX {
        d: Reg,
    },
    SqrtX {
        d: Reg,
    },
    Call1X {
        f: Func,
        d: Reg,
    },
    AddXR {
        d: Reg,
        b: Reg,
    },
    AddRX {
        d: Reg,
        a: Reg,
    },
    SubXR {
        d: Reg,
        b: Reg,
    },
    SubRX {
        d: Reg,
        a: Reg,
    },
    MulXR {
        d: Reg,
        b: Reg,
    },
    MulRX {
        d: Reg,
        a: Reg,
    },
    DivXR {
        d: Reg,
        b: Reg,
    },
    DivRX {
        d: Reg,
        a: Reg,
    },
    MulAddXRR {
        d: Reg,
        b: Reg,
        c: Reg,
    },
    MulAddRXR {
        d: Reg,
        a: Reg,
        c: Reg,
    },
    MulAddRRX {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    MulSubXRR {
        d: Reg,
        b: Reg,
        c: Reg,
    },
    MulSubRXR {
        d: Reg,
        a: Reg,
        c: Reg,
    },
    MulSubRRX {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    NegMulAddXRR {
        d: Reg,
        b: Reg,
        c: Reg,
    },
    NegMulAddRXR {
        d: Reg,
        a: Reg,
        c: Reg,
    },
    NegMulAddRRX {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// `if x != 0 { r[a] } else { r[b] }`.
    SelectX {
        d: Reg,
        a: Reg,
        b: Reg,
    },
    /// `Plan::ranges[i]`; leaves `x` unset.
    Range(u32),
    /// The select `Plan::arms[i]`, running its taken arm first.
    Arm(u32),
    /// Solve Newton block `block`; leaves `x` unset.
    Newton(u32),
}

/// The steps running `ops`, one per op.
pub(super) fn compile(ops: &[Op]) -> Vec<Step> {
    let mut prev: Option<Reg> = None;
    ops.iter()
        .map(|op| {
            let step = match *op {
                Op::Range(i) => Step::Range(i),
                Op::Arm { i, d } => {
                    prev = Some(d);
                    return Step::Arm(i);
                }
                Op::One(Instr::Newton { block }) => Step::Newton(block),
                Op::One(ins) => {
                    let step = with_previous(ins, prev).unwrap_or_else(|| plain(ins));
                    prev = Some(super::plan::split(ins).1);
                    return step;
                }
            };
            prev = None;
            step
        })
        .collect()
}

/// Whether `ins` has a variant reading its operand at `reg` from the previous step's
/// value.
pub(super) fn reads_previous(ins: Instr, reg: Reg) -> bool {
    with_previous(ins, Some(reg)).is_some()
}

/// `ins` with one operand read from `x`, when `prev` (the register the previous step
/// wrote) is one of its operands and a variant exists.
fn with_previous(ins: Instr, prev: Option<Reg>) -> Option<Step> {
    let p = prev?;
    Some(match ins {
        Instr::Neg { d, a } if a == p => Step::NegX { d },
        Instr::Square { d, a } if a == p => Step::SquareX { d },
        Instr::Call1 {
            f: Func::Sqrt,
            d,
            a,
        } if a == p => Step::SqrtX { d },
        Instr::Call1 { f, d, a } if a == p => Step::Call1X { f, d },
        Instr::Add { d, a, b } if a == p => Step::AddXR { d, b },
        Instr::Add { d, a, b } if b == p => Step::AddRX { d, a },
        Instr::Sub { d, a, b } if a == p => Step::SubXR { d, b },
        Instr::Sub { d, a, b } if b == p => Step::SubRX { d, a },
        Instr::Mul { d, a, b } if a == p => Step::MulXR { d, b },
        Instr::Mul { d, a, b } if b == p => Step::MulRX { d, a },
        Instr::Div { d, a, b } if a == p => Step::DivXR { d, b },
        Instr::Div { d, a, b } if b == p => Step::DivRX { d, a },
        Instr::MulAdd { d, a, b, c } if a == p => Step::MulAddXRR { d, b, c },
        Instr::MulAdd { d, a, b, c } if b == p => Step::MulAddRXR { d, a, c },
        Instr::MulAdd { d, a, b, c } if c == p => Step::MulAddRRX { d, a, b },
        Instr::MulSub { d, a, b, c } if a == p => Step::MulSubXRR { d, b, c },
        Instr::MulSub { d, a, b, c } if b == p => Step::MulSubRXR { d, a, c },
        Instr::MulSub { d, a, b, c } if c == p => Step::MulSubRRX { d, a, b },
        Instr::NegMulAdd { d, a, b, c } if a == p => Step::NegMulAddXRR { d, b, c },
        Instr::NegMulAdd { d, a, b, c } if b == p => Step::NegMulAddRXR { d, a, c },
        Instr::NegMulAdd { d, a, b, c } if c == p => Step::NegMulAddRRX { d, a, b },
        Instr::Select { d, c, a, b } if c == p => Step::SelectX { d, a, b },
        _ => return None,
    })
}

/// `ins` reading every operand from its register.
fn plain(ins: Instr) -> Step {
    match ins {
        Instr::Copy { d, a } => Step::Copy { d, a },
        Instr::Neg { d, a } => Step::Neg { d, a },
        Instr::Not { d, a } => Step::Not { d, a },
        Instr::Add { d, a, b } => Step::Add { d, a, b },
        Instr::Sub { d, a, b } => Step::Sub { d, a, b },
        Instr::Mul { d, a, b } => Step::Mul { d, a, b },
        Instr::Div { d, a, b } => Step::Div { d, a, b },
        Instr::Pow { d, a, b } => Step::Pow { d, a, b },
        Instr::Square { d, a } => Step::Square { d, a },
        Instr::MulAdd { d, a, b, c } => Step::MulAdd { d, a, b, c },
        Instr::MulSub { d, a, b, c } => Step::MulSub { d, a, b, c },
        Instr::NegMulAdd { d, a, b, c } => Step::NegMulAdd { d, a, b, c },
        Instr::Cmp { op, d, a, b } => match op {
            Cmp::Lt => Step::Lt { d, a, b },
            Cmp::Le => Step::Le { d, a, b },
            Cmp::Gt => Step::Gt { d, a, b },
            Cmp::Ge => Step::Ge { d, a, b },
            Cmp::Eq => Step::Eq { d, a, b },
            Cmp::Ne => Step::Ne { d, a, b },
        },
        Instr::And { d, a, b } => Step::And { d, a, b },
        Instr::Or { d, a, b } => Step::Or { d, a, b },
        Instr::Call1 {
            f: Func::Sqrt,
            d,
            a,
        } => Step::Sqrt { d, a },
        Instr::Call1 { f, d, a } => Step::Call1 { f, d, a },
        Instr::Call2 { f, d, a, b } => Step::Call2 { f, d, a, b },
        Instr::Select { d, c, a, b } => Step::Select { d, c, a, b },
        Instr::Newton { block } => Step::Newton(block),
    }
}
