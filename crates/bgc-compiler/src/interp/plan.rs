//! Scheduling lowered code for the interpreter: instructions that do not depend on one
//! another are grouped by kind and, where their registers step evenly (the cells of a
//! chain, a model's front and rear halves), run as one range op: one dispatch for many
//! operations.
//!
//! Only independent instructions change places and each still computes exactly what
//! it did, so results stay bit-identical to the lowered order (which the code
//! generator prints). Newton instructions are barriers: nothing moves across them.

mod chain;
mod fuse;
mod lazy;
mod renumber;
mod schedule;

use super::program::{Cmp, Instr, Reg};
use super::step::{self, Step};
use crate::ode::Func;

/// The operation of an instruction, without its registers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Copy,
    Neg,
    Not,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Square,
    MulAdd,
    MulSub,
    NegMulAdd,
    Cmp(Cmp),
    And,
    Or,
    Call1(Func),
    Call2(Func),
    Select,
}

/// One executable step.
#[derive(Clone, Copy, Debug)]
pub(super) enum Op {
    One(Instr),
    /// `Plan::ranges[i]`.
    Range(u32),
    /// `Plan::arms[i]`: the code of a select's arms, the taken one run (see [`lazy`]).
    /// The select writing `d` as well.
    Arm {
        i: u32,
        d: Reg,
    },
}

/// Registers `start, start + step, …` of one operand across a range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Lane {
    pub start: Reg,
    pub step: i32,
}

/// `n` instructions of one kind whose destination and sources each step evenly.
#[derive(Clone, Copy, Debug)]
pub(super) struct Range {
    pub kind: Kind,
    pub n: u32,
    /// No lane steps backwards and the destination's registers lie apart from every
    /// source's (see [`Range::sliceable`]), so the range runs over plain slices.
    pub sliced: bool,
    /// Sliced, and every lane steps by one: the loops vectorise.
    pub unit: bool,
    pub d: Lane,
    /// The sources in [`split`] order; unused lanes are zero.
    pub s: [Lane; 3],
}

impl Range {
    /// The range with `sliced` and `unit` set as its lanes allow.
    pub fn with_slicing(self) -> Range {
        let sliced = self.sliceable();
        let unit =
            sliced && self.d.step == 1 && self.s[..arity(self.kind)].iter().all(|l| l.step == 1);
        Range {
            sliced,
            unit,
            ..self
        }
    }

    /// Whether the range can run over slices: its kind has a slice loop, the
    /// destination steps forwards, the sources do not step backwards, and the span of
    /// registers the destination covers overlaps no source's span.
    pub fn sliceable(&self) -> bool {
        let span = |l: Lane| {
            let first = l.start as i64;
            (first, first + l.step as i64 * (self.n as i64 - 1))
        };
        let (d0, d1) = span(self.d);
        slice_loop(self.kind)
            && self.n > 0
            && self.d.step > 0
            && self.s[..arity(self.kind)].iter().all(|&l| {
                let (s0, s1) = span(l);
                l.step >= 0 && (s1 < d0 || s0 > d1)
            })
    }

    /// The `j`-th instruction of the range.
    pub fn at(&self, j: u32) -> Instr {
        let reg = |l: Lane| (l.start as i64 + l.step as i64 * j as i64) as Reg;
        join(
            self.kind,
            reg(self.d),
            [reg(self.s[0]), reg(self.s[1]), reg(self.s[2])],
        )
    }
}

/// A select `d = if r[c] != 0 { r[a] } else { r[b] }` (NaN takes `a`) with what only
/// one of its operands reads: `then_code` runs before `a` is read, `else_code` before
/// `b`, and only the one taken.
#[derive(Clone, Debug)]
pub(super) struct Arm {
    pub c: Reg,
    pub then_code: Vec<Step>,
    pub a: Reg,
    pub else_code: Vec<Step>,
    pub b: Reg,
    pub d: Reg,
    /// The arms' instructions, as `then_code` and `else_code` run them (for the
    /// native tier, which compiles instructions, not steps).
    pub then_instrs: Vec<Instr>,
    pub else_instrs: Vec<Instr>,
}

