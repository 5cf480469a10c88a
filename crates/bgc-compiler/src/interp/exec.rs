//! Executing lowered code on the register buffer: one `match` per instruction or range,
//! no allocation, no lookups.

use super::newton::{NewtonFailure, NewtonWork};
use super::plan::{Kind, Plan, Range};
use super::program::{Block, Instr, Reg, call1, call2};
use super::regs::Regs;
use super::step::Step;

/// The first Newton step that failed during a run of code (its index among Newton
/// steps), and why.
pub(super) type Failure = Option<(u32, NewtonFailure)>;

fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// The scalar steps' arms, shared by the run loop and the arm loop: `$step` is a
/// scalar step, `$x` the previous value, `$r` the registers; the value is the step's.
macro_rules! scalar {
    ($step:expr, $x:ident, $r:ident, { $($other:tt)* }) => {
        match $step {
            $($other)*
            Step::Copy { d, a } => put($r, d, $r.get(a)),
            Step::Neg { d, a } => put($r, d, -$r.get(a)),
            Step::Not { d, a } => put($r, d, truth($r.get(a) == 0.0)),
            Step::Add { d, a, b } => put($r, d, $r.get(a) + $r.get(b)),
            Step::Sub { d, a, b } => put($r, d, $r.get(a) - $r.get(b)),
            Step::Mul { d, a, b } => put($r, d, $r.get(a) * $r.get(b)),
            Step::Div { d, a, b } => put($r, d, $r.get(a) / $r.get(b)),
            Step::Pow { d, a, b } => put($r, d, $r.get(a).powf($r.get(b))),
            Step::Square { d, a } => put($r, d, $r.get(a) * $r.get(a)),
            Step::MulAdd { d, a, b, c } => put($r, d, $r.get(a) * $r.get(b) + $r.get(c)),
            Step::MulSub { d, a, b, c } => put($r, d, $r.get(a) * $r.get(b) - $r.get(c)),
            Step::NegMulAdd { d, a, b, c } => put($r, d, $r.get(c) - $r.get(a) * $r.get(b)),
            Step::Lt { d, a, b } => put($r, d, truth($r.get(a) < $r.get(b))),
            Step::Le { d, a, b } => put($r, d, truth($r.get(a) <= $r.get(b))),
            Step::Gt { d, a, b } => put($r, d, truth($r.get(a) > $r.get(b))),
            Step::Ge { d, a, b } => put($r, d, truth($r.get(a) >= $r.get(b))),
            Step::Eq { d, a, b } => put($r, d, truth($r.get(a) == $r.get(b))),
            Step::Ne { d, a, b } => put($r, d, truth($r.get(a) != $r.get(b))),
            Step::And { d, a, b } => put($r, d, truth($r.get(a) != 0.0 && $r.get(b) != 0.0)),
            Step::Or { d, a, b } => put($r, d, truth($r.get(a) != 0.0 || $r.get(b) != 0.0)),
            Step::Sqrt { d, a } => put($r, d, $r.get(a).sqrt()),
            Step::Call1 { f, d, a } => put($r, d, call1(f, $r.get(a))),
            Step::Call2 { f, d, a, b } => put($r, d, call2(f, $r.get(a), $r.get(b))),
            Step::Select { d, c, a, b } => put(
                $r,
                d,
                if $r.get(c) != 0.0 {
                    $r.get(a)
                } else {
                    $r.get(b)
                },
            ),
            Step::NegX { d } => put($r, d, -$x),
            Step::SquareX { d } => put($r, d, $x * $x),
            Step::SqrtX { d } => put($r, d, $x.sqrt()),
            Step::Call1X { f, d } => put($r, d, call1(f, $x)),
            Step::AddXR { d, b } => put($r, d, $x + $r.get(b)),
            Step::AddRX { d, a } => put($r, d, $r.get(a) + $x),
            Step::SubXR { d, b } => put($r, d, $x - $r.get(b)),
            Step::SubRX { d, a } => put($r, d, $r.get(a) - $x),
            Step::MulXR { d, b } => put($r, d, $x * $r.get(b)),
            Step::MulRX { d, a } => put($r, d, $r.get(a) * $x),
            Step::DivXR { d, b } => put($r, d, $x / $r.get(b)),
            Step::DivRX { d, a } => put($r, d, $r.get(a) / $x),
            Step::MulAddXRR { d, b, c } => put($r, d, $x * $r.get(b) + $r.get(c)),
            Step::MulAddRXR { d, a, c } => put($r, d, $r.get(a) * $x + $r.get(c)),
            Step::MulAddRRX { d, a, b } => put($r, d, $r.get(a) * $r.get(b) + $x),
            Step::MulSubXRR { d, b, c } => put($r, d, $x * $r.get(b) - $r.get(c)),
            Step::MulSubRXR { d, a, c } => put($r, d, $r.get(a) * $x - $r.get(c)),
            Step::MulSubRRX { d, a, b } => put($r, d, $r.get(a) * $r.get(b) - $x),
            Step::NegMulAddXRR { d, b, c } => put($r, d, $r.get(c) - $x * $r.get(b)),
            Step::NegMulAddRXR { d, a, c } => put($r, d, $r.get(c) - $r.get(a) * $x),
            Step::NegMulAddRRX { d, a, b } => put($r, d, $x - $r.get(a) * $r.get(b)),
            Step::SelectX { d, a, b } => put($r, d, if $x != 0.0 { $r.get(a) } else { $r.get(b) }),
        }
    };
}

