//! Repeated structure in a printed program: runs of consecutive blocks of the same
//! lines, which the printer emits as one `for` loop instead of straight-line code. A
//! chain of identical capsule instances prints the same few lines per cell; as a
//! loop its code is the size of one cell, not of the chain (the 1000-cell chain's
//! straight-line RHS was 0.75 MB of Rust, i-cache bound at 1.93x a hand-written loop).
//!
//! A run qualifies when every operand of every line is, in every block, one of
//! [`Operand`]'s cases. The loop runs the same operations on the same values in the
//! same order as the lines it replaces, so results stay bit-identical.

use super::lazy::{Arms, subtree};
use super::order::{Line, NONE, dest, operands};
use crate::interp::program::{Instr, Lowered, Reg, RegKind};

/// A run needs this many blocks …
const MIN_BLOCKS: usize = 8;
/// … and this many lines in all, about 20 KB of machine code: straight-line code
/// that fits the instruction cache ran as fast as the hand-written loop (chain_100,
/// 650 lines: 1235 instructions per RHS straight, 1429 as a loop, hand 1225), so
/// only longer runs loop, and small models keep their code.
const MIN_LINES: usize = 1024;
/// The longest block (in lines) looked for.
const MAX_PERIOD: usize = 64;

/// Where one operand of a loop body's line comes from, the same way in every block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    /// Defined earlier in the same block: (line offset, which of its definitions).
    Local(usize, usize),
    /// Defined by the previous block at (line offset, which); block 0 reads the
    /// register the run's `carried` list names.
    Carry(usize, usize),
    /// The same register in every block: an input, or defined before the run.
    Same(Reg),
    /// An element of the params, hoisted values, states or modes, `stride` further
    /// on per block; `first` is block 0's.
    Indexed { first: Reg, stride: i64 },
}

/// A run of `blocks` blocks of `period` lines from line `start`.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub start: usize,
    pub period: usize,
    pub blocks: usize,
    /// Per line offset, its operands in read order ([`operands`], a pair's first
    /// division first).
    pub operands: Vec<Vec<Operand>>,
    /// Per line offset: a store's result index or a pair's first slot, and its
    /// stride per block.
    pub index: Vec<Option<(usize, i64)>>,
    /// Definitions (line offset, which) a later block or the code after the run
    /// reads, with the register block 0 reads in their place (`None`: only read
    /// after the run).
    pub carried: Vec<((usize, usize), Option<Reg>)>,
    /// Registers of the last block read after the run, with their (line offset,
    /// which).
    pub exported: Vec<(Reg, (usize, usize))>,
}

/// What makes two lines the same up to their registers.
#[derive(Clone, Debug, PartialEq)]
enum Shape {
    /// Never repeated (a select with arms, an instruction writing an array).
    Unique(usize),
    Line {
        /// The instructions (none for a store) with every register zeroed.
        ops: Vec<Instr>,
        reads: Vec<Token>,
        /// A store through the odd view of split stores.
        odd: bool,
    },
}

/// An operand up to its register: how far back (in lines) its definition is, or
/// what kind of input it is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Token {
    Back(usize, usize),
    Array(u8),
    Value(u64),
    Time,
    Reg(Reg),
}

/// One printed line's registers.
struct Stmt {
    defs: Vec<Reg>,
    /// The operands of its instruction(s) or its stored result.
    reads: Vec<Reg>,
    /// Every register read, inside a select's arms too.
    all_reads: Vec<Reg>,
    /// A store's result index or a pair's first slot.
    index: Option<usize>,
    shape: Shape,
}

/// The program's lines with their registers and shapes.
struct Program<'a> {
    lowered: &'a Lowered,
    stmts: Vec<Stmt>,
    /// Per register, the (line, which definition) writing it, or `(NONE, 0)`.
    def_at: Vec<(usize, usize)>,
}