/// A program as the interpreter runs it.
#[derive(Clone, Debug, Default)]
pub(super) struct Plan {
    pub ops: Vec<Op>,
    /// `ops` as the interpreter executes them (see [`Plan::compiled`]).
    pub steps: Vec<Step>,
    pub ranges: Vec<Range>,
    pub arms: Vec<Arm>,
    /// The registers holding the results, side by side: `out..out + n_out` in the
    /// order of `out_layout`, unless `gather` is set.
    pub out: usize,
    pub n_out: usize,
    pub out_layout: Layout,
    /// Where the states are loaded: `Some((block, layout))` puts `x[i]` in register
    /// `block + layout.at(i, n)`; `None`, in the lowered state registers.
    pub states: Option<(usize, Layout)>,
    /// Where the results are read from, one register each, when they are too few to
    /// be worth copying side by side (each copy would be a dispatch of its own).
    pub gather: Option<Vec<Reg>>,
    /// `(block, n, reg)`: registers `block..block + n` hold copies of `reg`, a value
    /// fixed for the whole run, filled once after setup.
    pub fills: Vec<(usize, usize, Reg)>,
}

/// How `n` values (states, results) lie in a block: with `k` lanes interleaved in the
/// vector (every `k`-th value belongs to one lane, as a chain's cells alternate
/// momentum and displacement), lane by lane in the block. `k = 1`: in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Layout {
    pub k: u32,
}

impl Default for Layout {
    fn default() -> Layout {
        Layout { k: 1 }
    }
}

impl Layout {
    /// The position in the block of value `i` of `n` (`n` a multiple of `k`).
    pub fn at(self, i: usize, n: usize) -> usize {
        let k = self.k as usize;
        (i % k) * (n / k) + i / k
    }
}

impl Plan {
    /// The register holding result `i`.
    pub fn result(&self, i: usize) -> usize {
        match &self.gather {
            Some(regs) => regs[i] as usize,
            None => self.out + self.out_layout.at(i, self.n_out),
        }
    }

    /// `code` as it stands, one op per instruction (for code that runs once).
    pub fn scalar(code: &[Instr]) -> Plan {
        Plan {
            ops: code.iter().map(|&i| Op::One(i)).collect(),
            ..Plan::default()
        }
        .compiled()
    }

    /// The plan with its scalar ops chained and its executable steps made.
    fn compiled(mut self) -> Plan {
        chain::chain(&mut self);
        self.steps = step::compile(&self.ops);
        self
    }

    /// [`Plan::compiled`], with the select arms that call a function run only when
    /// taken (a renumbered plan: see [`lazy`]).
    fn compiled_lazy(mut self) -> Plan {
        chain::chain(&mut self);
        lazy::lazy(&mut self);
        self.steps = step::compile(&self.ops);
        self
    }
}

/// The kind, destination and sources (unused ones zero) of a non-Newton instruction.
pub(super) fn split(ins: Instr) -> (Kind, Reg, [Reg; 3]) {
    match ins {
        Instr::Copy { d, a } => (Kind::Copy, d, [a, 0, 0]),
        Instr::Neg { d, a } => (Kind::Neg, d, [a, 0, 0]),
        Instr::Not { d, a } => (Kind::Not, d, [a, 0, 0]),
        Instr::Square { d, a } => (Kind::Square, d, [a, 0, 0]),
        Instr::Call1 { f, d, a } => (Kind::Call1(f), d, [a, 0, 0]),
        Instr::Add { d, a, b } => (Kind::Add, d, [a, b, 0]),
        Instr::Sub { d, a, b } => (Kind::Sub, d, [a, b, 0]),
        Instr::Mul { d, a, b } => (Kind::Mul, d, [a, b, 0]),
        Instr::Div { d, a, b } => (Kind::Div, d, [a, b, 0]),
        Instr::Pow { d, a, b } => (Kind::Pow, d, [a, b, 0]),
        Instr::Cmp { op, d, a, b } => (Kind::Cmp(op), d, [a, b, 0]),
        Instr::And { d, a, b } => (Kind::And, d, [a, b, 0]),
        Instr::Or { d, a, b } => (Kind::Or, d, [a, b, 0]),
        Instr::Call2 { f, d, a, b } => (Kind::Call2(f), d, [a, b, 0]),
        Instr::MulAdd { d, a, b, c } => (Kind::MulAdd, d, [a, b, c]),
        Instr::MulSub { d, a, b, c } => (Kind::MulSub, d, [a, b, c]),
        Instr::NegMulAdd { d, a, b, c } => (Kind::NegMulAdd, d, [a, b, c]),
        Instr::Select { d, c, a, b } => (Kind::Select, d, [c, a, b]),
        Instr::Newton { .. } => panic!("a Newton instruction has no registers to split"),
    }
}

