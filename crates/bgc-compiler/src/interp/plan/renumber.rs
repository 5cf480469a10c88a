//! Fresh, side-by-side registers for a program without Newton blocks: each range
//! writes a block of its own, so the ranges that read it see contiguous sources.
//! A source that steps otherwise is first gathered into a block (or, when it is a
//! value fixed for the run repeated, filled once after setup), and the range then
//! runs over plain slices.
//!
//! Renaming is sound because every register a program reads is either written earlier
//! in the same program or keeps its value between calls (time, states, modes,
//! constants, params, hoisted values): no program reads another's temporaries.

use std::collections::HashMap;

use super::schedule::Item;
use super::{Kind, Lane, Op, Plan, Range, arity, split};
use crate::interp::program::{Instr, Reg};

struct Renamer<'a> {
    /// Lowered register → its new name, for registers this program writes.
    name: HashMap<Reg, Reg>,
    persistent: &'a [bool],
    next: &'a mut usize,
    /// Contiguous copies already made of a lane: (start, step, n) → block.
    blocks: HashMap<(Reg, i32, u32), Reg>,
    plan: Plan,
}

/// Turn scheduled items into a plan with fresh registers from `*next` on.
pub(super) fn renumber(
    items: &[Item],
    results: &[Reg],
    persistent: &[bool],
    next: &mut usize,
) -> Plan {
    let mut r = Renamer {
        name: HashMap::new(),
        persistent,
        next,
        blocks: HashMap::new(),
        plan: Plan::default(),
    };
    for item in items {
        match *item {
            Item::One(ins) => r.one(ins),
            Item::Range(g) => r.range(g),
        }
    }
    r.results(results);
    r.plan
}

impl Renamer<'_> {
    fn fresh(&mut self, n: u32) -> Reg {
        let r = *self.next as Reg;
        *self.next += n as usize;
        r
    }

    fn get(&self, r: Reg) -> Reg {
        self.name.get(&r).copied().unwrap_or(r)
    }

    fn push(&mut self, g: Range) {
        self.plan.ops.push(Op::Range(self.plan.ranges.len() as u32));
        self.plan.ranges.push(g);
    }

    fn one(&mut self, ins: Instr) {
        let (kind, d, s) = split(ins);
        let s = s.map(|r| self.get(r));
        let nd = self.fresh(1);
        self.name.insert(d, nd);
        self.plan.ops.push(Op::One(super::join(kind, nd, s)));
    }

    /// The renamed registers of `lane` over `n` elements, if they still step evenly.
    fn lane(&self, lane: Lane, n: u32) -> Option<Lane> {
        let at = |j: u32| self.get((lane.start as i64 + lane.step as i64 * j as i64) as Reg);
        let start = at(0);
        let step = if n > 1 {
            i32::try_from(at(1) as i64 - start as i64).ok()?
        } else {
            1
        };
        (0..n)
            .all(|j| at(j) as i64 == start as i64 + step as i64 * j as i64)
            .then_some(Lane { start, step })
    }

    /// A block holding `lane`'s `n` values side by side.
    fn dense(&mut self, lane: Lane, n: u32) -> Reg {
        if lane.step == 1 {
            return lane.start;
        }
        let key = (lane.start, lane.step, n);
        if let Some(&b) = self.blocks.get(&key) {
            return b;
        }
        let block = self.fresh(n);
        let fixed = lane.step == 0 && self.persistent.get(lane.start as usize) == Some(&true);
        if fixed {
            self.plan
                .fills
                .push((block as usize, n as usize, lane.start));
        } else {
            self.push(Range {
                kind: Kind::Copy,
                n,
                dense: false,
                d: Lane {
                    start: block,
                    step: 1,
                },
                s: [lane, ZERO, ZERO],
            });
        }
        self.blocks.insert(key, block);
        block
    }

    fn range(&mut self, g: Range) {
        let k = arity(g.kind);
        let mut lanes = [ZERO; 3];
        for (lane, &source) in lanes.iter_mut().zip(&g.s).take(k) {
            match self.lane(source, g.n) {
                Some(l) => *lane = l,
                None => {
                    // The sources no longer step evenly: run it one by one.
                    (0..g.n).for_each(|j| self.one(g.at(j)));
                    return;
                }
            }
        }
        // Kinds without a slice loop, and short ranges (where gathering would cost
        // more than it saves), read their sources wherever they are.
        let sliced = g.n >= DENSE_MIN
            && !matches!(
                g.kind,
                Kind::Not
                    | Kind::Pow
                    | Kind::Cmp(_)
                    | Kind::And
                    | Kind::Or
                    | Kind::Call1(_)
                    | Kind::Call2(_)
                    | Kind::Select
            );
        if sliced {
            for lane in lanes.iter_mut().take(k) {
                *lane = Lane {
                    start: self.dense(*lane, g.n),
                    step: 1,
                };
            }
        }
        let block = self.fresh(g.n);
        for j in 0..g.n {
            let old = (g.d.start as i64 + g.d.step as i64 * j as i64) as Reg;
            self.name.insert(old, block + j);
        }
        self.push(Range {
            kind: g.kind,
            n: g.n,
            dense: sliced,
            d: Lane {
                start: block,
                step: 1,
            },
            s: lanes,
        });
    }

    /// Copy the results into side-by-side registers after everything else, or when
    /// the copies form no range, read them where they are.
    fn results(&mut self, results: &[Reg]) {
        self.plan.n_out = results.len();
        let out = *self.next as Reg;
        let copies: Vec<Instr> = results
            .iter()
            .enumerate()
            .map(|(i, &a)| Instr::Copy {
                d: out + i as Reg,
                a: self.get(a),
            })
            .collect();
        let mut items = Vec::new();
        super::schedule::ranges(&copies, &mut items);
        if items.iter().all(|item| matches!(item, Item::One(_))) {
            self.plan.gather = Some(results.iter().map(|&a| self.get(a)).collect());
            return;
        }
        self.fresh(results.len() as u32);
        self.plan.out = out as usize;
        for item in items {
            match item {
                Item::One(ins) => self.plan.ops.push(Op::One(ins)),
                Item::Range(g) => {
                    let dense =
                        g.d.step == 1 && g.s[0].step == 1 && g.s[0].start + g.n <= g.d.start;
                    self.push(Range { dense, ..g });
                }
            }
        }
    }
}

const ZERO: Lane = Lane { start: 0, step: 0 };

/// Ranges shorter than this keep their sources where they are.
const DENSE_MIN: u32 = 8;
