//! Select arms computed only when taken. The lowering evaluates both operands of a
//! `Select` (the interpreter has no branches); the generated code moves the
//! instructions that only one arm reads inside that arm's branch, as a hand-written
//! `if` would: the bicycle's road input is a `cos` per wheel that is zero off the
//! bump, most of a run. Each moved instruction keeps its operation and operands, and
//! none has an effect, so the value of every result is unchanged.

use std::collections::HashMap;

use super::order::{NONE, definitions, operands};
use crate::interp::program::{Instr, Reg};

/// Which instructions of a program live inside which select's arm.
pub struct Arms {
    /// Per instruction, the select (innermost) whose arm holds it, if any.
    pub owner: Vec<Option<usize>>,
    /// Per select with a non-empty arm: the instructions of its `then` and `else`
    /// arms, in program order.
    pub arms: HashMap<usize, [Vec<usize>; 2]>,
}

/// The arms of `code`'s selects; `results` are the registers read after the program.
/// `code` has no Newton blocks and writes each register once, before its readers.
pub fn arms(code: &[Instr], results: &[Reg], n_regs: usize) -> Arms {
    let def = definitions(code, n_regs);
    let mut uses = vec![0u32; n_regs];
    for ins in code {
        for r in operands(*ins).into_iter().flatten() {
            uses[r as usize] += 1;
        }
    }
    for &r in results {
        uses[r as usize] += 1;
    }
    let mut owner = vec![None; code.len()];
    let mut arms = HashMap::new();
    // Later selects first, so an earlier select inside a later one's arm ends up
    // owning its own arms (the innermost owner wins).
    for s in (0..code.len()).rev() {
        let Instr::Select { a, b, .. } = code[s] else {
            continue;
        };
        let then_arm = cone(code, &def, &uses, a);
        let else_arm = cone(code, &def, &uses, b);
        if then_arm.is_empty() && else_arm.is_empty() {
            continue;
        }
        for &i in then_arm.iter().chain(&else_arm) {
            owner[i] = Some(s);
        }
        arms.insert(s, [then_arm, else_arm]);
    }
    // An arm lists what its select exclusively reads; instructions a nested select
    // took over are printed by that select, not by this arm.
    for (&s, lists) in arms.iter_mut() {
        for list in lists.iter_mut() {
            list.retain(|&i| owner[i] == Some(s));
        }
    }
    Arms { owner, arms }
}

/// The top-level instructions of `code` in program order, except that selects whose
/// arms call a function come first, with what they read: the quarter car's road
/// `cos` printed after the strut's values kept eight of them live across the call
/// (spilled and reloaded, +10 instructions per RHS on the bump).
pub fn calls_first(code: &[Instr], arms: &Arms, n_regs: usize) -> Vec<usize> {
    let def = definitions(code, n_regs);
    let mut first = vec![false; code.len()];
    let mut stack: Vec<usize> = (arms.arms.keys().copied())
        .filter(|&s| {
            let inside = subtree(arms, s);
            inside
                .iter()
                .any(|&j| matches!(code[j], Instr::Call1 { .. } | Instr::Call2 { .. }))
        })
        .collect();
    while let Some(i) = stack.pop() {
        if first[i] {
            continue;
        }
        first[i] = true;
        for j in subtree(arms, i) {
            for r in operands(code[j]).into_iter().flatten() {
                let k = def[r as usize];
                if k != NONE && arms.owner[k].is_none() && !first[k] {
                    stack.push(k);
                }
            }
        }
    }
    let top = (0..code.len()).filter(|&i| arms.owner[i].is_none());
    let (mut order, rest): (Vec<usize>, Vec<usize>) = top.partition(|&i| first[i]);
    order.extend(rest);
    order
}

/// Select `s` and every instruction printed inside it, nested arms included.
pub fn subtree(arms: &Arms, s: usize) -> Vec<usize> {
    let mut all = vec![s];
    let mut k = 0;
    while k < all.len() {
        if let Some(lists) = arms.arms.get(&all[k]) {
            all.extend(lists.iter().flatten());
        }
        k += 1;
    }
    all
}

