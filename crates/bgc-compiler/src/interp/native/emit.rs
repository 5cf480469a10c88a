//! One plan as a Cranelift function: every op of the plan in order, as the step
//! interpreter runs it, on the same register buffer.
//!
//! The function is `fn(regs, x, out, t, context)`: it takes `t` and the states, runs
//! the ops, and puts the results in `out`. In plans without Newton blocks the states
//! are read from `x` and the results kept in `out` where they are ([`Home`]): nothing
//! after the call reads them from the buffer, so no copies in or out (but the roots,
//! which the event code reads, are also stored). With Newton blocks, up to
//! [`INLINE_IO`] states and results are copied by the code, more by the caller's
//! loops. Values stay in machine registers between ops (a register read after its
//! write is the SSA value, not a load). A write is stored only when something may
//! read it from memory: a later load (the value has left the [`WINDOW`], or a loop
//! reads it), a Newton block, or the code after the call (the lowered registers and
//! the results); in plans with Newton blocks every
//! write is stored. Each operation is the same IEEE operation in the same order as in
//! the interpreter (no fusing, no reassociation; functions call the interpreter's own
//! `call1`/`call2`), so results are bit-identical. Ranges become loops
//! ([`loops`](super::loops)), consecutive ones fused where they can be
//! ([`fused`](super::fused)).

use std::collections::HashMap;

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{
    AbiParam, Function, InstBuilder, MemFlagsData, Signature, Value, types,
};
use cranelift_codegen::isa::TargetFrontendConfig;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};

use super::calls;
use super::fused;
use crate::interp::plan::{Kind, Op, Plan, Range, arity, split};
use crate::interp::program::{Cmp, Instr, Reg};
use crate::ode::Func;

/// Ranges of at most this many operations are unrolled; longer ones run as loops, as
/// straight-line code for a whole chain would not fit the instruction caches (a
/// 100-cell chain unrolled: 2470 instructions per call at a third of the hand-written
/// code's speed).
const UNROLL: usize = 16;

/// Groups of lanes a range loop does per trip.
pub(super) const UNROLL_BY: u32 = 4;

/// The fewest iterations a fused loop runs (shorter ones are left to the range
/// loops, or unrolled).
const FUSED_MIN: u32 = UNROLL as u32;

/// Whether the code copies `n` states (or results) itself: a few are loaded straight
/// into machine registers; many are left to the interpreter's copy loops, which take
/// two or four at a time where compiled code would take one instruction each (a
/// thousand-cell chain's 2000 states and 2000 results were 8000 instructions).
pub(super) fn inline_io(n: usize) -> bool {
    n <= INLINE_IO
}

/// The registers the code copies itself: all of `regs`, or none when they are many.
fn inlined(regs: &[usize]) -> &[usize] {
    if inline_io(regs.len()) { regs } else { &[] }
}

/// The most states (or results) the code copies itself: 64 is 128 instructions,
/// a few cache lines; the 10-cell chain's 20 states and 20 results cost 322
/// instructions per call through the copy loops, 271 inline.
const INLINE_IO: usize = 64;

/// The operations range `g` compiles to: its elements when unrolled, else the loop
/// and the elements after it.
pub(super) fn range_size(g: &Range) -> usize {
    match g.n as usize {
        n if n <= UNROLL => n,
        n => UNROLL_BY as usize + n % (2 * UNROLL_BY as usize),
    }
}

/// Where one plan's states come from and its results go.
pub(in crate::interp) struct Io<'a> {
    pub time: Reg,
    /// The register of each state, in state order.
    pub states: &'a [usize],
    /// The register of each result, in result order.
    pub results: &'a [usize],
    /// The first register of the plan's own (below it: the lowered registers, which
    /// the buffer must hold for other code).
    pub first_private: usize,
    /// Whether the buffer must hold the results after the call (the event code reads
    /// the roots there); else they may live in `out` alone.
    pub buffer_results: bool,
}

