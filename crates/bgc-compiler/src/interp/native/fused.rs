//! Fusing a plan's consecutive range loops into one loop: a chain's cells are
//! scheduled by kind (all divisions, then all subtractions, …), so each range would
//! stream its operands and results through memory; fused, one trip computes every
//! range's element for a cell and the next range reads it from a machine register.
//!
//! Element `j` of member `m` runs at iteration `j + delay[m]`, members in plan order
//! within an iteration. The delays are the least that keep every dependency of the
//! plan order (a read after the write it reads, a write after the reads of the value
//! it replaces), so each element still computes exactly what it did: a cell reading
//! its right-hand neighbour's value runs one iteration behind the range that writes
//! it. Scalar ops among the ranges run before or after the loop, where their
//! dependencies put them.

use crate::interp::plan::{Lane, Op, Plan, Range, arity, split};
use crate::interp::program::{Instr, Reg};

/// What a fused loop holds, in plan order.
#[derive(Clone, Copy, Debug)]
pub(super) enum Member {
    Range(Range),
    /// A scalar op, run once (its iteration is outside the loop's).
    One(Instr),
}

impl Member {
    fn len(&self) -> u32 {
        match self {
            Member::Range(g) => g.n,
            Member::One(_) => 1,
        }
    }

    /// Element `j`'s instruction.
    pub fn at(&self, j: u32) -> Instr {
        match self {
            Member::Range(g) => g.at(j),
            Member::One(ins) => *ins,
        }
    }
}

/// Consecutive ops of a plan as one loop with a prologue and an epilogue.
#[derive(Clone, Debug)]
pub(super) struct Fused {
    pub members: Vec<Member>,
    /// The iteration of each member's element 0.
    pub delay: Vec<u32>,
    /// The loop runs iterations `lo..hi`, where every range member is active and no
    /// scalar member is; the others are emitted one instruction at a time.
    pub lo: u32,
    pub hi: u32,
    /// One past the last iteration of any member.
    pub end: u32,
    /// Per member and source lane, `(producer, lag)` where throughout the loop the
    /// lane reads the value member `producer` wrote `lag` iterations earlier (`lag` 0:
    /// earlier in the same iteration).
    pub feeds: Vec<[Option<(usize, u32)>; 3]>,
}

impl Fused {
    /// The instructions of iteration `i`, in order, outside the loop.
    pub fn iteration(&self, i: u32) -> impl Iterator<Item = Instr> + '_ {
        (self.members.iter().zip(&self.delay)).filter_map(move |(m, &d)| {
            let j = i.checked_sub(d)?;
            (j < m.len()).then(|| m.at(j))
        })
    }
}

impl Fused {
    /// Whether no code needs member `m`'s values in the buffer, given that the loop
    /// runs iterations `lo..=last` in trips of `trip`: its registers are not `keep`
    /// ones, the group's members are the only readers (`total` counts the plan's reads
    /// of each register), each read in the loop comes through [`Fused::feeds`], and
    /// each after it is of the last trip's values, which go on in machine registers.
    pub fn unread(&self, m: usize, last: u32, trip: u32, keep: &[bool], total: &[u32]) -> bool {
        let Member::Range(g) = self.members[m] else {
            return false;
        };
        let (start, step) = (i64::from(g.d.start), i64::from(g.d.step));
        if step == 0 {
            return false;
        }
        let element = |r: Reg| {
            let off = i64::from(r) - start;
            let j = off / step;
            (off % step == 0 && (0..i64::from(g.n)).contains(&j)).then_some(j as u32)
        };
        let in_loop = |it: u32| (self.lo..=last).contains(&it);
        let mut in_group = vec![0u32; g.n as usize];
        for (b, member) in self.members.iter().enumerate() {
            for jb in 0..member.len() {
                for (k, r) in registers(member, jb).1.enumerate() {
                    let Some(ja) = element(r) else { continue };
                    in_group[ja as usize] += 1;
                    let (read_at, written_at) = (jb + self.delay[b], ja + self.delay[m]);
                    if matches!(member, Member::Range(_)) && in_loop(read_at) {
                        if !matches!(self.feeds[b][k], Some((a, _)) if a == m) {
                            return false;
                        }
                    } else if in_loop(written_at) && written_at + trip <= last {
                        return false;
                    }
                }
            }
        }
        (0..g.n).all(|j| {
            let r = (start + step * i64::from(j)) as usize;
            !keep[r] && total[r] == in_group[j as usize]
        })
    }
}