/// The runs of `lines` worth a loop, in line order and not overlapping.
pub fn find(
    lowered: &Lowered,
    code: &[Instr],
    lines: &[Line],
    arms: &Arms,
    results: &[Reg],
    split: bool,
) -> Vec<Run> {
    if lines.len() < MIN_LINES {
        return Vec::new();
    }
    let program = Program::new(lowered, code, lines, arms, results, split);
    let mut candidates = program.candidates();
    candidates.sort_by_key(|&(covered, period, start, _)| (usize::MAX - covered, period, start));
    let mut taken = vec![false; lines.len()];
    let mut runs = Vec::new();
    for (covered, period, start, len) in candidates {
        if taken[start..start + covered].iter().any(|&t| t) {
            continue;
        }
        // Lines of the same shape may still step differently (a cell's hoisted values
        // in another order), so every phase of the stretch is tried.
        let phases = (0..period).filter_map(|o| program.run(start + o, period, (len - o) / period));
        if let Some(run) = phases.max_by_key(|run| (run.blocks, usize::MAX - run.start)) {
            let end = run.start + run.period * run.blocks;
            taken[run.start..end].iter_mut().for_each(|t| *t = true);
            runs.push(run);
        }
    }
    runs.sort_by_key(|r| r.start);
    runs
}