/// The instructions whose values reach nothing but `root`'s single read (by the
/// select), in program order: `root`'s own instruction if that read is its only use,
/// then, transitively, each operand all of whose uses lie inside the set.
fn cone(code: &[Instr], def: &[usize], uses: &[u32], root: Reg) -> Vec<usize> {
    let mut inner_uses: HashMap<Reg, u32> = HashMap::new();
    inner_uses.insert(root, 1);
    let mut members = Vec::new();
    let mut stack = vec![root];
    while let Some(r) = stack.pop() {
        let i = def[r as usize];
        if i == NONE || uses[r as usize] != inner_uses[&r] {
            continue;
        }
        members.push(i);
        for op in operands(code[i]).into_iter().flatten() {
            let n = inner_uses.entry(op).or_insert(0);
            *n += 1;
            if *n == uses[op as usize] {
                stack.push(op);
            }
        }
    }
    members.sort_unstable();
    members
}

#[cfg(test)]
mod tests {
    use super::*;

    // Registers 0 and 1 are inputs (no instruction writes them).
    fn program() -> Vec<Instr> {
        vec![
            Instr::Call1 {
                f: crate::ode::Func::Cos,
                d: 2,
                a: 0,
            },
            Instr::Mul { d: 3, a: 2, b: 1 },
            Instr::Neg { d: 4, a: 1 },
            Instr::Select {
                d: 5,
                c: 0,
                a: 3,
                b: 4,
            },
            Instr::Add { d: 6, a: 5, b: 4 },
        ]
    }

    #[test]
    fn an_arm_holds_what_only_it_reads() {
        let arms = arms(&program(), &[6], 7);
        // cos and the product feed only the `then` arm; the negation is also read
        // after the select, so it stays outside.
        assert_eq!(arms.arms[&3], [vec![0, 1], vec![]]);
        assert_eq!(arms.owner, vec![Some(3), Some(3), None, None, None]);
    }

    #[test]
    fn a_select_that_calls_comes_first_with_what_it_reads() {
        // 0 is unrelated to the select (4), whose `then` arm calls cos (1, 2) and whose
        // `else` arm (3) is a negation; 5 reads both.
        let code = vec![
            Instr::Add { d: 7, a: 1, b: 1 },
            Instr::Call1 {
                f: crate::ode::Func::Cos,
                d: 2,
                a: 0,
            },
            Instr::Mul { d: 3, a: 2, b: 1 },
            Instr::Neg { d: 4, a: 1 },
            Instr::Select {
                d: 5,
                c: 0,
                a: 3,
                b: 4,
            },
            Instr::Add { d: 6, a: 5, b: 7 },
        ];
        let arms = arms(&code, &[6], 8);
        assert_eq!(arms.arms[&4], [vec![1, 2], vec![3]]);
        assert_eq!(calls_first(&code, &arms, 8), vec![4, 0, 5]);
        // Without the call the program order stays.
        let mut plain = code.clone();
        plain[1] = Instr::Neg { d: 2, a: 0 };
        let arms = super::arms(&plain, &[6], 8);
        assert_eq!(calls_first(&plain, &arms, 8), vec![0, 4, 5]);
    }

    #[test]
    fn a_value_that_is_also_a_result_stays_outside() {
        let arms = arms(&program(), &[6, 3], 7);
        assert!(arms.arms.is_empty());
        assert!(arms.owner.iter().all(Option::is_none));
    }

    #[test]
    fn a_select_inside_an_arm_owns_its_own_arms() {
        let mut code = program();
        // Select 5 now only feeds the `then` arm of an outer select 7.
        code.pop();
        code.push(Instr::Neg { d: 6, a: 1 });
        code.push(Instr::Select {
            d: 7,
            c: 1,
            a: 5,
            b: 6,
        });
        let arms = arms(&code, &[7], 8);
        assert_eq!(arms.arms[&3], [vec![0, 1], vec![2]]);
        assert_eq!(arms.arms[&5], [vec![3], vec![4]]);
        assert_eq!(
            arms.owner,
            vec![Some(3), Some(3), Some(3), Some(5), Some(5), None]
        );
    }
}
