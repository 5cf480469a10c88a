//! Levels and ranges: each instruction is placed one level after everything it must
//! follow; instructions of one level and kind whose registers step evenly become one
//! range.

use super::{Kind, Lane, Op, Plan, Range, arity, kind_key, split};
use crate::interp::program::{Instr, Reg};

/// Fewer instructions than this of one kind stay scalar: a range's set-up costs
/// about as much as several scalar dispatches, so short ranges made small models
/// slower (measured: the quarter car's three ranges of two took 200 of its 750
/// instructions per call). Scalar steps that chain through the previous value (see
/// `interp::step`) moved the break-even further: the 10-cell chain took 881
/// instructions per call all scalar against 1129 with ranges of 9 and 10.
pub(super) const MIN_RANGE: usize = 16;

/// How many non-members a range's search steps over in a row before it stops.
const MAX_MISSES: usize = 4;

/// A scheduled step, still over the lowered registers.
#[derive(Clone, Copy, Debug)]
pub(super) enum Item {
    One(Instr),
    Range(Range),
}

/// `code` (no Newton instructions, over `n_regs` registers) as scheduled items.
pub(super) fn items(code: &[Instr], n_regs: usize) -> Vec<Item> {
    let mut deps = Deps::new(n_regs);
    let mut out = Vec::new();
    schedule(code, &mut deps, &mut out);
    out
}

/// A program with Newton blocks: segments between them are scheduled (the blocks are
/// barriers) and registers keep their lowered numbers, since a block's inner code
/// reads them by those; results are copied (or written directly, see [`into_slots`])
/// to fresh registers.
pub(super) fn with_newton(
    code: &[Instr],
    results: &[Reg],
    n_regs: usize,
    next: &mut usize,
) -> Plan {
    // Few results are read where they are; many are copied side by side.
    let gather = results.len() < MIN_RANGE;
    let out = *next;
    if !gather {
        *next += results.len();
    }
    let mut plan = Plan {
        out,
        n_out: results.len(),
        gather: gather.then(|| results.to_vec()),
        ..Plan::default()
    };
    let copies = if gather { &[][..] } else { results };
    let mut deps = Deps::new(n_regs.max(*next));
    let mut segment = Vec::new();
    let mut items = Vec::new();
    let mut flush = |segment: &mut Vec<Instr>, items: &mut Vec<Item>, plan: &mut Plan| {
        schedule(segment, &mut deps, items);
        segment.clear();
        for item in items.drain(..) {
            match item {
                Item::One(ins) => plan.ops.push(Op::One(ins)),
                Item::Range(g) => {
                    plan.ops.push(Op::Range(plan.ranges.len() as u32));
                    plan.ranges.push(g);
                }
            }
        }
    };
    for ins in into_slots(code, copies, out as Reg) {
        if let Instr::Newton { .. } = ins {
            flush(&mut segment, &mut items, &mut plan);
            plan.ops.push(Op::One(ins));
        } else {
            segment.push(ins);
        }
    }
    flush(&mut segment, &mut items, &mut plan);
    plan
}

/// `code` rewritten to leave result `i` in register `out + i`: results are copied
/// there at the end. A block's inner code reads registers by their lowered numbers,
/// so nothing is renamed.
fn into_slots(code: &[Instr], results: &[Reg], out: Reg) -> Vec<Instr> {
    let mut rewritten = code.to_vec();
    rewritten.extend(results.iter().enumerate().map(|(i, &a)| Instr::Copy {
        d: out + i as Reg,
        a,
    }));
    rewritten
}

/// Per register, the latest level that wrote it and the latest that read it, within
/// the current segment (`stamp` tells which segment an entry belongs to).
struct Deps {
    write: Vec<(u32, u32)>,
    read: Vec<(u32, u32)>,
    stamp: u32,
}

impl Deps {
    fn new(n_regs: usize) -> Deps {
        Deps {
            write: vec![(0, 0); n_regs],
            read: vec![(0, 0); n_regs],
            stamp: 0,
        }
    }

    fn get(&self, table: &[(u32, u32)], r: Reg) -> u32 {
        match table[r as usize] {
            (s, level) if s == self.stamp => level,
            _ => 0,
        }
    }
}

