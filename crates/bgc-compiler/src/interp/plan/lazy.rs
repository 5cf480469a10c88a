//! Select arms run only when taken. The lowering evaluates both operands of every
//! `Select`; where an arm calls a function (the bicycle's and the quarter car's road
//! input is a `cos` per wheel that is zero off the bump, most of a run), the
//! instructions only one arm reads leave the step list and become an [`Arm`] op just
//! before their select, which runs the taken arm's code alone, as the generated
//! code's `if` does (the same analysis: `codegen::lazy`).
//!
//! Sound on a renumbered plan, where every op writes a fresh register once before its
//! readers: a moved op's sources are still written before it, nothing outside its arm
//! reads what it writes, and the select reads only the arm its condition picks, with
//! the same test (`c != 0`, so NaN takes the `then` arm). Each op that runs computes
//! what it did, so results stay bit-identical.

use std::collections::{HashMap, HashSet};

use super::{Arm, Op, Plan, Range, arity, split};
use crate::codegen::lazy::{Arms, arms, subtree};
use crate::interp::program::{Instr, Reg};
use crate::interp::step::{self, Step};

/// Move the arms of `plan`'s selects that call a function into [`Arm`] ops.
pub(super) fn lazy(plan: &mut Plan) {
    // The scalar ops in order, and the registers read by anything else: ranges and
    // the results copied out after the run.
    let mut code = Vec::new();
    let mut outside = Vec::new();
    for op in &plan.ops {
        match *op {
            Op::One(ins) => code.push(ins),
            Op::Range(g) => {
                let g = plan.ranges[g as usize];
                for j in 0..g.n {
                    let (kind, _, s) = split(g.at(j));
                    outside.extend_from_slice(&s[..arity(kind)]);
                }
            }
            Op::Arm { .. } => return,
        }
    }
    if !code.iter().any(|i| matches!(i, Instr::Select { .. })) {
        return;
    }
    match &plan.gather {
        Some(regs) => outside.extend_from_slice(regs),
        None => outside.extend((plan.out..plan.out + plan.n_out).map(|r| r as Reg)),
    }
    let n_regs = (code.iter())
        .flat_map(|&i| {
            let (kind, d, s) = split(i);
            std::iter::once(d).chain(s.into_iter().take(arity(kind)))
        })
        .chain(outside.iter().copied())
        .max()
        .map_or(0, |r| r as usize + 1);
    let arms = arms(&code, &outside, n_regs);
    let calls = |s: usize| {
        subtree(&arms, s).iter().any(|&j| {
            matches!(
                code[j],
                Instr::Call1 { .. } | Instr::Call2 { .. } | Instr::Pow { .. }
            )
        })
    };
    if !arms.arms.keys().any(|&s| calls(s)) {
        return;
    }
    let mut ops = Vec::with_capacity(plan.ops.len());
    // Per arm op, the registers it reads from outside itself.
    let mut inputs: Vec<Vec<Reg>> = Vec::new();
    let mut k = 0;
    for op in &plan.ops {
        let Op::One(_) = op else {
            ops.push(*op);
            continue;
        };
        if arms.owner[k].is_none() {
            match (arms.arms.get(&k), code[k]) {
                (Some([then_arm, else_arm]), Instr::Select { d, c, a, b }) if calls(k) => {
                    let (then_code, else_code) = (
                        inside(&code, &arms, then_arm),
                        inside(&code, &arms, else_arm),
                    );
                    inputs.push(reads(&[c, a, b], &[&then_code, &else_code]));
                    ops.push(Op::Arm {
                        i: plan.arms.len() as u32,
                        d,
                    });
                    plan.arms.push(Arm {
                        c,
                        then_code: steps(then_code.clone()),
                        a,
                        else_code: steps(else_code.clone()),
                        b,
                        d,
                        then_instrs: then_code,
                        else_instrs: else_code,
                    });
                }
                // Arms that only compute run unconditionally, in program order.
                (Some(_), _) => ops.extend(inside(&code, &arms, &[k]).into_iter().map(Op::One)),
                (None, ins) => ops.push(Op::One(ins)),
            }
        }
        k += 1;
    }
    debug_assert_eq!(k, code.len());
    plan.ops = calls_first(&ops, &inputs, &plan.ranges);
}