/// The most ops a fused loop takes (its schedule is quadratic in them).
const MAX_MEMBERS: usize = 24;

/// The fused loop starting at `plan.ops[from]`, with the number of ops it covers, when
/// one of at least two ranges is worth it. `min_len` is the least number of
/// iterations the loop must run, `lag_limit` the longest lag [`Fused::feeds`] records.
/// `writer` is scratch space of one entry per register, all `u64::MAX` (and left so),
/// kept by the caller for the whole plan: allocated here, it cost a buffer's worth
/// of writes per range.
pub(super) fn fuse_from(
    plan: &Plan,
    from: usize,
    min_len: u32,
    lag_limit: u32,
    writer: &mut [u64],
) -> Option<(Fused, usize)> {
    let first = match plan.ops[from] {
        Op::Range(i) => plan.ranges[i as usize],
        _ => return None,
    };
    let close = |g: &Range| g.n >= min_len && g.n.abs_diff(first.n) <= 8;
    let mut members = Vec::new();
    for op in &plan.ops[from..] {
        let member = match *op {
            Op::Range(i) if close(&plan.ranges[i as usize]) => {
                Member::Range(plan.ranges[i as usize])
            }
            Op::One(ins) if !matches!(ins, Instr::Newton { .. }) => Member::One(ins),
            _ => break,
        };
        members.push(member);
        if members.len() == MAX_MEMBERS {
            break;
        }
    }
    // Scalars after the last range gain nothing from the loop.
    while matches!(members.last(), Some(Member::One(_))) {
        members.pop();
    }
    while members
        .iter()
        .filter(|m| matches!(m, Member::Range(_)))
        .count()
        >= 2
    {
        if let Some(fused) = schedule(&members, min_len, lag_limit, writer) {
            let n = fused.members.len();
            return Some((fused, n));
        }
        members.pop();
        while matches!(members.last(), Some(Member::One(_))) {
            members.pop();
        }
    }
    None
}

/// The registers element `j` of `m` writes and reads.
fn registers(m: &Member, j: u32) -> (Reg, impl Iterator<Item = Reg>) {
    let (kind, d, s) = split(m.at(j));
    (d, s.into_iter().take(arity(kind)))
}

/// The schedule of `members`, or `None` when a register is written twice, the loop
/// would run fewer than `min_len` iterations, or the scalars cannot be kept out of it.
/// `writer` is scratch space of one entry per register, all `u64::MAX`, and is left so.
fn schedule(members: &[Member], min_len: u32, lag_limit: u32, writer: &mut [u64]) -> Option<Fused> {
    let pack = |m: usize, j: u32| (m as u64) << 32 | u64::from(j);
    let mut written = Vec::new();
    let mut twice = false;
    for (m, member) in members.iter().enumerate() {
        for j in 0..member.len() {
            let d = registers(member, j).0 as usize;
            if writer[d] != u64::MAX {
                twice = true;
            }
            writer[d] = pack(m, j);
            written.push(d);
        }
    }
    let result = (!twice)
        .then(|| constraints(members, writer))
        .and_then(|need| place(members, &need, min_len))
        .map(|(delay, lo, hi, end)| {
            let feeds = feeds(members, &delay, (lo, hi), lag_limit);
            Fused {
                members: members.to_vec(),
                delay,
                lo,
                hi,
                end,
                feeds,
            }
        });
    for d in written {
        writer[d] = u64::MAX;
    }
    result
}

/// `need[a][b]` (for `a < b`): the least `delay[b] − delay[a]` that keeps every
/// dependency between the two, or `None` where there is none.
fn constraints(members: &[Member], writer: &[u64]) -> Vec<Vec<Option<i64>>> {
    let n = members.len();
    let mut need = vec![vec![None::<i64>; n]; n];
    let mut at_least = |a: usize, b: usize, c: i64| {
        let slot = &mut need[a][b];
        *slot = Some(slot.map_or(c, |old| old.max(c)));
    };
    for (b, member) in members.iter().enumerate() {
        for j in 0..member.len() {
            for r in registers(member, j).1 {
                let w = writer[r as usize];
                if w == u64::MAX {
                    continue;
                }
                let (a, k) = ((w >> 32) as usize, i64::from(w as u32));
                let j = i64::from(j);
                match a.cmp(&b) {
                    // Element j of b reads what element k of a wrote: k must run first.
                    std::cmp::Ordering::Less => at_least(a, b, k - j),
                    // b reads the value a later member replaces: j must run first.
                    std::cmp::Ordering::Greater => at_least(b, a, j - k),
                    // Within one member the order of its elements is kept.
                    std::cmp::Ordering::Equal => {}
                }
            }
        }
    }
    need
}