impl<'a> Program<'a> {
    fn new(
        lowered: &'a Lowered,
        code: &[Instr],
        lines: &[Line],
        arms: &Arms,
        results: &[Reg],
        split: bool,
    ) -> Program<'a> {
        let mut def_at = vec![(NONE, 0); lowered.regs.len()];
        let mut stmts = Vec::with_capacity(lines.len());
        let mut slot = 0;
        for (n, line) in lines.iter().enumerate() {
            let (instrs, index): (Vec<usize>, Option<usize>) = match *line {
                Line::Instr(i) => (vec![i], None),
                Line::Pair(i, j) => {
                    slot += 2;
                    (vec![i, j], Some(slot - 2))
                }
                Line::Store(k) => (Vec::new(), Some(k)),
            };
            let reads: Vec<Reg> = match *line {
                Line::Store(k) => vec![results[k]],
                _ => (instrs.iter())
                    .flat_map(|&i| operands(code[i]).into_iter().flatten())
                    .collect(),
            };
            let armed = instrs.iter().any(|i| arms.arms.contains_key(i));
            let all_reads = if armed {
                (instrs.iter().flat_map(|&i| subtree(arms, i)))
                    .flat_map(|i| operands(code[i]).into_iter().flatten())
                    .collect()
            } else {
                reads.clone()
            };
            let defs: Vec<Reg> = instrs.iter().map(|&i| dest(code[i])).collect();
            let writes_array = defs
                .iter()
                .any(|&d| !matches!(lowered.regs[d as usize], RegKind::Temp(_) | RegKind::Var(_)));
            let shape = if armed || writes_array {
                Shape::Unique(n)
            } else {
                Shape::Line {
                    ops: instrs.iter().map(|&i| blank(code[i])).collect(),
                    reads: reads
                        .iter()
                        .map(|&r| token(lowered, &def_at, n, r))
                        .collect(),
                    odd: split && matches!(line, Line::Store(k) if k % 2 == 1),
                }
            };
            for (u, &d) in defs.iter().enumerate() {
                def_at[d as usize] = (n, u);
            }
            stmts.push(Stmt {
                defs,
                reads,
                all_reads,
                index,
                shape,
            });
        }
        Program {
            lowered,
            stmts,
            def_at,
        }
    }

    /// (lines in whole blocks, period, start, length) of every maximal stretch whose
    /// lines repeat those `period` lines on, long enough for a run.
    fn candidates(&self) -> Vec<(usize, usize, usize, usize)> {
        let n = self.stmts.len();
        let same = |i: usize, k: usize| self.stmts[i].shape == self.stmts[i + k].shape;
        let mut found = Vec::new();
        for k in 1..=MAX_PERIOD.min(n / MIN_BLOCKS) {
            let mut i = 0;
            while i + k < n {
                if !same(i, k) {
                    i += 1;
                    continue;
                }
                let from = i;
                while i + k < n && same(i, k) {
                    i += 1;
                }
                let len = i - from + k;
                let blocks = len / k;
                if blocks >= MIN_BLOCKS && blocks * k >= MIN_LINES {
                    found.push((blocks * k, k, from, len));
                }
            }
        }
        found
    }

    /// The array an input register is an element of, and its index there.
    fn element(&self, r: Reg) -> Option<(u8, u32)> {
        match self.lowered.regs[r as usize] {
            RegKind::Param(i) => Some((0, i)),
            RegKind::Derived(i) => Some((1, i)),
            RegKind::State(i) => Some((2, i)),
            RegKind::Mode(i) => Some((3, i)),
            _ => None,
        }
    }

    /// The run of up to `most` blocks of `period` lines from `start`: as many blocks
    /// as keep every operand in its case, fewer if values of earlier blocks than the
    /// last are read after it; `None` when that leaves too few.
    fn run(&self, start: usize, period: usize, most: usize) -> Option<Run> {
        let line = |j: usize, q: usize| &self.stmts[start + j * period + q];
        let in_block = |p: usize, j: usize| {
            p != NONE && p >= start + j * period && p < start + (j + 1) * period
        };
        // Each operand's case, as blocks 0 and 1 show it.
        let mut ops = Vec::with_capacity(period);
        for q in 0..period {
            let (zero, one) = (line(0, q), line(1, q));
            let mut list = Vec::with_capacity(one.reads.len());
            for (&r0, &r1) in zero.reads.iter().zip(&one.reads) {
                let (p, u) = self.def_at[r1 as usize];
                let op = if in_block(p, 1) {
                    Operand::Local(p - start - period, u)
                } else if in_block(p, 0) {
                    Operand::Carry(p - start, u)
                } else if let (Some((a0, i0)), Some((a1, i1))) =
                    (self.element(r0), self.element(r1))
                {
                    if a0 != a1 {
                        return None;
                    }
                    Operand::Indexed {
                        first: r0,
                        stride: i64::from(i1) - i64::from(i0),
                    }
                } else if r0 == r1 {
                    Operand::Same(r0)
                } else {
                    return None;
                };
                list.push(op);
            }
            ops.push(list);
        }
        let index: Vec<Option<(usize, i64)>> = (0..period)
            .map(|q| {
                let (zero, one) = (line(0, q).index, line(1, q).index);
                zero.zip(one).map(|(a, b)| (a, b as i64 - a as i64))
            })
            .collect();
        // Block 0's stand-ins for the previous block's values.
        let mut initial: Vec<((usize, usize), Reg)> = Vec::new();
        let fits = |j: usize, initial: &mut Vec<((usize, usize), Reg)>| {
            (0..period).all(|q| {
                let (this, first) = (line(j, q), line(0, q));
                if this.shape != first.shape {
                    return false;
                }
                let at = |k: usize| start + j * period + k;
                let reads_fit = this.reads.iter().zip(&ops[q]).all(|(&r, op)| match *op {
                    Operand::Local(k, u) => self.stmts[at(k)].defs[u] == r,
                    Operand::Carry(k, u) if j > 0 => self.stmts[at(k) - period].defs[u] == r,
                    Operand::Carry(k, u) => {
                        let p = self.def_at[r as usize].0;
                        let before = p == NONE || p < start;
                        match initial.iter().find(|(at, _)| *at == (k, u)) {
                            Some(&(_, r0)) => before && r0 == r,
                            None => {
                                initial.push(((k, u), r));
                                before
                            }
                        }
                    }
                    Operand::Same(r0) => r == r0,
                    Operand::Indexed { first, stride } => {
                        match (self.element(r), self.element(first)) {
                            (Some((a, i)), Some((a0, i0))) => {
                                a == a0 && i64::from(i) == i64::from(i0) + j as i64 * stride
                            }
                            _ => false,
                        }
                    }
                });
                let index_fits = match (this.index, index[q]) {
                    (Some(k), Some((k0, stride))) => k as i64 == k0 as i64 + j as i64 * stride,
                    (None, None) => true,
                    _ => false,
                };
                reads_fit && index_fits
            })
        };
        let mut blocks = (0..most).take_while(|&j| fits(j, &mut initial)).count();
        // Code after the run may read only its last block's values.
        loop {
            let end = start + blocks * period;
            let earliest = (self.stmts[end..].iter())
                .flat_map(|s| &s.all_reads)
                .map(|&r| self.def_at[r as usize].0)
                .filter(|&p| p != NONE && p >= start && p < end)
                .map(|p| (p - start) / period)
                .min();
            match earliest {
                Some(j) if j + 1 < blocks => blocks = j + 1,
                _ => break,
            }
        }
        if blocks < MIN_BLOCKS.max(2) || blocks * period < MIN_LINES {
            return None;
        }
        let end = start + blocks * period;
        let last = end - period;
        let mut exported: Vec<(Reg, (usize, usize))> = Vec::new();
        for &r in self.stmts[end..].iter().flat_map(|s| &s.all_reads) {
            let (p, u) = self.def_at[r as usize];
            if p != NONE && p >= last && p < end && !exported.iter().any(|e| e.0 == r) {
                exported.push((r, (p - last, u)));
            }
        }
        let mut carried: Vec<((usize, usize), Option<Reg>)> =
            initial.iter().map(|&(at, r)| (at, Some(r))).collect();
        for &(_, at) in &exported {
            if !carried.iter().any(|c| c.0 == at) {
                carried.push((at, None));
            }
        }
        Some(Run {
            start,
            period,
            blocks,
            operands: ops,
            index,
            carried,
            exported,
        })
    }
}

