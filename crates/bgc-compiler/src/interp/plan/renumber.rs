//! Fresh registers for a program without Newton blocks: each range writes a block of
//! its own, so the ranges that read it see evenly stepping sources, and a value that
//! is one of the program's results is written straight into its slot of the result
//! block. Ranges read their sources where they lie, by slices, whatever their step;
//! a source that steps backwards is first gathered into a block (or, when it is a
//! value fixed for the run repeated, filled once after setup).
//!
//! Renaming is sound because every register a program reads is either written earlier
//! in the same program or keeps its value between calls (time, states, modes,
//! constants, params, hoisted values): no program reads another's temporaries.

use std::collections::HashMap;

use super::schedule::Item;
use super::{Kind, Lane, Layout, Op, Plan, Range, arity, split};
use crate::interp::program::{Instr, Reg};

struct Renamer<'a> {
    /// Lowered register → its new name, for registers this program writes.
    name: HashMap<Reg, Reg>,
    /// Lowered register → the result slot it is written into (registers written once
    /// whose value is a result; the first such result when it is repeated).
    slot: HashMap<Reg, Reg>,
    /// The first register of the result block.
    out: Reg,
    persistent: &'a [bool],
    next: &'a mut usize,
    /// Contiguous copies already made of a lane: (start, step, n) → block.
    blocks: HashMap<(Reg, i32, u32), Reg>,
    plan: Plan,
}

/// Turn scheduled items into a plan with fresh registers from `*next` on.
/// Results are written in place where that keeps every range's sources stepping
/// evenly; when it does not (fewer ops without), they are copied at the end instead.
pub(super) fn renumber(
    items: &[Item],
    results: &[Reg],
    persistent: &[bool],
    states: &[Reg],
    next: &mut usize,
) -> Plan {
    let start = *next;
    let in_place = renumber_with(items, results, persistent, states, next, true);
    let mut copied_next = start;
    let copied = renumber_with(items, results, persistent, states, &mut copied_next, false);
    if copied.ops.len() < in_place.ops.len() {
        *next = copied_next;
        return copied;
    }
    in_place
}