/// The registers `code` (an arm's instructions) and `extra` read that `code` does not
/// write.
fn reads(extra: &[Reg], code: &[&[Instr]]) -> Vec<Reg> {
    let all = || code.iter().copied().flatten();
    let written: Vec<Reg> = all().map(|&i| split(i).1).collect();
    let mut out: Vec<Reg> = all()
        .flat_map(|&i| {
            let (kind, _, s) = split(i);
            s.into_iter().take(arity(kind))
        })
        .chain(extra.iter().copied())
        .filter(|r| !written.contains(r))
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// `ops` with each arm op, and the scalar ops it depends on, moved to the front (as
/// the generated code's `calls_first` does): the call in the arm then starts first and
/// its latency overlaps the independent ops after it. At the select's place it came
/// last, with nothing left to overlap: the quarter car's road `cos` took its RHS from
/// 34 to 45 ns on the bump. An arm that depends on a range stays where it is. Sound
/// on a renumbered plan: the moved set is closed under dependencies and keeps its
/// order, and every op writes a fresh register once.
fn calls_first(ops: &[Op], inputs: &[Vec<Reg>], ranges: &[Range]) -> Vec<Op> {
    // The op writing each register; what ranges write (an arm reading it stays).
    let mut writer: HashMap<Reg, usize> = HashMap::new();
    let mut by_range: HashSet<Reg> = HashSet::new();
    for (p, op) in ops.iter().enumerate() {
        match *op {
            Op::One(ins) => {
                writer.insert(split(ins).1, p);
            }
            Op::Arm { d, .. } => {
                writer.insert(d, p);
            }
            Op::Range(g) => {
                let g = ranges[g as usize];
                by_range.extend((0..g.n).map(|j| split(g.at(j)).1));
            }
        }
    }
    let reads_of = |p: usize, n_arm: usize| -> Vec<Reg> {
        match ops[p] {
            Op::One(ins) => {
                let (kind, _, s) = split(ins);
                s[..arity(kind)].to_vec()
            }
            Op::Arm { .. } => inputs[n_arm].clone(),
            Op::Range(_) => Vec::new(),
        }
    };
    // Arm ops by position, numbered as `inputs` is.
    let arm_index: HashMap<usize, usize> = (ops.iter().enumerate())
        .filter(|(_, op)| matches!(op, Op::Arm { .. }))
        .enumerate()
        .map(|(n, (p, _))| (p, n))
        .collect();
    // `tied[p]`: op p is, or depends on, a range (ops are in dependency order, so one
    // pass settles it); an arm that is tied stays where it is.
    let mut tied = vec![false; ops.len()];
    for p in 0..ops.len() {
        let n_arm = arm_index.get(&p).copied().unwrap_or(0);
        tied[p] = matches!(ops[p], Op::Range(_))
            || reads_of(p, n_arm).iter().any(|r| match writer.get(r) {
                Some(&w) => tied[w],
                None => by_range.contains(r),
            });
    }
    // Each free arm with everything it reads; a walk stops at ops already moved, so
    // the whole pass visits every op at most once.
    let mut first = vec![false; ops.len()];
    let mut arms: Vec<usize> = arm_index.keys().copied().filter(|&p| !tied[p]).collect();
    arms.sort_unstable();
    for p in arms {
        first[p] = true;
        let mut stack = vec![p];
        while let Some(q) = stack.pop() {
            let n_arm = arm_index.get(&q).copied().unwrap_or(0);
            for r in reads_of(q, n_arm) {
                if let Some(&w) = writer.get(&r)
                    && !first[w]
                {
                    first[w] = true;
                    stack.push(w);
                }
            }
        }
    }
    let first = &first;
    let pick = |wanted: bool| (0..ops.len()).filter(move |&p| first[p] == wanted);
    pick(true).chain(pick(false)).map(|p| ops[p]).collect()
}

/// The instructions of `list` with everything nested selects among them hold, in
/// program order (nested arms run eagerly inside the taken one).
fn inside(code: &[Instr], arms: &Arms, list: &[usize]) -> Vec<Instr> {
    let mut all: Vec<usize> = list.iter().flat_map(|&j| subtree(arms, j)).collect();
    all.sort_unstable();
    all.into_iter().map(|j| code[j]).collect()
}

/// An arm's instructions as steps.
fn steps(code: Vec<Instr>) -> Vec<Step> {
    step::compile(&code.into_iter().map(Op::One).collect::<Vec<_>>())
}