/// How an operand of line `n` looks up to its register.
fn token(lowered: &Lowered, def_at: &[(usize, usize)], n: usize, r: Reg) -> Token {
    let (p, u) = def_at[r as usize];
    if p != NONE {
        return Token::Back(n - p, u);
    }
    match lowered.regs[r as usize] {
        RegKind::Const(v) => Token::Value(v.to_bits()),
        RegKind::Param(_) => Token::Array(0),
        RegKind::Derived(_) => Token::Array(1),
        RegKind::State(_) => Token::Array(2),
        RegKind::Mode(_) => Token::Array(3),
        RegKind::Time => Token::Time,
        RegKind::Var(_) | RegKind::Temp(_) => Token::Reg(r),
    }
}

/// `ins` with every register 0: its operation alone.
fn blank(ins: Instr) -> Instr {
    let mut ins = ins;
    match &mut ins {
        Instr::Copy { d, a }
        | Instr::Neg { d, a }
        | Instr::Not { d, a }
        | Instr::Square { d, a }
        | Instr::Call1 { d, a, .. } => [d, a].into_iter().for_each(|r| *r = 0),
        Instr::Add { d, a, b }
        | Instr::Sub { d, a, b }
        | Instr::Mul { d, a, b }
        | Instr::Div { d, a, b }
        | Instr::Pow { d, a, b }
        | Instr::Cmp { d, a, b, .. }
        | Instr::And { d, a, b }
        | Instr::Or { d, a, b }
        | Instr::Call2 { d, a, b, .. } => [d, a, b].into_iter().for_each(|r| *r = 0),
        Instr::MulAdd { d, a, b, c }
        | Instr::MulSub { d, a, b, c }
        | Instr::NegMulAdd { d, a, b, c }
        | Instr::Select { d, c, a, b } => [d, a, b, c].into_iter().for_each(|r| *r = 0),
        Instr::Newton { .. } => {}
    }
    ins
}
