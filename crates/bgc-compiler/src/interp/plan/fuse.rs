//! Superinstructions: a scalar `Mul` whose value only one scalar `Add` or `Sub` reads
//! is folded into it (`MulAdd`, `MulSub`, `NegMulAdd`), one dispatch instead of two.
//!
//! The fused op still rounds twice, the product first, so results stay bit-identical
//! to the lowered code. Only `p * q + c`, `p * q - c` and `c - p * q` are fused, the
//! forms whose operand order an existing instruction keeps; `c + p * q` is left alone
//! rather than commuted (a NaN's payload could then come from the other operand).
//!
//! Sound only on a renumbered plan: there every op writes a fresh register once and
//! nothing writes a register the plan reads from outside, so a product's sources still
//! hold their values where its reader runs.

use super::{Op, Plan, arity, split};
use crate::interp::program::{Instr, Reg};

/// Fold single-use products into their readers in `plan` (renumbered, no Newton).
pub(super) fn fuse(plan: &mut Plan) {
    let reads = read_counts(plan);
    // Register → (position, sources) of the scalar `Mul` writing it, if one does.
    let mut product: Vec<Option<(usize, Reg, Reg)>> = vec![None; reads.len()];
    let mut dead = vec![false; plan.ops.len()];
    for i in 0..plan.ops.len() {
        let Op::One(ins) = plan.ops[i] else { continue };
        if let Instr::Mul { d, a, b } = ins {
            product[d as usize] = Some((i, a, b));
            continue;
        }
        let single = |r: Reg| product[r as usize].filter(|_| reads[r as usize] == 1);
        let fused = match ins {
            Instr::Add { d, a, b } => single(a).map(|(at, p, q)| (at, mul_add(d, p, q, b))),
            Instr::Sub { d, a, b } => match single(a) {
                Some((at, p, q)) => Some((
                    at,
                    Instr::MulSub {
                        d,
                        a: p,
                        b: q,
                        c: b,
                    },
                )),
                None => single(b).map(|(at, p, q)| {
                    (
                        at,
                        Instr::NegMulAdd {
                            d,
                            a: p,
                            b: q,
                            c: a,
                        },
                    )
                }),
            },
            _ => None,
        };
        if let Some((at, ins)) = fused {
            dead[at] = true;
            plan.ops[i] = Op::One(ins);
        }
    }
    let mut keep = dead.iter().map(|d| !d);
    plan.ops.retain(|_| keep.next().unwrap_or(true));
}

/// `p * q + c`.
fn mul_add(d: Reg, p: Reg, q: Reg, c: Reg) -> Instr {
    Instr::MulAdd { d, a: p, b: q, c }
}

/// How many times the plan (its ops and its gathered results) reads each register;
/// every register it writes has an entry.
fn read_counts(plan: &Plan) -> Vec<u32> {
    let mut reads: Vec<u32> = Vec::new();
    let mut note = |r: Reg, n: u32| {
        let r = r as usize;
        if r >= reads.len() {
            reads.resize(r + 1, 0);
        }
        reads[r] += n;
    };
    for op in &plan.ops {
        let instrs: Vec<Instr> = match *op {
            Op::One(ins) => vec![ins],
            Op::Range(g) => {
                let g = plan.ranges[g as usize];
                (0..g.n).map(|j| g.at(j)).collect()
            }
            Op::Arm { .. } => unreachable!("arms are made after fusing"),
        };
        for ins in instrs {
            let (kind, d, s) = split(ins);
            s[..arity(kind)].iter().for_each(|&r| note(r, 1));
            note(d, 0);
        }
    }
    match &plan.gather {
        Some(regs) => regs.iter().for_each(|&r| note(r, 1)),
        // The result block is read when the results are copied out.
        None => (plan.out..plan.out + plan.n_out).for_each(|r| note(r as Reg, 1)),
    }
    reads
}
