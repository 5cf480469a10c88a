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

use super::{Arm, Op, Plan, arity, split};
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
    let mut k = 0;
    for op in &plan.ops {
        let Op::One(_) = op else {
            ops.push(*op);
            continue;
        };
        if arms.owner[k].is_none() {
            match (arms.arms.get(&k), code[k]) {
                (Some([then_arm, else_arm]), Instr::Select { d, c, a, b }) if calls(k) => {
                    ops.push(Op::Arm {
                        i: plan.arms.len() as u32,
                        d,
                    });
                    plan.arms.push(Arm {
                        c,
                        then_code: steps(inside(&code, &arms, then_arm)),
                        a,
                        else_code: steps(inside(&code, &arms, else_arm)),
                        b,
                        d,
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
    plan.ops = ops;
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