fn renumber_with(
    items: &[Item],
    results: &[Reg],
    persistent: &[bool],
    states: &[Reg],
    next: &mut usize,
    in_place: bool,
) -> Plan {
    let out = *next as Reg;
    *next += results.len();
    let slot = if in_place {
        result_slots(items, results)
    } else {
        HashMap::new()
    };
    let out_layout = if in_place {
        interleaving(items, |r| slot.get(&r).copied(), results.len())
    } else {
        Layout::default()
    };
    let mut name = HashMap::new();
    let mut plan = Plan {
        n_out: results.len(),
        out_layout,
        ..Plan::default()
    };
    let index: HashMap<Reg, Reg> = (states.iter().enumerate())
        .map(|(i, &r)| (r, i as Reg))
        .collect();
    let state_layout = reading_interleaving(items, |r| index.get(&r).copied(), states.len());
    if state_layout.k > 1 {
        let block = *next;
        *next += states.len();
        for (i, &r) in states.iter().enumerate() {
            name.insert(r, (block + state_layout.at(i, states.len())) as Reg);
        }
        plan.states = Some((block, state_layout));
    }
    let mut r = Renamer {
        name,
        slot,
        out,
        persistent,
        next,
        blocks: HashMap::new(),
        plan,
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

/// The interleaving of `n` values (by `index`, the value a register holds, if any)
/// that the ranges' destinations step through, when they all step alike.
fn interleaving(items: &[Item], index: impl Fn(Reg) -> Option<Reg>, n: usize) -> Layout {
    common_step(
        items.iter().filter_map(|item| match item {
            Item::Range(g) => Some((g.d, g.n)),
            Item::One(_) => None,
        }),
        index,
        n,
    )
}

/// The interleaving of `n` values (by `index`) that the ranges' sources step
/// through, when they all step alike.
fn reading_interleaving(items: &[Item], index: impl Fn(Reg) -> Option<Reg>, n: usize) -> Layout {
    common_step(
        items.iter().flat_map(|item| {
            let lanes = match item {
                Item::Range(g) => &g.s[..arity(g.kind)],
                Item::One(_) => &[][..],
            };
            let n = match item {
                Item::Range(g) => g.n,
                Item::One(_) => 0,
            };
            lanes.iter().map(move |&l| (l, n))
        }),
        index,
        n,
    )
}

/// `k` when every lane of `lanes` that covers values (by `index`) steps through them
/// by the same `k > 1` and `k` divides `n`; else in order.
fn common_step(
    lanes: impl Iterator<Item = (Lane, u32)>,
    index: impl Fn(Reg) -> Option<Reg>,
    n: usize,
) -> Layout {
    let mut k = None;
    for (lane, len) in lanes {
        let at = |j: u32| index((lane.start as i64 + lane.step as i64 * j as i64) as Reg);
        let (Some(first), Some(second)) = (at(0), at(1)) else {
            continue;
        };
        let step = second as i64 - first as i64;
        let even =
            (0..len).all(|j| at(j).map(|v| v as i64) == Some(first as i64 + step * j as i64));
        match (even, k) {
            (false, _) => return Layout::default(),
            (true, None) => k = Some(step),
            (true, Some(s)) if s == step => {}
            _ => return Layout::default(),
        }
    }
    match k {
        Some(k) if k > 1 && n.is_multiple_of(k as usize) => Layout { k: k as u32 },
        _ => Layout::default(),
    }
}

/// Per lowered register written exactly once by `items` and named in `results`, the
/// first result slot naming it.
fn result_slots(items: &[Item], results: &[Reg]) -> HashMap<Reg, Reg> {
    let mut writes: HashMap<Reg, u32> = HashMap::new();
    let mut note = |ins: Instr| *writes.entry(split(ins).1).or_default() += 1;
    for item in items {
        match *item {
            Item::One(ins) => note(ins),
            Item::Range(g) => (0..g.n).for_each(|j| note(g.at(j))),
        }
    }
    let mut slot = HashMap::new();
    for (i, &r) in results.iter().enumerate() {
        if writes.get(&r) == Some(&1) {
            slot.entry(r).or_insert(i as Reg);
        }
    }
    slot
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
        let nd = match self.slot.get(&d) {
            Some(&i) => self.position(i),
            None => self.fresh(1),
        };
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

    /// `lane` as a slice loop reads it: where it lies when it steps forwards, else
    /// a block holding its `n` values side by side (a value fixed for the run
    /// repeated is filled once after setup; it then vectorises with the rest).
    fn sliced_lane(&mut self, lane: Lane, n: u32) -> Lane {
        let fixed = lane.step == 0 && self.persistent.get(lane.start as usize) == Some(&true);
        if lane.step > 0 || (lane.step == 0 && !fixed) {
            return lane;
        }
        Lane {
            start: self.dense(lane, n, fixed),
            step: 1,
        }
    }

    /// A block holding `lane`'s `n` values side by side.
    fn dense(&mut self, lane: Lane, n: u32, fixed: bool) -> Reg {
        let key = (lane.start, lane.step, n);
        if let Some(&b) = self.blocks.get(&key) {
            return b;
        }
        let block = self.fresh(n);
        if fixed {
            self.plan
                .fills
                .push((block as usize, n as usize, lane.start));
        } else {
            self.push(Range {
                kind: Kind::Copy,
                n,
                sliced: false,
                unit: false,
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
        // Short ranges read their sources wherever they are: gathering would cost
        // more than it saves.
        if g.n >= DENSE_MIN && super::slice_loop(g.kind) {
            for lane in lanes.iter_mut().take(k) {
                *lane = self.sliced_lane(*lane, g.n);
            }
        }
        let d = self.destination(g);
        let range = Range {
            kind: g.kind,
            n: g.n,
            sliced: false,
            unit: false,
            d,
            s: lanes,
        };
        self.push(range.with_slicing());
    }

    /// Where a range writes: its result slots when every member's value is a result
    /// and the slots step evenly forwards, else a fresh block.
    fn destination(&mut self, g: Range) -> Lane {
        let old = |j: u32| (g.d.start as i64 + g.d.step as i64 * j as i64) as Reg;
        let slots: Option<Vec<Reg>> = (0..g.n)
            .map(|j| self.slot.get(&old(j)).map(|&i| self.position(i)))
            .collect();
        let lane = slots.and_then(|slots| {
            let step = i32::try_from(*slots.get(1)? as i64 - slots[0] as i64).ok()?;
            let even = (slots.iter().enumerate())
                .all(|(j, &s)| s as i64 == slots[0] as i64 + step as i64 * j as i64);
            (step > 0 && even).then_some(Lane {
                start: slots[0],
                step,
            })
        });
        let lane = lane.unwrap_or_else(|| Lane {
            start: self.fresh(g.n),
            step: 1,
        });
        for j in 0..g.n {
            let new = (lane.start as i64 + lane.step as i64 * j as i64) as Reg;
            self.name.insert(old(j), new);
        }
        lane
    }

    /// Copy the results into side-by-side registers after everything else, or when
    /// the copies form no range, read them where they are.
    /// The register of result slot `i`.
    fn position(&self, i: Reg) -> Reg {
        self.out + self.plan.out_layout.at(i as usize, self.plan.n_out) as Reg
    }

    fn results(&mut self, results: &[Reg]) {
        self.plan.n_out = results.len();
        let copies: Vec<Instr> = (results.iter().enumerate())
            .map(|(i, &a)| (self.position(i as Reg), self.get(a)))
            .filter(|(d, a)| d != a)
            .map(|(d, a)| Instr::Copy { d, a })
            .collect();
        let mut items = Vec::new();
        super::schedule::ranges(&copies, &mut items);
        if !items.is_empty() && items.iter().all(|item| matches!(item, Item::One(_))) {
            self.plan.gather = Some(results.iter().map(|&a| self.get(a)).collect());
            return;
        }
        self.plan.out = self.out as usize;
        for item in items {
            match item {
                Item::One(ins) => self.plan.ops.push(Op::One(ins)),
                Item::Range(g) => self.push(g.with_slicing()),
            }
        }
    }
}

const ZERO: Lane = Lane { start: 0, step: 0 };

/// Ranges shorter than this keep their sources where they are.
const DENSE_MIN: u32 = 8;