/// Levels: an instruction runs one level after everything it must follow (the writers
/// of its sources; the last writer and readers of its destination). Instructions of
/// one level are independent, so they may run in any order.
fn schedule(segment: &[Instr], deps: &mut Deps, out: &mut Vec<Item>) {
    if segment.is_empty() {
        return;
    }
    deps.stamp += 1;
    let mut placed: Vec<(u32, u32, usize)> = Vec::with_capacity(segment.len());
    for (i, &ins) in segment.iter().enumerate() {
        let (kind, d, s) = split(ins);
        let mut level = deps.get(&deps.write, d).max(deps.get(&deps.read, d));
        for &r in &s[..arity(kind)] {
            level = level.max(deps.get(&deps.write, r));
        }
        level += 1;
        for &r in &s[..arity(kind)] {
            let before = deps.get(&deps.read, r);
            deps.read[r as usize] = (deps.stamp, before.max(level));
        }
        deps.write[d as usize] = (deps.stamp, level);
        placed.push((level, kind_key(kind), i));
    }
    placed.sort_unstable();
    let mut start = 0;
    while start < placed.len() {
        let (level, key, _) = placed[start];
        let end = start
            + placed[start..]
                .iter()
                .take_while(|p| p.0 == level && p.1 == key)
                .count();
        let group: Vec<Instr> = placed[start..end].iter().map(|p| segment[p.2]).collect();
        ranges(&group, out);
        start = end;
    }
}

/// Emit `group` (independent instructions of one kind, in program order) as ranges
/// where registers step evenly, one by one elsewhere.
pub(super) fn ranges(group: &[Instr], out: &mut Vec<Item>) {
    let parts: Vec<(Kind, Reg, [Reg; 3])> = group.iter().map(|&i| split(i)).collect();
    // Instructions whose registers step evenly need not be adjacent in the group (a
    // chain's cells may alternate with other instructions of the kind): bucket them
    // by the step from each to the next one of the same kind.
    let mut used = vec![false; parts.len()];
    for i in 0..parts.len() {
        if used[i] {
            continue;
        }
        let members = run_from(&parts, i, &used);
        if members.len() >= MIN_RANGE {
            let (kind, d, s) = parts[i];
            let (_, d1, s1) = parts[members[1]];
            let lane = |a: Reg, b: Reg| Lane {
                start: a,
                step: (b as i64 - a as i64) as i32,
            };
            members.iter().for_each(|&m| used[m] = true);
            out.push(Item::Range(Range {
                kind,
                n: members.len() as u32,
                sliced: false,
                unit: false,
                d: lane(d, d1),
                s: [lane(s[0], s1[0]), lane(s[1], s1[1]), lane(s[2], s1[2])],
            }));
        } else {
            used[i] = true;
            out.push(Item::One(group[i]));
        }
    }
}

/// The longest progression of unused parts starting at `first`: every register steps
/// by what it steps between `first` and the next unused part (in order) of the group.
fn run_from(parts: &[(Kind, Reg, [Reg; 3])], first: usize, used: &[bool]) -> Vec<usize> {
    // Try a few partners for the second member (interleaved progressions, as a
    // chain's two kinds of derivative are) and keep the longest run.
    let candidates = (first + 1..parts.len())
        .filter(|&j| !used[j])
        .take(MAX_MISSES);
    let mut best = vec![first];
    for second in candidates {
        let run = run_with(parts, first, second, used);
        if run.len() > best.len() {
            best = run;
        }
    }
    best
}

/// The progression of unused parts that starts with `first` and `second`.
fn run_with(
    parts: &[(Kind, Reg, [Reg; 3])],
    first: usize,
    second: usize,
    used: &[bool],
) -> Vec<usize> {
    let regs =
        |p: &(Kind, Reg, [Reg; 3])| [p.1 as i64, p.2[0] as i64, p.2[1] as i64, p.2[2] as i64];
    let base = regs(&parts[first]);
    let next = regs(&parts[second]);
    let step: Vec<i64> = base.iter().zip(&next).map(|(a, b)| b - a).collect();
    if step.iter().any(|s| i32::try_from(*s).is_err()) || step[0] == 0 {
        return vec![first];
    }
    let mut members = vec![first, second];
    // Skipping a few others keeps interleaved progressions apart without making the
    // search quadratic.
    let mut misses = 0;
    for j in second + 1..parts.len() {
        if used[j] {
            continue;
        }
        let r = regs(&parts[j]);
        let k = members.len() as i64;
        if (0..4).all(|x| r[x] == base[x] + step[x] * k) {
            members.push(j);
            misses = 0;
        } else {
            misses += 1;
            if misses > MAX_MISSES {
                break;
            }
        }
    }
    members
}
