//! Chaining: scalar ops are reordered so that, where it can, each one reads the value
//! the op just before it wrote, which the executable form then takes from a machine
//! register instead of memory (see `interp::step`).
//!
//! Only independent ops change places: an op moves ahead of another only when neither
//! reads what the other writes and they write different registers, so every op still
//! computes exactly what it did. Ranges and Newton blocks are barriers.

use std::collections::{BTreeSet, HashMap};

use super::{Op, Plan, arity, split};
use crate::interp::program::{Instr, Reg};
use crate::interp::step::reads_previous;

/// Reorder each run of scalar ops in `plan` between barriers.
pub(super) fn chain(plan: &mut Plan) {
    let mut start = 0;
    while start < plan.ops.len() {
        let len = plan.ops[start..]
            .iter()
            .take_while(|op| matches!(op, Op::One(i) if !matches!(i, Instr::Newton { .. })))
            .count();
        if len > 2 {
            let run: Vec<Instr> = (plan.ops[start..start + len].iter())
                .map(|op| match *op {
                    Op::One(ins) => ins,
                    _ => unreachable!("the run holds scalar ops only"),
                })
                .collect();
            for (slot, ins) in plan.ops[start..].iter_mut().zip(order(&run)) {
                *slot = Op::One(ins);
            }
        }
        start += len.max(1);
    }
}

/// `run` in an order that respects every dependency and, among the ops free to go
/// next, takes one reading the previous op's register first, else the earliest.
fn order(run: &[Instr]) -> Vec<Instr> {
    let n = run.len();
    // `after[i]`: the ops that must follow op `i`; `waiting[i]`: how many it follows.
    let mut after: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut waiting = vec![0usize; n];
    let mut writer: HashMap<Reg, usize> = HashMap::new();
    let mut readers: HashMap<Reg, Vec<usize>> = HashMap::new();
    let mut edge = |from: usize, to: usize, after: &mut Vec<Vec<usize>>| {
        if from != to {
            after[from].push(to);
            waiting[to] += 1;
        }
    };
    for (i, &ins) in run.iter().enumerate() {
        let (kind, d, s) = split(ins);
        for &r in &s[..arity(kind)] {
            if let Some(&w) = writer.get(&r) {
                edge(w, i, &mut after);
            }
        }
        if let Some(&w) = writer.get(&d) {
            edge(w, i, &mut after);
        }
        for &reader in readers.get(&d).map_or(&[][..], Vec::as_slice) {
            edge(reader, i, &mut after);
        }
        readers.remove(&d);
        for &r in &s[..arity(kind)] {
            readers.entry(r).or_default().push(i);
        }
        writer.insert(d, i);
    }
    let mut ready: BTreeSet<usize> = (0..n).filter(|&i| waiting[i] == 0).collect();
    let mut out = Vec::with_capacity(n);
    let mut prev: Option<usize> = None;
    while let Some(&first) = ready.first() {
        let next = prev
            .and_then(|p| {
                let d = split(run[p]).1;
                (after[p].iter().copied())
                    .filter(|j| ready.contains(j) && reads_previous(run[*j], d))
                    .min()
            })
            .unwrap_or(first);
        ready.remove(&next);
        out.push(run[next]);
        for &j in &after[next] {
            waiting[j] -= 1;
            if waiting[j] == 0 {
                ready.insert(j);
            }
        }
        prev = Some(next);
    }
    out
}