/// What Newton steps read besides the registers: the blocks, their work space, and
/// the first failure since it was last taken. Owned by the program, so a call passes
/// one pointer and builds nothing.
pub(super) struct Solver {
    pub blocks: Vec<Block>,
    pub work: Vec<NewtonWork>,
    pub failure: Failure,
}

/// Run `plan`, solving Newton blocks in place. A failed block leaves NaN in its
/// variables (so the runtime's non-finite check stops the run) and is recorded in
/// `solver.failure` if nothing failed before. Inlined into each caller so that the hot
/// loop is laid out with the call's own loads and stores (out of line it took ~10 more
/// instructions per call on the quarter car).
#[inline(always)]
pub(super) fn run<R: Regs + ?Sized>(plan: &Plan, r: &mut R, solver: &mut Solver) {
    // One flat match over every kind of step, so that dispatch is a single jump
    // table. `x` is the value of the previous scalar step (see `interp::step`).
    // Ranges and Newton blocks are handled out of line.
    let mut x = 0.0;
    for step in &plan.steps {
        x = scalar!(*step, x, r, {
            Step::Range(i) => {
                range_of(plan, i, r.slice());
                continue;
            }
            Step::Arm(i) => arm_of(plan, i, r),
            Step::Newton(block) => {
                solver.newton(block, r.slice());
                continue;
            }
        });
    }
}

impl Solver {
    /// A solver for `code`'s Newton blocks, with fresh work space and no failure.
    pub fn new(code: &super::program::Lowered) -> Solver {
        Solver {
            blocks: code.blocks.clone(),
            work: (code.newton_sizes.iter())
                .map(|&n| NewtonWork::new(n))
                .collect(),
            failure: None,
        }
    }

    #[cold]
    #[inline(never)]
    pub(super) fn newton(&mut self, block: u32, r: &mut [f64]) {
        newton(
            &self.blocks[block as usize],
            r,
            &mut self.work,
            &mut self.failure,
        );
    }
}