/// Where a register's value is kept in memory: in the buffer, or (states and results
/// of plans without Newton blocks) in the caller's `x` or `out` at an index, which
/// spares the copies in and out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Home {
    Regs,
    X(u32),
    Out(u32),
}

impl Home {
    /// The memory alone, without the index.
    pub fn memory(self) -> Home {
        match self {
            Home::Regs => Home::Regs,
            Home::X(_) => Home::X(0),
            Home::Out(_) => Home::Out(0),
        }
    }
}

/// Whether the code itself takes the states from `x` and puts the results in `out`
/// (else the caller's `Load` and `Store` copy them).
#[derive(Clone, Copy, Debug)]
pub(super) struct Handles {
    pub states: bool,
    pub results: bool,
}

/// The signature of every plan function: `(regs, x, out, t, context)`.
pub(super) fn signature(
    ptr: types::Type,
    call_conv: cranelift_codegen::isa::CallConv,
) -> Signature {
    let mut sig = Signature::new(call_conv);
    for ty in [ptr, ptr, ptr, types::F64, ptr] {
        sig.params.push(AbiParam::new(ty));
    }
    sig
}

/// Fill `func` (whose signature is [`signature`]) with `plan`. `n_regs` bounds every
/// register index: the buffer the function runs on holds at least that many.
pub(super) fn plan_function(
    func: &mut Function,
    ctx: &mut FunctionBuilderContext,
    plan: &Plan,
    io: &Io,
    n_regs: usize,
    target: TargetFrontendConfig,
) -> Handles {
    let ptr = func.signature.params[0].value_type;
    let call_conv = func.signature.call_conv;
    let mut b = FunctionBuilder::new(func, ctx);
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    b.switch_to_block(entry);
    b.seal_block(entry);
    let params = b.block_params(entry).to_vec();
    let total_reads = reads(plan, io, n_regs);
    let mut keep = vec![false; n_regs];
    keep[..io.first_private.min(n_regs)].fill(true);
    for &r in io.results {
        keep[r] = true;
    }
    let mut e = Emitter {
        b,
        regs: params[0],
        context: params[4],
        ptr,
        call_conv,
        known: vec![None; n_regs],
        clock: 0,
        barrier: 0,
        undo: None,
        n_regs,
        fills: plan.fills.clone(),
        // A Newton block reads and writes the buffer in the interpreter's own code.
        defer: !has_newton(plan),
        reads: total_reads.clone(),
        total_reads,
        keep,
        pending: Vec::new(),
        x: params[1],
        out: params[2],
        home: vec![Home::Regs; n_regs],
        out_of: HashMap::new(),
        out_done: vec![false; io.results.len()],
    };
    e.set(io.time, params[3]);
    // Without Newton blocks, nothing after the call reads the states or (but for the
    // roots) the results from the buffer: they stay in `x` and `out`.
    let homed = e.defer;
    if homed {
        for (i, &reg) in io.states.iter().enumerate() {
            e.home[reg] = Home::X(i as u32);
        }
    } else {
        for (i, &reg) in inlined(io.states).iter().enumerate() {
            let v = (e.b.ins()).load(types::F64, MemFlagsData::trusted(), e.x, offset(i));
            e.set(reg as Reg, v);
        }
    }
    let out_homes = homed && !io.buffer_results && e.home_results(plan, io);
    let handles = Handles {
        states: homed || inline_io(io.states.len()),
        results: out_homes || inline_io(io.results.len()),
    };
    if handles.results && !out_homes {
        // Results the code copies to `out` itself, as they are written.
        for (i, &reg) in io.results.iter().enumerate().rev() {
            e.out_of.insert(reg, i as u32);
        }
    }
    let mut k = 0;
    let mut writer = Vec::new();
    while k < plan.ops.len() {
        let fused = match plan.ops[k] {
            Op::Range(i) if plan.ranges[i as usize].n >= FUSED_MIN => {
                writer.resize(n_regs, u64::MAX);
                fused::fuse_from(plan, k, FUSED_MIN, UNROLL_BY, &mut writer)
            }
            _ => None,
        };
        if let Some((f, n)) = fused.filter(|(f, _)| e.fusable(f)) {
            e.fused_loop(&f);
            k += n;
            continue;
        }
        match plan.ops[k] {
            Op::One(ins) => e.instr(ins),
            Op::Range(i) => {
                let g = plan.ranges[i as usize];
                if g.n as usize <= UNROLL {
                    (0..g.n).for_each(|j| e.instr(g.at(j)));
                } else {
                    e.range_loop(&g);
                }
            }
            Op::Arm { i, .. } => e.arm(plan, i),
        }
        k += 1;
    }
    if handles.results {
        for (i, &reg) in io.results.iter().enumerate() {
            if !e.out_done[i] && e.home[reg] != Home::Out(i as u32) {
                let v = e.get(reg as Reg);
                (e.b.ins()).store(MemFlagsData::trusted(), v, e.out, offset(i));
            }
        }
    }
    e.flush_all();
    e.b.ins().return_(&[]);
    e.b.finalize(target);
    handles
}