/// The least delays meeting `need` that keep scalars out of the loop, with the loop's
/// iterations `lo..hi` and the end of the last; `None` when the loop would be shorter
/// than `min_len`.
fn place(
    members: &[Member],
    need: &[Vec<Option<i64>>],
    min_len: u32,
) -> Option<(Vec<u32>, u32, u32, u32)> {
    let n = members.len();
    let mut floor = vec![0i64; n];
    for _round in 0..4 {
        let mut delay = vec![0i64; n];
        for b in 0..n {
            delay[b] = (0..b)
                .filter_map(|a| need[a][b].map(|c| delay[a] + c))
                .fold(floor[b], i64::max);
        }
        let ranges = || (0..n).filter(|&m| matches!(members[m], Member::Range(_)));
        let lo = ranges().map(|m| delay[m]).max()?;
        let hi = ranges()
            .map(|m| delay[m] + i64::from(members[m].len()))
            .min()?;
        if hi - lo < i64::from(min_len) {
            return None;
        }
        let inside: Vec<usize> = (0..n)
            .filter(|&m| matches!(members[m], Member::One(_)) && (lo..hi).contains(&delay[m]))
            .collect();
        if inside.is_empty() {
            let end = (0..n)
                .map(|m| delay[m] + i64::from(members[m].len()))
                .max()?;
            let to_u32 = |v: i64| u32::try_from(v).ok();
            let delay: Option<Vec<u32>> = delay.iter().map(|&d| to_u32(d)).collect();
            return Some((delay?, to_u32(lo)?, to_u32(hi)?, to_u32(end)?));
        }
        // A scalar the loop would have to run in one of its trips goes after it.
        for m in inside {
            floor[m] = hi;
        }
    }
    None
}