/// The select `plan.arms[i]`, its taken arm's code run first, out of line: a
/// branch in the loop above would cost every step of every program an instruction
/// (measured), a call costs only the programs with such arms. The select's value is
/// the next step's `x`.
#[inline(never)]
fn arm_of<R: Regs + ?Sized>(plan: &Plan, i: u32, r: &mut R) -> f64 {
    let arm = &plan.arms[i as usize];
    let (code, pick) = if r.get(arm.c) != 0.0 {
        (&arm.then_code, arm.a)
    } else {
        (&arm.else_code, arm.b)
    };
    let mut x = 0.0;
    for step in code {
        x = scalar!(*step, x, r, {
            Step::Range(_) | Step::Arm(_) | Step::Newton(_) => {
                unreachable!("an arm holds scalar steps only")
            }
        });
    }
    put(r, arm.d, r.get(pick))
}

/// Range `i` of `plan`, out of line.
#[inline(never)]
fn range_of(plan: &Plan, i: u32, r: &mut [f64]) {
    range(&plan.ranges[i as usize], r);
}

/// Store `v` in register `d` and pass it on as the next step's `x`.
#[inline(always)]
fn put<R: Regs + ?Sized>(r: &mut R, d: Reg, v: f64) -> f64 {
    r.set(d, v);
    v
}

#[cold]
#[inline(never)]
fn newton(b: &Block, r: &mut [f64], work: &mut [NewtonWork], failure: &mut Failure) {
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
}

/// Run code that holds no Newton instruction (a block's inner code).
pub(super) fn run_straight<R: Regs + ?Sized>(code: &[Instr], r: &mut R) {
    for ins in code {
        exec(*ins, r);
    }
}

/// Walks the registers of one lane.
#[derive(Clone, Copy)]
struct Cursor {
    at: usize,
    step: usize,
}

impl Cursor {
    fn new(lane: super::plan::Lane) -> Cursor {
        Cursor {
            at: lane.start as usize,
            step: lane.step as isize as usize,
        }
    }

    #[inline(always)]
    fn next(&mut self) -> usize {
        let at = self.at;
        self.at = at.wrapping_add(self.step);
        at
    }
}

#[inline(always)]
fn lanes1(g: &Range, r: &mut [f64], f: impl Fn(f64) -> f64) {
    let (mut d, mut a) = (Cursor::new(g.d), Cursor::new(g.s[0]));
    for _ in 0..g.n {
        let x = r[a.next()];
        r[d.next()] = f(x);
    }
}

#[inline(always)]
fn lanes2(g: &Range, r: &mut [f64], f: impl Fn(f64, f64) -> f64) {
    let (mut d, mut a, mut b) = (Cursor::new(g.d), Cursor::new(g.s[0]), Cursor::new(g.s[1]));
    for _ in 0..g.n {
        let (x, y) = (r[a.next()], r[b.next()]);
        r[d.next()] = f(x, y);
    }
}

#[inline(always)]
fn lanes3(g: &Range, r: &mut [f64], f: impl Fn(f64, f64, f64) -> f64) {
    let mut d = Cursor::new(g.d);
    let (mut a, mut b, mut c) = (
        Cursor::new(g.s[0]),
        Cursor::new(g.s[1]),
        Cursor::new(g.s[2]),
    );
    for _ in 0..g.n {
        let (x, y, z) = (r[a.next()], r[b.next()], r[c.next()]);
        r[d.next()] = f(x, y, z);
    }
}

/// A range: the common kinds as tight loops, the rest one instruction at a time.
/// Inlined into [`range_of`], its only caller, so a range costs one call.
#[inline(always)]
fn range(g: &Range, r: &mut [f64]) {
    if g.sliced {
        return sliced(g, r);
    }
    match g.kind {
        Kind::Copy => lanes1(g, r, |a| a),
        Kind::Neg => lanes1(g, r, |a| -a),
        Kind::Square => lanes1(g, r, |a| a * a),
        Kind::Add => lanes2(g, r, |a, b| a + b),
        Kind::Sub => lanes2(g, r, |a, b| a - b),
        Kind::Mul => lanes2(g, r, |a, b| a * b),
        Kind::Div => lanes2(g, r, |a, b| a / b),
        Kind::MulAdd => lanes3(g, r, |a, b, c| a * b + c),
        Kind::MulSub => lanes3(g, r, |a, b, c| a * b - c),
        Kind::NegMulAdd => lanes3(g, r, |a, b, c| c - a * b),
        _ => (0..g.n).for_each(|j| exec(g.at(j), r)),
    }
}