/// The byte offset of element `i` of an `f64` array.
pub(super) fn offset(i: usize) -> i32 {
    i32::try_from(i * 8).expect("a buffer of fewer than 2^28 values")
}

/// Emits ops, keeping the value of each register known in this block.
pub(super) struct Emitter<'f> {
    pub b: FunctionBuilder<'f>,
    pub regs: Value,
    /// The `calls::Context` pointer, for the Newton callback.
    context: Value,
    ptr: types::Type,
    call_conv: cranelift_codegen::isa::CallConv,
    /// The SSA value each register holds, where one is known and dominates the code
    /// being emitted (see [`Known`]).
    pub known: Vec<Option<Known>>,
    /// Operations emitted so far.
    pub clock: usize,
    /// Values last used before this clock are not known (a Newton call came after).
    barrier: usize,
    /// While an arm is emitted: each change to `known`, with the entry it replaced, so
    /// that leaving the arm restores what was known before it.
    undo: Option<Vec<(usize, Option<Known>)>>,
    pub n_regs: usize,
    /// The plan's fill blocks `(block, n, reg)`: registers holding copies of `reg`.
    pub fills: Vec<(usize, usize, Reg)>,
    /// Whether stores may be deferred, and dropped when nothing reads the value from
    /// the buffer (see [`Emitter::set`]).
    pub defer: bool,
    /// Per register, the reads of it the plan has left, at most (counted before
    /// emission, every operand of every op; each [`Emitter::get`] takes one off).
    reads: Vec<u32>,
    /// Per register, the reads of it in the whole plan.
    pub total_reads: Vec<u32>,
    /// Registers the buffer must hold when the function returns: the lowered ones
    /// (time, states, modes, which other code reads) and the plan's results.
    pub keep: Vec<bool>,
    /// Registers whose known value may be pending (a superset).
    pending: Vec<usize>,
    /// The function's `x` and `out` parameters.
    x: Value,
    out: Value,
    /// Where each register is kept in memory.
    pub home: Vec<Home>,
    /// Per register, the index in `out` of the result it holds, for results the code
    /// writes to `out` itself; and per such result, whether `out` has its last value.
    out_of: HashMap<usize, u32>,
    out_done: Vec<bool>,
}

/// A register's value as an SSA value, the clock when it was last used (see
/// [`WINDOW`]), and whether its store is still to come (`pending`): until then the
/// buffer does not hold it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Known {
    pub value: Value,
    pub used: u32,
    pub pending: bool,
}

/// A value last used more than this many operations ago is loaded again rather than
/// kept in a machine register: plans group independent operations by kind (for the
/// step interpreter's ranges), so a chain's values would otherwise all be live at
/// once and spill (chain_100: 619 ns per call kept, against 260 ns stepped).
const WINDOW: usize = 24;

