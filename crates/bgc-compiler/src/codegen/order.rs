//! The order a straight-line program is printed in: demand order (each result's
//! instructions just before its store), and the registers instructions read and write.

use crate::interp::program::{Instr, Reg};

/// Marks a register no instruction of the program writes (an input: a param, state,
/// constant, …).
pub const NONE: usize = usize::MAX;

/// Per register, the index of the instruction writing it, or [`NONE`].
pub fn definitions(code: &[Instr], n_regs: usize) -> Vec<usize> {
    let mut def = vec![NONE; n_regs];
    for (i, ins) in code.iter().enumerate() {
        def[dest(*ins) as usize] = i;
    }
    def
}

/// One line of a streamed program: an instruction (by index) or a result's store.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Item {
    Instr(usize),
    Store(usize),
}

/// Instructions in the order the results ask for them, each store right after the
/// last instruction its value needs; instructions no result reads come at the end in
/// their own order. `code` has no Newton blocks and writes each register once.
pub fn demand_order(code: &[Instr], results: &[Reg], n_regs: usize) -> Vec<Item> {
    let def = definitions(code, n_regs);
    let mut done = vec![false; code.len()];
    let mut order = Vec::with_capacity(code.len() + results.len());
    // (instruction, operands already pushed): an explicit stack, since a chain's
    // dependencies run as deep as the chain is long.
    let mut stack: Vec<(usize, bool)> = Vec::new();
    for (k, &r) in results.iter().enumerate() {
        if let Some(&i) = def.get(r as usize).filter(|&&i| i != NONE) {
            stack.push((i, false));
        }
        while let Some((i, expanded)) = stack.pop() {
            if done[i] {
                continue;
            }
            if expanded {
                done[i] = true;
                order.push(Item::Instr(i));
                continue;
            }
            stack.push((i, true));
            // Reversed, so the first operand's instructions come first.
            for a in operands(code[i]).into_iter().flatten().rev() {
                let j = def[a as usize];
                if j != NONE && !done[j] {
                    stack.push((j, false));
                }
            }
        }
        order.push(Item::Store(k));
    }
    order.extend((0..code.len()).filter(|&i| !done[i]).map(Item::Instr));
    order
}

/// The register an instruction writes (not for `Newton`, a compiler bug here).
pub fn dest(ins: Instr) -> Reg {
    match ins {
        Instr::Copy { d, .. }
        | Instr::Neg { d, .. }
        | Instr::Not { d, .. }
        | Instr::Add { d, .. }
        | Instr::Sub { d, .. }
        | Instr::Mul { d, .. }
        | Instr::Div { d, .. }
        | Instr::Pow { d, .. }
        | Instr::Square { d, .. }
        | Instr::MulAdd { d, .. }
        | Instr::MulSub { d, .. }
        | Instr::NegMulAdd { d, .. }
        | Instr::Cmp { d, .. }
        | Instr::And { d, .. }
        | Instr::Or { d, .. }
        | Instr::Call1 { d, .. }
        | Instr::Call2 { d, .. }
        | Instr::Select { d, .. } => d,
        Instr::Newton { .. } => panic!("a Newton instruction has no destination"),
    }
}

/// The registers an instruction reads.
pub fn operands(ins: Instr) -> [Option<Reg>; 3] {
    match ins {
        Instr::Copy { a, .. }
        | Instr::Neg { a, .. }
        | Instr::Not { a, .. }
        | Instr::Square { a, .. }
        | Instr::Call1 { a, .. } => [Some(a), None, None],
        Instr::Add { a, b, .. }
        | Instr::Sub { a, b, .. }
        | Instr::Mul { a, b, .. }
        | Instr::Div { a, b, .. }
        | Instr::Pow { a, b, .. }
        | Instr::Cmp { a, b, .. }
        | Instr::And { a, b, .. }
        | Instr::Or { a, b, .. }
        | Instr::Call2 { a, b, .. } => [Some(a), Some(b), None],
        Instr::MulAdd { a, b, c, .. }
        | Instr::MulSub { a, b, c, .. }
        | Instr::NegMulAdd { a, b, c, .. } => [Some(a), Some(b), Some(c)],
        Instr::Select { c, a, b, .. } => [Some(c), Some(a), Some(b)],
        Instr::Newton { .. } => [None, None, None],
    }
}