/// [`Fused::feeds`]: the lanes that read, at every loop iteration, a value a member
/// wrote at most `lag_limit` iterations before.
fn feeds(
    members: &[Member],
    delay: &[u32],
    (lo, hi): (u32, u32),
    lag_limit: u32,
) -> Vec<[Option<(usize, u32)>; 3]> {
    let dests: Vec<Option<(Lane, u32)>> = (members.iter())
        .map(|m| match m {
            Member::Range(g) => Some((g.d, g.n)),
            Member::One(_) => None,
        })
        .collect();
    let (lo, hi) = (i64::from(lo), i64::from(hi));
    (members.iter().enumerate())
        .map(|(b, m)| {
            let mut out = [None; 3];
            let Member::Range(g) = m else { return out };
            let d_b = i64::from(delay[b]);
            for (slot, l) in out.iter_mut().zip(&g.s[..arity(g.kind)]) {
                *slot = (dests.iter().enumerate()).find_map(|(a, dest)| {
                    let (dl, n_a) = (*dest)?;
                    if dl.step != l.step || dl.step == 0 {
                        return None;
                    }
                    let offset = i64::from(l.start) - i64::from(dl.start);
                    let step = i64::from(dl.step);
                    if offset % step != 0 {
                        return None;
                    }
                    // Element j of b reads element j + c of a, for every j the loop runs.
                    let c = offset / step;
                    let (j0, j1) = (lo - d_b, hi - 1 - d_b);
                    if j0 + c < 0 || j1 + c >= i64::from(n_a) {
                        return None;
                    }
                    let lag = d_b - i64::from(delay[a]) - c;
                    let before = lag > 0 || (lag == 0 && a < b);
                    (before && lag <= i64::from(lag_limit)).then_some((a, lag as u32))
                });
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{Fused, Member, fuse_from};
    use crate::interp::plan::{Kind, Lane, Op, Plan, Range};
    use crate::interp::program::Instr;

    const N: u32 = 40;

    fn lane(start: u32, step: i32) -> Lane {
        Lane { start, step }
    }

    /// `kind` over `N` elements: destination lane `d`, sources `s`.
    fn range(kind: Kind, d: Lane, s: [Lane; 3]) -> Range {
        Range {
            kind,
            n: N,
            sliced: false,
            unit: false,
            d,
            s,
        }
        .with_slicing()
    }

    fn plan(members: &[Member]) -> Plan {
        let mut plan = Plan::default();
        for m in members {
            match *m {
                Member::Range(g) => {
                    plan.ops.push(Op::Range(plan.ranges.len() as u32));
                    plan.ranges.push(g);
                }
                Member::One(ins) => plan.ops.push(Op::One(ins)),
            }
        }
        plan
    }

    const NONE: Lane = Lane { start: 0, step: 0 };

    /// The fused loop from the first of `members`, over 400 registers.
    fn fuse(members: &[Member]) -> Option<(Fused, usize)> {
        fuse_from(&plan(members), 0, 16, 4, &mut vec![u64::MAX; 400])
    }

    /// A chain's pattern: `b[j] = a[j] − a[j + 1]` reads the next cell's value, so b
    /// runs one iteration behind a, and takes a[j] from the previous iteration.
    #[test]
    fn a_read_of_the_next_element_delays_the_reader_by_one() {
        let a = range(Kind::Div, lane(100, 1), [lane(10, 1), lane(1, 0), NONE]);
        let b = Range {
            n: N - 1,
            ..range(Kind::Sub, lane(200, 1), [lane(100, 1), lane(101, 1), NONE])
        };
        let (f, n) = fuse_from(
            &plan(&[Member::Range(a), Member::Range(b)]),
            0,
            16,
            4,
            &mut vec![u64::MAX; 400],
        )
        .expect("fused");
        assert_eq!(n, 2);
        assert_eq!(f.delay, vec![0, 1]);
        assert_eq!((f.lo, f.hi, f.end), (1, N, N));
        assert_eq!(f.feeds[1][..2], [Some((0, 1)), Some((0, 0))]);
    }

    /// `a[j]` reads the register `b` writes at element `j − 1`: b's element must come
    /// after that read, one iteration later.
    #[test]
    fn a_write_over_a_value_still_to_be_read_waits_for_the_read() {
        let a = range(Kind::Copy, lane(100, 1), [lane(199, 1), NONE, NONE]);
        let b = range(Kind::Copy, lane(200, 1), [lane(10, 1), NONE, NONE]);
        let (f, _) = fuse_from(
            &plan(&[Member::Range(a), Member::Range(b)]),
            0,
            16,
            4,
            &mut vec![u64::MAX; 400],
        )
        .expect("fused");
        assert_eq!(f.delay, vec![0, 1]);
        assert_eq!(f.feeds[0][0], None, "a reads the value before b's write");
    }

    #[test]
    fn ranges_writing_the_same_registers_are_not_fused() {
        let a = range(Kind::Copy, lane(100, 1), [lane(10, 1), NONE, NONE]);
        let b = range(Kind::Copy, lane(100, 1), [lane(60, 1), NONE, NONE]);
        assert!(
            fuse_from(
                &plan(&[Member::Range(a), Member::Range(b)]),
                0,
                16,
                4,
                &mut vec![u64::MAX; 400]
            )
            .is_none()
        );
    }

    /// A scalar reading a's last element would fall inside the loop: it goes after it,
    /// and so does the range reading the scalar.
    #[test]
    fn a_scalar_the_loop_would_hold_goes_after_it() {
        let a = range(Kind::Neg, lane(100, 1), [lane(10, 1), NONE, NONE]);
        let one = Instr::Neg {
            d: 300,
            a: 100 + N - 3,
        };
        let b = range(Kind::Neg, lane(200, 1), [lane(100, 1), NONE, NONE]);
        let members = [Member::Range(a), Member::One(one), Member::Range(b)];
        let (f, n) = fuse(&members).expect("fused");
        assert_eq!(n, 3);
        assert!(f.delay[1] >= f.hi, "{:?} in {}..{}", f.delay, f.lo, f.hi);
        assert_eq!(f.iteration(f.delay[1]).filter(|i| *i == one).count(), 1);
    }
}