/// The inverse of [`split`].
pub(super) fn join(kind: Kind, d: Reg, [a, b, c]: [Reg; 3]) -> Instr {
    match kind {
        Kind::Copy => Instr::Copy { d, a },
        Kind::Neg => Instr::Neg { d, a },
        Kind::Not => Instr::Not { d, a },
        Kind::Square => Instr::Square { d, a },
        Kind::Call1(f) => Instr::Call1 { f, d, a },
        Kind::Add => Instr::Add { d, a, b },
        Kind::Sub => Instr::Sub { d, a, b },
        Kind::Mul => Instr::Mul { d, a, b },
        Kind::Div => Instr::Div { d, a, b },
        Kind::Pow => Instr::Pow { d, a, b },
        Kind::Cmp(op) => Instr::Cmp { op, d, a, b },
        Kind::And => Instr::And { d, a, b },
        Kind::Or => Instr::Or { d, a, b },
        Kind::Call2(f) => Instr::Call2 { f, d, a, b },
        Kind::MulAdd => Instr::MulAdd { d, a, b, c },
        Kind::MulSub => Instr::MulSub { d, a, b, c },
        Kind::NegMulAdd => Instr::NegMulAdd { d, a, b, c },
        Kind::Select => Instr::Select {
            d,
            c: a,
            a: b,
            b: c,
        },
    }
}

/// Whether ranges of `kind` have a loop over slices (the others run one instruction
/// at a time).
pub(super) fn slice_loop(kind: Kind) -> bool {
    matches!(
        kind,
        Kind::Copy
            | Kind::Neg
            | Kind::Square
            | Kind::Add
            | Kind::Sub
            | Kind::Mul
            | Kind::Div
            | Kind::MulAdd
            | Kind::MulSub
            | Kind::NegMulAdd
    )
}

/// How many source registers an instruction of `kind` reads.
pub(super) fn arity(kind: Kind) -> usize {
    match kind {
        Kind::Copy | Kind::Neg | Kind::Not | Kind::Square | Kind::Call1(_) => 1,
        Kind::MulAdd | Kind::MulSub | Kind::NegMulAdd | Kind::Select => 3,
        _ => 2,
    }
}

/// A total order on kinds, so instructions of one kind end up side by side.
pub(super) fn kind_key(kind: Kind) -> u32 {
    let (base, sub) = match kind {
        Kind::Cmp(op) => (12, op as u32),
        Kind::Call1(f) => (15, f as u32),
        Kind::Call2(f) => (16, f as u32),
        other => (
            match other {
                Kind::Copy => 0,
                Kind::Neg => 1,
                Kind::Not => 2,
                Kind::Add => 3,
                Kind::Sub => 4,
                Kind::Mul => 5,
                Kind::Div => 6,
                Kind::Pow => 7,
                Kind::Square => 8,
                Kind::MulAdd => 9,
                Kind::MulSub => 10,
                Kind::NegMulAdd => 11,
                Kind::And => 13,
                Kind::Or => 14,
                _ => 17,
            },
            0,
        ),
    };
    base << 8 | sub
}

/// Schedule `code` into a plan whose results (the values of registers `results`) end
/// up side by side in fresh registers. `persistent[r]` says register `r` keeps its
/// value for the whole run (constants, params, hoisted values); fresh registers are
/// taken from `*next` on. `states` are the lowered state registers, which the plan may
/// load elsewhere (see [`Plan::states`]).
pub(super) fn plan(
    code: &[Instr],
    results: &[Reg],
    persistent: &[bool],
    states: &[Reg],
    next: &mut usize,
) -> Plan {
    if code.iter().any(|i| matches!(i, Instr::Newton { .. })) {
        return schedule::with_newton(code, results, persistent.len(), next).compiled();
    }
    let items = schedule::items(code, persistent.len());
    let mut plan = renumber::renumber(&items, results, persistent, states, next);
    fuse::fuse(&mut plan);
    plan.compiled_lazy()
}

#[cfg(test)]
mod tests;