/// The registers a lane covers over `n` elements: `start ..= start + (n - 1) * step`.
fn span(l: super::plan::Lane, n: usize) -> (usize, usize) {
    (l.start as usize, (n - 1) * l.step as usize + 1)
}

/// A range over slices: the destination's span is disjoint from every source's and
/// no lane steps backwards, so the buffer splits around the destination and the loops
/// index plain slices (and, when every lane steps by one, vectorise).
fn sliced(g: &Range, r: &mut [f64]) {
    let n = g.n as usize;
    if g.unit {
        // Every lane covers exactly `n` registers: no spans to work out.
        let d0 = g.d.start as usize;
        let (lo, rest) = r.split_at_mut(d0);
        let (out, hi) = rest.split_at_mut(n);
        let src = |k: usize| {
            let s0 = g.s[k].start as usize;
            if s0 < d0 {
                &lo[s0..][..n]
            } else {
                &hi[s0 - d0 - n..][..n]
            }
        };
        return dense(g.kind, out, src);
    }
    let (d0, dl) = span(g.d, n);
    let (lo, rest) = r.split_at_mut(d0);
    let (out, hi) = rest.split_at_mut(dl);
    let src = |k: usize| {
        let (s0, sl) = span(g.s[k], n);
        if s0 < d0 {
            &lo[s0..][..sl]
        } else {
            &hi[s0 - d0 - dl..][..sl]
        }
    };
    let (ds, st) = (g.d.step as usize, g.s.map(|l| l.step as usize));
    let lanes = Strided { n, ds, st };
    match g.kind {
        Kind::Copy => lanes.map1(out, src(0), |a| a),
        Kind::Neg => lanes.map1(out, src(0), |a| -a),
        Kind::Square => lanes.map1(out, src(0), |a| a * a),
        Kind::Add => lanes.map2(out, src(0), src(1), |a, b| a + b),
        Kind::Sub => lanes.map2(out, src(0), src(1), |a, b| a - b),
        Kind::Mul => lanes.map2(out, src(0), src(1), |a, b| a * b),
        Kind::Div => lanes.map2(out, src(0), src(1), |a, b| a / b),
        Kind::MulAdd => lanes.map3(out, [src(0), src(1), src(2)], |a, b, c| a * b + c),
        Kind::MulSub => lanes.map3(out, [src(0), src(1), src(2)], |a, b, c| a * b - c),
        Kind::NegMulAdd => lanes.map3(out, [src(0), src(1), src(2)], |a, b, c| c - a * b),
        _ => panic!("no slice loop for {:?}", g.kind),
    }
}

/// Every lane steps by one: plain zipped slices.
#[inline(always)]
fn dense<'a>(kind: Kind, out: &mut [f64], src: impl Fn(usize) -> &'a [f64]) {
    match kind {
        Kind::Copy => out.copy_from_slice(src(0)),
        Kind::Neg => map1(out, src(0), |a| -a),
        Kind::Square => map1(out, src(0), |a| a * a),
        Kind::Add => map2(out, src(0), src(1), |a, b| a + b),
        Kind::Sub => map2(out, src(0), src(1), |a, b| a - b),
        Kind::Mul => map2(out, src(0), src(1), |a, b| a * b),
        Kind::Div => map2(out, src(0), src(1), |a, b| a / b),
        Kind::MulAdd => map3(out, src(0), src(1), src(2), |a, b, c| a * b + c),
        Kind::MulSub => map3(out, src(0), src(1), src(2), |a, b, c| a * b - c),
        Kind::NegMulAdd => map3(out, src(0), src(1), src(2), |a, b, c| c - a * b),
        _ => panic!("no slice loop for {kind:?}"),
    }
}

