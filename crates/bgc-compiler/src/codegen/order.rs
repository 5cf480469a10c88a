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

/// How far ahead (in printed lines) a division looks for a partner.
const PAIR_WINDOW: usize = 32;

/// One line of a printed program.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Line {
    Instr(usize),
    /// Two divisions printed together, their quotients stored side by side in the
    /// model's `pairs` scratch ([`plan`]).
    Pair(usize, usize),
    Store(usize),
}

/// The lines of a program printed in `order`, leaving out the instructions `skip`
/// marks (they are printed elsewhere, inside a select's arm). With `pair`, each
/// division takes as its partner the next division within [`PAIR_WINDOW`] whose
/// operands are ready, hoisted beside it: their adjacent stores to `pairs` are a seed
/// LLVM's SLP vectorizer packs into one two-lane `divpd`, where the store splitting
/// of large programs ([`super::code`]) leaves it no other. The hand-written chain's
/// loop is vectorised that way; a division's throughput bounds the chain's RHS.
pub fn plan(code: &[Instr], order: &[Item], skip: &[bool], n_regs: usize, pair: bool) -> Vec<Line> {
    let def = definitions(code, n_regs);
    let items: Vec<Item> = order
        .iter()
        .copied()
        .filter(|item| !matches!(item, Item::Instr(i) if skip[*i]))
        .collect();
    let mut printed = vec![false; code.len()];
    let mut lines = Vec::with_capacity(items.len());
    for (pos, item) in items.iter().enumerate() {
        let i = match *item {
            Item::Store(k) => {
                lines.push(Line::Store(k));
                continue;
            }
            Item::Instr(i) if printed[i] => continue,
            Item::Instr(i) => i,
        };
        // Marked printed only after the search: a partner that reads `i` could not
        // share its instruction.
        let ready = |printed: &[bool], j: usize| {
            operands(code[j])
                .into_iter()
                .flatten()
                .all(|r| def[r as usize] == NONE || printed[def[r as usize]])
        };
        let partner = (pair && is_div(code[i]))
            .then(|| {
                items[pos + 1..]
                    .iter()
                    .take(PAIR_WINDOW)
                    .find_map(|next| match *next {
                        Item::Instr(j) if !printed[j] && is_div(code[j]) && ready(&printed, j) => {
                            Some(j)
                        }
                        _ => None,
                    })
            })
            .flatten();
        printed[i] = true;
        match partner {
            Some(j) => {
                printed[j] = true;
                lines.push(Line::Pair(i, j));
            }
            None => lines.push(Line::Instr(i)),
        }
    }
    lines
}

fn is_div(ins: Instr) -> bool {
    matches!(ins, Instr::Div { .. })
}

#[cfg(test)]
mod tests {
    use super::*;

    // Registers 0..=2 are inputs; 3 = 0/1, 4 = 3/1 (needs 3), 5 = 2/1, 6 = 4 + 5.
    fn program() -> Vec<Instr> {
        vec![
            Instr::Div { d: 3, a: 0, b: 1 },
            Instr::Div { d: 4, a: 3, b: 1 },
            Instr::Div { d: 5, a: 2, b: 1 },
            Instr::Add { d: 6, a: 4, b: 5 },
        ]
    }

    fn in_order(n: usize) -> Vec<Item> {
        (0..n).map(Item::Instr).chain([Item::Store(0)]).collect()
    }

    #[test]
    fn a_division_pairs_with_the_next_one_whose_operands_are_ready() {
        let code = program();
        let lines = plan(&code, &in_order(4), &[false; 4], 7, true);
        // 4 = 3/1 needs the first quotient, so the first pairs with 5 = 2/1.
        let expected = [
            Line::Pair(0, 2),
            Line::Instr(1),
            Line::Instr(3),
            Line::Store(0),
        ];
        assert_eq!(lines, expected);
    }

    #[test]
    fn without_pairing_or_with_skips_the_order_is_kept() {
        let code = program();
        let order = in_order(4);
        let plain = plan(&code, &order, &[false; 4], 7, false);
        let expected: Vec<Line> = (0..4).map(Line::Instr).chain([Line::Store(0)]).collect();
        assert_eq!(plain, expected);
        let skipped = plan(&code, &order, &[false, false, true, false], 7, true);
        // With 5 = 2/1 left out (printed elsewhere), the first has no partner.
        let expected = [
            Line::Instr(0),
            Line::Instr(1),
            Line::Instr(3),
            Line::Store(0),
        ];
        assert_eq!(skipped, expected);
    }
}
