//! Range ops as loops over the register buffer: one range at a time, or several
//! fused into one loop (see [`fused`](super::fused)).

use cranelift_codegen::ir::condcodes::IntCC;
use cranelift_codegen::ir::{InstBuilder, MemFlagsData, Value, types};

use super::emit::{Emitter, Home, UNROLL_BY, offset};
use super::fused::{Fused, Member};
use crate::interp::plan::{Lane, Range, arity, slice_loop, split};
use crate::interp::program::Reg;

impl Emitter<'_> {
    /// Range `g` as a loop: one byte offset per distinct lane step, stepping through
    /// the memory each lane is kept in (see [`Place`]); two elements per iteration where
    /// every lane steps by one and the destination overlaps no source
    /// (`Range::unit`), the odd one after. What the loop writes is not known after it.
    pub fn range_loop(&mut self, g: &Range) {
        self.flush_all();
        let lanes: Vec<Lane> = std::iter::once(g.d)
            .chain(g.s[..arity(g.kind)].iter().copied())
            .collect();
        let Some(places) = lanes
            .iter()
            .map(|&l| self.place(l, g.n))
            .collect::<Option<Vec<_>>>()
        else {
            // A lane partly in the buffer and partly in `x` or `out`: one at a time.
            return (0..g.n).for_each(|j| self.instr(g.at(j)));
        };
        // Lanes that read one value throughout (a repeated register, or a fill block of
        // copies of one) are read once, before the loop, instead of once per element.
        let fixed: Vec<Option<Reg>> = (lanes[1..].iter()).map(|&l| self.invariant(l, g)).collect();
        let contiguous = (places.iter().zip(std::iter::once(&None).chain(&fixed)))
            .all(|(p, f)| f.is_some() || p.step == 1);
        let width: u32 = if g.unit && slice_loop(g.kind) && contiguous {
            2
        } else {
            1
        };
        let (ty, flags) = match width {
            2 => (types::F64X2, MemFlagsData::new().with_notrap()),
            _ => (types::F64, MemFlagsData::trusted()),
        };
        let mut steps: Vec<i64> = places.iter().map(|p| p.step).filter(|&s| s != 0).collect();
        steps.sort_unstable();
        steps.dedup();
        let Some(&counter) = steps.first() else {
            // Every lane repeats one register: nothing to step through.
            return (0..g.n).for_each(|j| self.instr(g.at(j)));
        };
        // Each trip does UNROLL_BY groups of `width` elements: the loop's own
        // instructions (offset, compare, branch, and the copy Cranelift adds on the back
        // edge) would otherwise cost as much as the work.
        let per_trip = width * UNROLL_BY;
        let trips = g.n / per_trip;
        let stride = |step: i64| step * 8 * i64::from(per_trip);
        let invariant: Vec<Option<Value>> = (fixed.iter())
            .map(|&reg| {
                let v = self.get(reg?);
                Some(if width == 2 {
                    self.b.ins().splat(ty, v)
                } else {
                    v
                })
            })
            .collect();
        let (body, exit) = (self.b.create_block(), self.b.create_block());
        let offsets: Vec<Value> = (steps.iter())
            .map(|_| self.b.append_block_param(body, types::I64))
            .collect();
        let zero = self.b.ins().iconst(types::I64, 0);
        let start: Vec<_> = steps.iter().map(|_| zero.into()).collect();
        self.b.ins().jump(body, &start);
        self.b.switch_to_block(body);
        let bases: Vec<Value> = (places.iter())
            .map(|p| {
                let base = self.base_of(p.home);
                match steps.binary_search(&p.step) {
                    Ok(k) => self.b.ins().iadd(base, offsets[k]),
                    Err(_) => base,
                }
            })
            .collect();
        // Element `u * width` of this trip, in the lane at `p`.
        let at = |p: &Place, u: u32| p.offset(i64::from(u * width));
        for u in 0..UNROLL_BY {
            let mut args = [None; 3];
            let sources = places[1..].iter().zip(&bases[1..]).zip(&invariant);
            for (arg, ((p, &base), &fixed)) in args.iter_mut().zip(sources) {
                let v = if let Some(v) = fixed {
                    v
                } else if p.step == 0 && width == 2 {
                    let v = self.b.ins().load(types::F64, flags, base, at(p, u));
                    self.b.ins().splat(ty, v)
                } else {
                    self.b.ins().load(ty, flags, base, at(p, u))
                };
                *arg = Some(v);
            }
            let v = self.compute(g.kind, args);
            (self.b.ins()).store(flags, v, bases[0], at(&places[0], u));
        }
        let next: Vec<Value> = (steps.iter().zip(&offsets))
            .map(|(&step, &o)| {
                let by = self.b.ins().iconst(types::I64, stride(step));
                self.b.ins().iadd(o, by)
            })
            .collect();
        let end = (self.b.ins()).iconst(types::I64, stride(counter) * i64::from(trips));
        let more = self.b.ins().icmp(IntCC::NotEqual, next[0], end);
        let again: Vec<_> = next.iter().map(|&v| v.into()).collect();
        self.b.ins().brif(more, body, &again, exit, &[]);
        self.b.seal_block(body);
        self.b.switch_to_block(exit);
        self.b.seal_block(exit);
        for k in 0..g.n {
            let r = g.d.start as i64 + g.d.step as i64 * k as i64;
            self.forget(r as usize);
        }
        self.clock += g.n as usize;
        (trips * per_trip..g.n).for_each(|j| self.instr(g.at(j)));
    }

    /// Whether every lane of `f`'s ranges has a [`Place`] (a fused loop addresses
    /// them by place).
    pub fn fusable(&self, f: &Fused) -> bool {
        f.members.iter().all(|m| match m {
            Member::Range(g) => std::iter::once(g.d)
                .chain(g.s[..arity(g.kind)].iter().copied())
                .all(|l| self.place(l, g.n).is_some()),
            Member::One(_) => true,
        })
    }

    /// Where the `n` registers of lane `l` are kept, when that is one memory, evenly
    /// stepped (a lane of the buffer, of `x` or of `out`); `None` for a lane partly in
    /// one and partly in another.
    pub fn place(&self, l: Lane, n: u32) -> Option<Place> {
        let reg = |j: u32| (i64::from(l.start) + i64::from(l.step) * i64::from(j)) as usize;
        let index = |r: usize| match self.home[r] {
            Home::Regs => r as i64,
            Home::X(k) | Home::Out(k) => i64::from(k),
        };
        let kind = |r: usize| std::mem::discriminant(&self.home[r]);
        let first = reg(0);
        self.check(first as Reg);
        self.check(Reg::try_from(reg(n.saturating_sub(1))).expect("a range inside the buffer"));
        let start = index(first);
        let step = if n > 1 { index(reg(1)) - start } else { 0 };
        let even = (0..n)
            .all(|j| kind(reg(j)) == kind(first) && index(reg(j)) == start + step * i64::from(j));
        even.then_some(Place {
            home: self.home[first],
            start,
            step,
        })
    }

    /// The register whose value source lane `l` of range `g` reads at every element,
    /// when there is one: `l` repeats a register the range does not write, or lies in a
    /// fill block (which holds copies of a value fixed for the run).
    pub fn invariant(&self, l: Lane, g: &Range) -> Option<Reg> {
        let last = l.start as i64 + l.step as i64 * (g.n as i64 - 1);
        let reg = if l.step == 0 {
            l.start
        } else {
            let (first, end) = (l.start as i64, last);
            let fill = self.fills.iter().find(|&&(block, n, _)| {
                let span = block as i64..(block + n) as i64;
                span.contains(&first.min(end)) && span.contains(&first.max(end))
            });
            let &(block, n, reg) = fill?;
            // Fill blocks are written once, at setup; a range writing into one would
            // make its copies stale, so such a lane is read element by element.
            if (block..block + n).any(|r| writes(g, r as i64)) {
                return None;
            }
            reg
        };
        (!writes(g, reg as i64)).then_some(reg)
    }

    /// The fused loop `f`: the iterations before its loop one instruction at a time,
    /// the loop (`UNROLL_BY` iterations per trip, one element of each range member
    /// each), the iterations after it. A lane whose producer ran at most `UNROLL_BY`
    /// iterations earlier takes the producer's value from a machine register (across
    /// trips, through the loop's block parameters); a member whose values nothing else
    /// reads is not stored at all (a chain's velocities and forces), and the last
    /// trip's values go on, as known values, to the code after the loop.
    pub fn fused_loop(&mut self, f: &Fused) {
        const U: u32 = UNROLL_BY;
        (0..f.lo).for_each(|i| f.iteration(i).for_each(|ins| self.instr(ins)));
        self.flush_all();
        let trips = (f.hi - f.lo) / U;
        let last = f.lo + trips * U - 1;
        let ranges: Vec<(usize, Range, u32)> = (f.members.iter().enumerate())
            .filter_map(|(m, member)| match *member {
                Member::Range(g) => Some((m, g, f.delay[m])),
                Member::One(_) => None,
            })
            .collect();
        let elided: Vec<bool> = (0..f.members.len())
            .map(|m| self.defer && f.unread(m, last, U, &self.keep, &self.total_reads))
            .collect();
        // Lane `l` of a member with delay `d`: its register at iteration `i`.
        let reg_at = |l: Lane, d: u32, i: u32| {
            let r = i64::from(l.start) + i64::from(l.step) * (i64::from(i) - i64::from(d));
            usize::try_from(r).expect("a range inside the buffer")
        };
        let mut steps = Vec::new();
        let mut fixed: Vec<[Option<Value>; 3]> = Vec::new();
        // Per range member, where its destination and sources are kept.
        let mut places: Vec<[Place; 4]> = Vec::new();
        for &(_, g, _) in &ranges {
            let lanes = std::iter::once(g.d).chain(g.s[..arity(g.kind)].iter().copied());
            let mut at = [Place::NONE; 4];
            for (slot, l) in at.iter_mut().zip(lanes) {
                *slot = self.place(l, g.n).expect("fusable: every lane has a place");
                if slot.step != 0 {
                    steps.push(slot.step);
                }
            }
            places.push(at);
            let mut hoisted = [None; 3];
            for (slot, &l) in hoisted.iter_mut().zip(&g.s[..arity(g.kind)]) {
                if let Some(reg) = self.invariant_in(l, &g, f) {
                    *slot = Some(self.get(reg));
                }
            }
            fixed.push(hoisted);
        }
        steps.sort_unstable();
        steps.dedup();
        // carried[m]: member m's values 1, 2, … iterations before the trip's first.
        let depth: Vec<u32> = (0..f.members.len())
            .map(|m| {
                (f.feeds.iter().flatten().flatten())
                    .filter(|&&(a, _)| a == m)
                    .map(|&(_, lag)| lag)
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut initial: Vec<Value> = Vec::new();
        for (m, &n) in depth.iter().enumerate() {
            let Member::Range(g) = f.members[m] else {
                continue;
            };
            for lag in 1..=n {
                initial.push(self.get(reg_at(g.d, f.delay[m], f.lo - lag) as Reg));
            }
        }
        let flags = MemFlagsData::trusted();
        let stride = |step: i64| step * 8 * i64::from(U);
        let (body, exit) = (self.b.create_block(), self.b.create_block());
        let offsets: Vec<Value> = (steps.iter())
            .map(|_| self.b.append_block_param(body, types::I64))
            .collect();
        let mut carried: Vec<Vec<Value>> = Vec::new();
        for &n in &depth {
            carried.push(
                (0..n)
                    .map(|_| self.b.append_block_param(body, types::F64))
                    .collect(),
            );
        }
        let zero = self.b.ins().iconst(types::I64, 0);
        let start: Vec<_> = (steps.iter().map(|_| zero))
            .chain(initial)
            .map(Into::into)
            .collect();
        self.b.ins().jump(body, &start);
        self.b.switch_to_block(body);
        // One base pointer per memory and step.
        let mut bases: Vec<((Home, i64), Value)> = Vec::new();
        for p in places.iter().flatten().filter(|p| p.step != 0) {
            let key = (p.home.memory(), p.step);
            if !bases.iter().any(|(k, _)| *k == key) {
                let k = steps
                    .binary_search(&p.step)
                    .expect("every step has an offset");
                let memory = self.base_of(p.home);
                let v = self.b.ins().iadd(memory, offsets[k]);
                bases.push((key, v));
            }
        }
        let base = |e: &Self, p: &Place| match p.step {
            0 => e.base_of(p.home),
            _ => (bases.iter())
                .find(|(k, _)| *k == (p.home.memory(), p.step))
                .map(|&(_, v)| v)
                .expect("a base for every memory and step"),
        };
        // Element of the lane at `p`, for a member with delay `d`, at iteration `i` of
        // the first trip.
        let at = |p: &Place, d: u32, i: u32| p.offset(i64::from(i) - i64::from(d));
        // produced[m][u]: member m's value in group u of this trip.
        let mut produced = vec![[None::<Value>; U as usize]; f.members.len()];
        for u in 0..U {
            let i = f.lo + u;
            for ((&(m, g, d), hoisted), lanes) in ranges.iter().zip(&fixed).zip(&places) {
                let mut args = [None; 3];
                for (k, arg) in args.iter_mut().enumerate().take(arity(g.kind)) {
                    let p = &lanes[k + 1];
                    let fed = f.feeds[m][k].map(|(a, lag)| match u.checked_sub(lag) {
                        Some(v) => produced[a][v as usize].expect("an earlier member"),
                        None => carried[a][(lag - u - 1) as usize],
                    });
                    *arg = Some(match hoisted[k].or(fed) {
                        Some(v) => v,
                        None => {
                            let b = base(self, p);
                            self.b.ins().load(types::F64, flags, b, at(p, d, i))
                        }
                    });
                }
                let v = self.compute(g.kind, args);
                if !elided[m] {
                    let b = base(self, &lanes[0]);
                    (self.b.ins()).store(flags, v, b, at(&lanes[0], d, i));
                }
                produced[m][u as usize] = Some(v);
            }
        }
        let next: Vec<Value> = (steps.iter().zip(&offsets))
            .map(|(&step, &o)| {
                let by = self.b.ins().iconst(types::I64, stride(step));
                self.b.ins().iadd(o, by)
            })
            .collect();
        let value = |m: usize, u: u32| produced[m][u as usize].expect("a range member");
        let mut again: Vec<Value> = next.clone();
        for (m, &n) in depth.iter().enumerate() {
            again.extend((1..=n).map(|lag| value(m, U - lag)));
        }
        // The last trip's values the code after the loop reads, of the members not
        // stored (the others it loads): passing every value out kept them all live to
        // the end of the trip, and two a trip spilled.
        let read_after: std::collections::HashSet<Reg> = (last + 1..f.end)
            .flat_map(|i| f.iteration(i))
            .flat_map(|ins| {
                let (kind, _, s) = split(ins);
                s.into_iter().take(arity(kind))
            })
            .collect();
        let mut leaving = Vec::new();
        let mut passed = Vec::new();
        for &(m, g, d) in &ranges {
            for u in 0..U {
                let r = reg_at(g.d, d, last + 1 - U + u);
                if elided[m] && read_after.contains(&(r as Reg)) {
                    leaving.push(value(m, u));
                    passed.push(r);
                    self.b.append_block_param(exit, types::F64);
                }
            }
        }
        let end = (self.b.ins()).iconst(types::I64, stride(steps[0]) * i64::from(trips));
        let more = self.b.ins().icmp(IntCC::NotEqual, next[0], end);
        let again: Vec<_> = again.into_iter().map(Into::into).collect();
        let leaving: Vec<_> = leaving.into_iter().map(Into::into).collect();
        self.b.ins().brif(more, body, &again, exit, &leaving);
        self.b.seal_block(body);
        self.b.switch_to_block(exit);
        self.b.seal_block(exit);
        let out = self.b.block_params(exit).to_vec();
        for &(_, g, _) in &ranges {
            for j in 0..g.n {
                let r = g.d.start as i64 + g.d.step as i64 * j as i64;
                self.forget(r as usize);
            }
            self.clock += g.n as usize;
        }
        // The last trip's values, for the iterations after the loop.
        for (&r, &v) in passed.iter().zip(&out) {
            self.know(r, v, true);
        }
        (last + 1..f.end).for_each(|i| f.iteration(i).for_each(|ins| self.instr(ins)));
    }

    /// [`Emitter::invariant`] for a lane of member range `g` of the fused loop `f`: no
    /// member writes the register it reads.
    fn invariant_in(&self, l: Lane, g: &Range, f: &Fused) -> Option<Reg> {
        let reg = self.invariant(l, g)?;
        let written = f.members.iter().any(|m| match m {
            Member::Range(other) => writes(other, reg as i64),
            Member::One(ins) => split(*ins).1 == reg,
        });
        (!written).then_some(reg)
    }
}

/// Whether range `g` writes register `r`.
fn writes(g: &Range, r: i64) -> bool {
    let (start, step, n) = (g.d.start as i64, g.d.step as i64, g.n as i64);
    match step {
        0 => r == start,
        _ => (r - start) % step == 0 && (0..n).contains(&((r - start) / step)),
    }
}

/// Where a lane's elements are kept: element `j` at index `start + step·j` of the
/// memory `home` is in.
#[derive(Clone, Copy, Debug)]
pub(super) struct Place {
    pub home: Home,
    pub start: i64,
    pub step: i64,
}

impl Place {
    const NONE: Place = Place {
        home: Home::Regs,
        start: 0,
        step: 0,
    };

    /// The byte offset of element `j`.
    fn offset(&self, j: i64) -> i32 {
        offset(usize::try_from(self.start + self.step * j).expect("an element inside its memory"))
    }
}