impl Emitter<'_> {
    pub fn check(&self, r: Reg) -> usize {
        let r = r as usize;
        assert!(
            r < self.n_regs,
            "register {r} outside the buffer ({})",
            self.n_regs
        );
        r
    }

    /// Register `r`'s value: the known one while it is recent (or not yet stored),
    /// else loaded from the buffer.
    pub fn get(&mut self, r: Reg) -> Value {
        let i = self.check(r);
        self.reads[i] = self.reads[i].saturating_sub(1);
        let recent = |k: &Known| {
            let used = k.used as usize;
            used >= self.barrier && self.clock - used <= WINDOW
        };
        let (value, pending) = match self.known[i] {
            Some(k) if k.pending || recent(&k) => (k.value, k.pending),
            _ => (self.load(i), false),
        };
        let used = self.clock as u32;
        self.remember(
            i,
            Some(Known {
                value,
                used,
                pending,
            }),
        );
        value
    }

    /// Keep the results in `out` where the plan writes them, if few of them are
    /// written elsewhere or not at all (params, states, a register holding two
    /// results): those are copied at the end, an instruction pair each, and a
    /// Jacobian of 40 000 constant entries took 93 ms to compile that way.
    fn home_results(&mut self, plan: &Plan, io: &Io) -> bool {
        let written = written(plan, self.n_regs);
        for (i, &reg) in io.results.iter().enumerate() {
            if self.home[reg] == Home::Regs && written[reg] {
                self.home[reg] = Home::Out(i as u32);
            }
        }
        let copies = (io.results.iter().enumerate())
            .filter(|&(i, &reg)| self.home[reg] != Home::Out(i as u32))
            .count();
        if copies <= INLINE_IO {
            return true;
        }
        for &reg in io.results {
            if matches!(self.home[reg], Home::Out(_)) {
                self.home[reg] = Home::Regs;
            }
        }
        false
    }

    /// Register `i`'s value from memory, at its home.
    fn load(&mut self, i: usize) -> Value {
        let (base, at) = self.address(i);
        (self.b.ins()).load(types::F64, MemFlagsData::trusted(), base, at)
    }

    /// Register `i`'s value to memory, at its home.
    fn store(&mut self, i: usize, v: Value) {
        let (base, at) = self.address(i);
        (self.b.ins()).store(MemFlagsData::trusted(), v, base, at);
    }

    /// Where register `i` is kept: a base pointer and a byte offset.
    fn address(&self, i: usize) -> (Value, i32) {
        match self.home[i] {
            Home::Regs => (self.regs, offset(i)),
            Home::X(k) => (self.x, offset(k as usize)),
            Home::Out(k) => (self.out, offset(k as usize)),
        }
    }

    /// The base pointer of the memory `home` is in.
    pub fn base_of(&self, home: Home) -> Value {
        match home {
            Home::Regs => self.regs,
            Home::X(_) => self.x,
            Home::Out(_) => self.out,
        }
    }

    /// Register `r` is written by code that stores it in the buffer (a loop): what
    /// was known of it, and the copy of it in `out`, are stale.
    pub fn forget(&mut self, r: usize) {
        self.known[r] = None;
        if let Some(&k) = self.out_of.get(&r) {
            self.out_done[k as usize] = false;
        }
    }

    fn remember(&mut self, i: usize, entry: Option<Known>) {
        if let Some(undo) = &mut self.undo {
            undo.push((i, self.known[i]));
        }
        self.known[i] = entry;
    }

    /// Undo the changes to `known` since the arm began.
    fn roll_back(&mut self) {
        let undo = self.undo.as_mut().expect("rolling back inside an arm");
        for (i, entry) in undo.drain(..).rev() {
            self.known[i] = entry;
        }
    }

    /// Register `r` gets `v`. Outside arms the store is deferred: it is made when the
    /// value leaves the window (or before code that reads the buffer), and only if a
    /// read of it is left or the buffer must keep it: most temporaries of a plan live
    /// and die in machine registers.
    pub fn set(&mut self, r: Reg, v: Value) {
        let i = self.check(r);
        // What the buffer must hold anyway is stored at once: kept pending, it would
        // only stay live in a machine register (and spill across calls).
        let defer = self.defer && self.undo.is_none() && !self.keep[i];
        if matches!(self.home[i], Home::X(_)) {
            // A plan writing a state's register (never, after renumbering): the buffer
            // is its home from here on, as for any other register.
            self.home[i] = Home::Regs;
        }
        if !defer {
            self.store(i, v);
        }
        if let Some(&k) = self.out_of.get(&i) {
            // A write in an arm is on one path only: `out` is then copied at the end.
            let here = self.undo.is_none();
            if here {
                (self.b.ins()).store(MemFlagsData::trusted(), v, self.out, offset(k as usize));
            }
            self.out_done[k as usize] = here;
        }
        let used = self.clock as u32;
        self.remember(
            i,
            Some(Known {
                value: v,
                used,
                pending: defer,
            }),
        );
        self.clock += 1;
        if defer {
            self.pending.push(i);
            self.expire();
        }
    }

    /// Register `r` holds `v`, which the buffer may lack (`pending`).
    pub fn know(&mut self, r: usize, v: Value, pending: bool) {
        let used = self.clock as u32;
        self.remember(
            r,
            Some(Known {
                value: v,
                used,
                pending,
            }),
        );
        if pending {
            self.pending.push(r);
        }
    }

    /// Store (or drop) the pending values that have left the window.
    fn expire(&mut self) {
        let mut list = std::mem::take(&mut self.pending);
        list.retain(|&i| match self.known[i] {
            Some(k) if k.pending => {
                let old = self.clock - k.used as usize > WINDOW;
                if old {
                    self.flush(i, k);
                }
                !old
            }
            _ => false,
        });
        self.pending = list;
    }

    /// Make the buffer hold every value it may be read for.
    pub fn flush_all(&mut self) {
        for i in std::mem::take(&mut self.pending) {
            if let Some(k) = self.known[i].filter(|k| k.pending) {
                self.flush(i, k);
            }
        }
    }

    /// Register `i`'s pending value `k`: stored if a read is left or it must be kept.
    fn flush(&mut self, i: usize, k: Known) {
        if self.reads[i] > 0 || self.keep[i] {
            self.store(i, k.value);
        }
        self.known[i] = Some(Known {
            pending: false,
            ..k
        });
    }

    /// 1.0 where `flag` (an `i8` truth) holds, else 0.0.
    fn truth(&mut self, flag: Value) -> Value {
        let one = self.b.ins().f64const(1.0);
        let zero = self.b.ins().f64const(0.0);
        self.b.ins().select(flag, one, zero)
    }

    /// Whether `v` is nonzero, as Rust's `v != 0.0` (true for NaN).
    fn nonzero(&mut self, v: Value) -> Value {
        let zero = self.b.ins().f64const(0.0);
        self.b.ins().fcmp(FloatCC::NotEqual, v, zero)
    }

    fn call(&mut self, address: usize, args: &[Value]) -> Value {
        let mut sig = Signature::new(self.call_conv);
        sig.params
            .extend(args.iter().map(|_| AbiParam::new(types::F64)));
        sig.returns.push(AbiParam::new(types::F64));
        let sig = self.b.import_signature(sig);
        let callee = self.b.ins().iconst(self.ptr, address as i64);
        let call = self.b.ins().call_indirect(sig, callee, args);
        self.b.inst_results(call)[0]
    }

    pub fn instr(&mut self, ins: Instr) {
        if let Instr::Newton { block } = ins {
            return self.newton(block);
        }
        let (kind, d, s) = split(ins);
        let mut args = [None; 3];
        for (arg, &r) in args.iter_mut().zip(&s[..arity(kind)]) {
            *arg = Some(self.get(r));
        }
        let v = self.compute(kind, args);
        self.set(d, v);
    }

    /// The value of an operation of `kind` on `args` (its first `arity(kind)`).
    pub fn compute(&mut self, kind: Kind, args: [Option<Value>; 3]) -> Value {
        let [a, b, c] = args;
        let (a, b, c) = (a.expect("every kind reads an operand"), b, c);
        let two = |b: Option<Value>| b.expect("the kind reads two operands");
        match kind {
            Kind::Copy => a,
            Kind::Neg => self.b.ins().fneg(a),
            Kind::Not => {
                let zero = self.b.ins().f64const(0.0);
                let flag = self.b.ins().fcmp(FloatCC::Equal, a, zero);
                self.truth(flag)
            }
            Kind::Add => self.b.ins().fadd(a, two(b)),
            Kind::Sub => self.b.ins().fsub(a, two(b)),
            Kind::Mul => self.b.ins().fmul(a, two(b)),
            Kind::Div => self.b.ins().fdiv(a, two(b)),
            Kind::Pow => self.call(calls::pow as calls::Two as usize, &[a, two(b)]),
            Kind::Square => self.b.ins().fmul(a, a),
            Kind::MulAdd => {
                let ab = self.b.ins().fmul(a, two(b));
                self.b.ins().fadd(ab, two(c))
            }
            Kind::MulSub => {
                let ab = self.b.ins().fmul(a, two(b));
                self.b.ins().fsub(ab, two(c))
            }
            Kind::NegMulAdd => {
                let ab = self.b.ins().fmul(a, two(b));
                self.b.ins().fsub(two(c), ab)
            }
            Kind::Cmp(op) => {
                // Cranelift's codes with Rust's meaning for NaN: only `!=` holds.
                let cc = match op {
                    Cmp::Lt => FloatCC::LessThan,
                    Cmp::Le => FloatCC::LessThanOrEqual,
                    Cmp::Gt => FloatCC::GreaterThan,
                    Cmp::Ge => FloatCC::GreaterThanOrEqual,
                    Cmp::Eq => FloatCC::Equal,
                    Cmp::Ne => FloatCC::NotEqual,
                };
                let flag = self.b.ins().fcmp(cc, a, two(b));
                self.truth(flag)
            }
            Kind::And | Kind::Or => {
                let (a, b) = (self.nonzero(a), self.nonzero(two(b)));
                let flag = match kind {
                    Kind::And => self.b.ins().band(a, b),
                    _ => self.b.ins().bor(a, b),
                };
                self.truth(flag)
            }
            // Exactly rounded in IEEE 754, as Rust's `f64::sqrt`.
            Kind::Call1(Func::Sqrt) => self.b.ins().sqrt(a),
            Kind::Call1(f) => self.call(calls::one(f) as usize, &[a]),
            Kind::Call2(f) => self.call(calls::two(f) as usize, &[a, two(b)]),
            // Operands in `split` order: the condition first.
            Kind::Select => {
                let flag = self.nonzero(a);
                self.b.ins().select(flag, two(b), two(c))
            }
        }
    }

    /// A call into the Newton solver, which reads and writes the buffer: nothing
    /// known before it is known after.
    fn newton(&mut self, block: u32) {
        self.flush_all();
        let mut sig = Signature::new(self.call_conv);
        for ty in [self.ptr, types::I32] {
            sig.params.push(AbiParam::new(ty));
        }
        let sig = self.b.import_signature(sig);
        let callee =
            (self.b.ins()).iconst(self.ptr, calls::newton as calls::Newton as usize as i64);
        let block = self.b.ins().iconst(types::I32, i64::from(block));
        (self.b.ins()).call_indirect(sig, callee, &[self.context, block]);
        self.barrier = self.clock;
    }

    /// The lazy select `plan.arms[i]`: a branch, each side running its arm's code and
    /// passing on the value it selects.
    fn arm(&mut self, plan: &Plan, i: u32) {
        let arm = &plan.arms[i as usize];
        let c = self.get(arm.c);
        let flag = self.nonzero(c);
        let (then_block, else_block, join) = (
            self.b.create_block(),
            self.b.create_block(),
            self.b.create_block(),
        );
        let value = self.b.append_block_param(join, types::F64);
        // An arm stores what it writes at once (a deferred store on one path only
        // would leave the buffer unknown after the join), so what was pending for
        // those registers is stored before.
        for &ins in arm.then_instrs.iter().chain(&arm.else_instrs) {
            let r = split(ins).1 as usize;
            if let Some(k) = self.known[r].filter(|k| k.pending) {
                self.flush(r, k);
            }
        }
        self.b.ins().brif(flag, then_block, &[], else_block, &[]);
        assert!(self.undo.is_none(), "an arm holds no arm");
        self.undo = Some(Vec::new());
        let mut written = Vec::new();
        for (block, code, pick) in [
            (then_block, &arm.then_instrs, arm.a),
            (else_block, &arm.else_instrs, arm.b),
        ] {
            self.b.switch_to_block(block);
            self.b.seal_block(block);
            for &ins in code {
                written.push(split(ins).1);
                self.instr(ins);
            }
            let v = self.get(pick);
            self.b.ins().jump(join, &[v.into()]);
            self.roll_back();
        }
        self.undo = None;
        self.b.switch_to_block(join);
        self.b.seal_block(join);
        // What only one side computed does not dominate the join, and what was known
        // of a register an arm writes is stale.
        for r in written {
            self.known[r as usize] = None;
        }
        self.set(arm.d, value);
    }
}

