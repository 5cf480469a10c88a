//! Executing lowered code on the register buffer: one `match` per instruction, no
//! allocation, no lookups.

use super::newton::{NewtonFailure, NewtonWork};
use super::program::{Block, Instr, call1, call2};

/// The first Newton step that failed during a run of code (its index among Newton
/// steps), and why.
pub(super) type Failure = Option<(u32, NewtonFailure)>;

fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// Run `code`, solving Newton blocks in place. A failed block leaves NaN in its
/// variables (so the runtime's non-finite check stops the run) and is recorded in
/// `failure` if nothing failed before.
pub(super) fn run(
    code: &[Instr],
    r: &mut [f64],
    blocks: &[Block],
    work: &mut [NewtonWork],
    failure: &mut Failure,
) {
    for ins in code {
        if let Instr::Newton { block } = *ins {
            let b = &blocks[block as usize];
            let result = work[b.step as usize].solve(|v, res, jac| {
                for (&reg, &x) in b.vars.iter().zip(v) {
                    r[reg as usize] = x;
                }
                run_straight(&b.inner, r);
                for (out, &reg) in res.iter_mut().zip(&b.residuals) {
                    *out = r[reg as usize];
                }
                for (out, &reg) in jac.iter_mut().zip(&b.jacobian) {
                    *out = r[reg as usize];
                }
            });
            if let Err(e) = result {
                failure.get_or_insert((b.step, e));
            }
        } else {
            exec(*ins, r);
        }
    }
}

/// Run code that holds no Newton instruction (a block's inner code).
pub(super) fn run_straight(code: &[Instr], r: &mut [f64]) {
    for ins in code {
        exec(*ins, r);
    }
}

#[inline(always)]
fn exec(ins: Instr, r: &mut [f64]) {
    match ins {
        Instr::Copy { d, a } => r[d as usize] = r[a as usize],
        Instr::Neg { d, a } => r[d as usize] = -r[a as usize],
        Instr::Not { d, a } => r[d as usize] = truth(r[a as usize] == 0.0),
        Instr::Add { d, a, b } => r[d as usize] = r[a as usize] + r[b as usize],
        Instr::Sub { d, a, b } => r[d as usize] = r[a as usize] - r[b as usize],
        Instr::Mul { d, a, b } => r[d as usize] = r[a as usize] * r[b as usize],
        Instr::Div { d, a, b } => r[d as usize] = r[a as usize] / r[b as usize],
        Instr::Pow { d, a, b } => r[d as usize] = r[a as usize].powf(r[b as usize]),
        Instr::Square { d, a } => r[d as usize] = r[a as usize] * r[a as usize],
        Instr::MulAdd { d, a, b, c } => {
            r[d as usize] = r[a as usize] * r[b as usize] + r[c as usize]
        }
        Instr::MulSub { d, a, b, c } => {
            r[d as usize] = r[a as usize] * r[b as usize] - r[c as usize]
        }
        Instr::NegMulAdd { d, a, b, c } => {
            r[d as usize] = r[c as usize] - r[a as usize] * r[b as usize]
        }
        Instr::Cmp { op, d, a, b } => r[d as usize] = truth(op.eval(r[a as usize], r[b as usize])),
        Instr::And { d, a, b } => {
            r[d as usize] = truth(r[a as usize] != 0.0 && r[b as usize] != 0.0)
        }
        Instr::Or { d, a, b } => {
            r[d as usize] = truth(r[a as usize] != 0.0 || r[b as usize] != 0.0)
        }
        Instr::Call1 { f, d, a } => r[d as usize] = call1(f, r[a as usize]),
        Instr::Call2 { f, d, a, b } => r[d as usize] = call2(f, r[a as usize], r[b as usize]),
        Instr::Select { d, c, a, b } => {
            r[d as usize] = if r[c as usize] != 0.0 {
                r[a as usize]
            } else {
                r[b as usize]
            }
        }
        Instr::Newton { .. } => panic!("a Newton instruction inside a Newton block"),
    }
}