/// Element `j` of a lane is at `j * step` of its slice (the step may be 0: a value
/// repeated).
struct Strided {
    n: usize,
    ds: usize,
    st: [usize; 3],
}

impl Strided {
    #[inline(always)]
    fn map1(&self, out: &mut [f64], a: &[f64], f: impl Fn(f64) -> f64) {
        for j in 0..self.n {
            out[j * self.ds] = f(a[j * self.st[0]]);
        }
    }

    #[inline(always)]
    fn map2(&self, out: &mut [f64], a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) {
        for j in 0..self.n {
            out[j * self.ds] = f(a[j * self.st[0]], b[j * self.st[1]]);
        }
    }

    #[inline(always)]
    fn map3(&self, out: &mut [f64], [a, b, c]: [&[f64]; 3], f: impl Fn(f64, f64, f64) -> f64) {
        for j in 0..self.n {
            out[j * self.ds] = f(a[j * self.st[0]], b[j * self.st[1]], c[j * self.st[2]]);
        }
    }
}

#[inline(always)]
fn map1(out: &mut [f64], a: &[f64], f: impl Fn(f64) -> f64) {
    for (o, &a) in out.iter_mut().zip(a) {
        *o = f(a);
    }
}

#[inline(always)]
fn map2(out: &mut [f64], a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64) {
    for ((o, &a), &b) in out.iter_mut().zip(a).zip(b) {
        *o = f(a, b);
    }
}

#[inline(always)]
fn map3(out: &mut [f64], a: &[f64], b: &[f64], c: &[f64], f: impl Fn(f64, f64, f64) -> f64) {
    for (((o, &a), &b), &c) in out.iter_mut().zip(a).zip(b).zip(c) {
        *o = f(a, b, c);
    }
}

#[inline(always)]
fn exec<R: Regs + ?Sized>(ins: Instr, r: &mut R) {
    let (d, v) = match ins {
        Instr::Copy { d, a } => (d, r.get(a)),
        Instr::Neg { d, a } => (d, -r.get(a)),
        Instr::Not { d, a } => (d, truth(r.get(a) == 0.0)),
        Instr::Add { d, a, b } => (d, r.get(a) + r.get(b)),
        Instr::Sub { d, a, b } => (d, r.get(a) - r.get(b)),
        Instr::Mul { d, a, b } => (d, r.get(a) * r.get(b)),
        Instr::Div { d, a, b } => (d, r.get(a) / r.get(b)),
        Instr::Pow { d, a, b } => (d, r.get(a).powf(r.get(b))),
        Instr::Square { d, a } => (d, r.get(a) * r.get(a)),
        Instr::MulAdd { d, a, b, c } => (d, r.get(a) * r.get(b) + r.get(c)),
        Instr::MulSub { d, a, b, c } => (d, r.get(a) * r.get(b) - r.get(c)),
        Instr::NegMulAdd { d, a, b, c } => (d, r.get(c) - r.get(a) * r.get(b)),
        Instr::Cmp { op, d, a, b } => (d, truth(op.eval(r.get(a), r.get(b)))),
        Instr::And { d, a, b } => (d, truth(r.get(a) != 0.0 && r.get(b) != 0.0)),
        Instr::Or { d, a, b } => (d, truth(r.get(a) != 0.0 || r.get(b) != 0.0)),
        Instr::Call1 { f, d, a } => (d, call1(f, r.get(a))),
        Instr::Call2 { f, d, a, b } => (d, call2(f, r.get(a), r.get(b))),
        Instr::Select { d, c, a, b } => (d, if r.get(c) != 0.0 { r.get(a) } else { r.get(b) }),
        Instr::Newton { .. } => panic!("a Newton instruction inside a Newton block"),
    };
    r.set(d, v);
}