/// Whether `plan` calls a Newton block.
fn has_newton(plan: &Plan) -> bool {
    (plan.ops.iter()).any(|op| matches!(op, Op::One(Instr::Newton { .. })))
}

/// Per register, how many times `plan` reads it (every operand of every op, both
/// sides of every arm, each result once).
fn reads(plan: &Plan, io: &Io, n_regs: usize) -> Vec<u32> {
    let mut reads = vec![0u32; n_regs];
    let mut read = |r: Reg| {
        if let Some(n) = reads.get_mut(r as usize) {
            *n = n.saturating_add(1);
        }
    };
    let instr = |ins: Instr, read: &mut dyn FnMut(Reg)| {
        if !matches!(ins, Instr::Newton { .. }) {
            let (kind, _, s) = split(ins);
            s[..arity(kind)].iter().for_each(|&r| read(r));
        }
    };
    for op in &plan.ops {
        match *op {
            Op::One(ins) => instr(ins, &mut read),
            Op::Range(i) => {
                let g = &plan.ranges[i as usize];
                (0..g.n).for_each(|j| instr(g.at(j), &mut read));
            }
            Op::Arm { i, .. } => {
                let arm = &plan.arms[i as usize];
                [arm.c, arm.a, arm.b].into_iter().for_each(&mut read);
                for &ins in arm.then_instrs.iter().chain(&arm.else_instrs) {
                    instr(ins, &mut read);
                }
            }
        }
    }
    io.results.iter().for_each(|&r| read(r as Reg));
    reads
}

/// Per register, whether `plan` writes it outside arms (so on every path).
fn written(plan: &Plan, n_regs: usize) -> Vec<bool> {
    let mut written = vec![false; n_regs];
    let mut write = |r: Reg| {
        if let Some(w) = written.get_mut(r as usize) {
            *w = true;
        }
    };
    for op in &plan.ops {
        match *op {
            Op::One(Instr::Newton { .. }) => {}
            Op::One(ins) => write(split(ins).1),
            Op::Range(i) => {
                let g = &plan.ranges[i as usize];
                (0..g.n).for_each(|j| write(split(g.at(j)).1));
            }
            Op::Arm { d, .. } => write(d),
        }
    }
    written
}
