//! One plan as a Cranelift function: every op of the plan in order, as the step
//! interpreter runs it, each value also stored in its register.
//!
//! The function is `fn(regs, x, out, t, context)`: it writes `t` and the states into
//! their registers, runs the ops, and copies the results to `out` (states and results
//! beyond [`INLINE_IO`] are left to the caller's copy loops). Values stay in
//! machine registers between ops (a register read after its write in the same
//! function is the SSA value, not a load); every write is still stored, because Newton
//! blocks, later programs and the event code read the buffer. Each operation is the
//! same IEEE operation in the same order as in the interpreter (no fusing, no
//! reassociation; functions call the interpreter's own `call1`/`call2`), so results
//! are bit-identical.

use cranelift_codegen::ir::condcodes::{FloatCC, IntCC};
use cranelift_codegen::ir::{
    AbiParam, Function, InstBuilder, MemFlagsData, Signature, Value, types,
};
use cranelift_codegen::isa::TargetFrontendConfig;
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};

use super::calls;
use crate::interp::plan::{Kind, Lane, Op, Plan, Range, arity, slice_loop, split};
use crate::interp::program::{Cmp, Instr, Reg};
use crate::ode::Func;

/// Ranges of at most this many operations are unrolled; longer ones run as loops, as
/// straight-line code for a whole chain would not fit the instruction caches (a
/// 100-cell chain unrolled: 2470 instructions per call at a third of the hand-written
/// code's speed).
const UNROLL: usize = 16;

/// Groups of lanes a range loop does per trip.
const UNROLL_BY: u32 = 4;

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
) {
    let ptr = func.signature.params[0].value_type;
    let call_conv = func.signature.call_conv;
    let mut b = FunctionBuilder::new(func, ctx);
    let entry = b.create_block();
    b.append_block_params_for_function_params(entry);
    b.switch_to_block(entry);
    b.seal_block(entry);
    let params = b.block_params(entry).to_vec();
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
    };
    e.set(io.time, params[3]);
    let x = params[1];
    for (i, &reg) in inlined(io.states).iter().enumerate() {
        let v =
            e.b.ins()
                .load(types::F64, MemFlagsData::trusted(), x, offset(i));
        e.set(reg as Reg, v);
    }
    for op in &plan.ops {
        match *op {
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
    }
    let out = params[2];
    for (i, &reg) in inlined(io.results).iter().enumerate() {
        let v = e.get(reg as Reg);
        e.b.ins().store(MemFlagsData::trusted(), v, out, offset(i));
    }
    e.b.ins().return_(&[]);
    e.b.finalize(target);
}

/// The byte offset of element `i` of an `f64` array.
fn offset(i: usize) -> i32 {
    i32::try_from(i * 8).expect("a buffer of fewer than 2^28 values")
}

/// Emits ops, keeping the value of each register known in this block.
struct Emitter<'f> {
    b: FunctionBuilder<'f>,
    regs: Value,
    /// The `calls::Context` pointer, for the Newton callback.
    context: Value,
    ptr: types::Type,
    call_conv: cranelift_codegen::isa::CallConv,
    /// The SSA value each register holds, where one is known and dominates the code
    /// being emitted, and when it was last used (see [`WINDOW`]).
    known: Vec<Option<Known>>,
    /// Operations emitted so far.
    clock: usize,
    /// Values last used before this clock are not known (a Newton call came after).
    barrier: usize,
    /// While an arm is emitted: each change to `known`, with the entry it replaced, so
    /// that leaving the arm restores what was known before it.
    undo: Option<Vec<(usize, Option<Known>)>>,
    n_regs: usize,
}

/// A register's value as an SSA value, and the clock when it was last used.
type Known = (Value, usize);

/// A value last used more than this many operations ago is loaded again rather than
/// kept in a machine register: plans group independent operations by kind (for the
/// step interpreter's ranges), so a chain's values would otherwise all be live at
/// once and spill (chain_100: 619 ns per call kept, against 260 ns stepped).
const WINDOW: usize = 24;

impl Emitter<'_> {
    fn check(&self, r: Reg) -> usize {
        let r = r as usize;
        assert!(
            r < self.n_regs,
            "register {r} outside the buffer ({})",
            self.n_regs
        );
        r
    }

    fn get(&mut self, r: Reg) -> Value {
        let i = self.check(r);
        let v = match self.known[i] {
            Some((v, used)) if used >= self.barrier && self.clock - used <= WINDOW => v,
            _ => (self.b.ins()).load(types::F64, MemFlagsData::trusted(), self.regs, offset(i)),
        };
        self.remember(i, Some((v, self.clock)));
        v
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

    fn set(&mut self, r: Reg, v: Value) {
        let i = self.check(r);
        self.b
            .ins()
            .store(MemFlagsData::trusted(), v, self.regs, offset(i));
        self.remember(i, Some((v, self.clock)));
        self.clock += 1;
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

    fn instr(&mut self, ins: Instr) {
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
    fn compute(&mut self, kind: Kind, args: [Option<Value>; 3]) -> Value {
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

    /// Range `g` as a loop: one byte offset per distinct lane step, stepping through
    /// the buffer; two elements per iteration where every lane steps by one and the
    /// destination overlaps no source (`Range::unit`), the odd one after. What the
    /// loop writes is not known after it.
    fn range_loop(&mut self, g: &Range) {
        let lanes: Vec<Lane> = std::iter::once(g.d)
            .chain(g.s[..arity(g.kind)].iter().copied())
            .collect();
        for l in &lanes {
            let last = l.start as i64 + l.step as i64 * (g.n as i64 - 1);
            self.check(l.start);
            self.check(Reg::try_from(last).expect("a range inside the buffer"));
        }
        let width: u32 = if g.unit && slice_loop(g.kind) { 2 } else { 1 };
        let (ty, flags) = match width {
            2 => (types::F64X2, MemFlagsData::new().with_notrap()),
            _ => (types::F64, MemFlagsData::trusted()),
        };
        let mut steps: Vec<i32> = lanes.iter().map(|l| l.step).filter(|&s| s != 0).collect();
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
        let stride = |step: i32| i64::from(step) * 8 * i64::from(per_trip);
        let (body, exit) = (self.b.create_block(), self.b.create_block());
        let offsets: Vec<Value> = (steps.iter())
            .map(|_| self.b.append_block_param(body, types::I64))
            .collect();
        let zero = self.b.ins().iconst(types::I64, 0);
        let start: Vec<_> = steps.iter().map(|_| zero.into()).collect();
        self.b.ins().jump(body, &start);
        self.b.switch_to_block(body);
        let bases: Vec<Value> = (lanes.iter())
            .map(|l| match steps.binary_search(&l.step) {
                Ok(k) => self.b.ins().iadd(self.regs, offsets[k]),
                Err(_) => self.regs,
            })
            .collect();
        // Element `u * width` of this trip, in lane `l`.
        let at = |l: Lane, u: u32| {
            let reg = i64::from(l.start) + i64::from(l.step) * i64::from(u * width);
            offset(usize::try_from(reg).expect("a range inside the buffer"))
        };
        for u in 0..UNROLL_BY {
            let mut args = [None; 3];
            for ((arg, &l), &base) in args.iter_mut().zip(&lanes[1..]).zip(&bases[1..]) {
                let v = if l.step == 0 && width == 2 {
                    let v = self.b.ins().load(types::F64, flags, base, at(l, u));
                    self.b.ins().splat(ty, v)
                } else {
                    self.b.ins().load(ty, flags, base, at(l, u))
                };
                *arg = Some(v);
            }
            let v = self.compute(g.kind, args);
            (self.b.ins()).store(flags, v, bases[0], at(g.d, u));
        }
        let next: Vec<Value> = (steps.iter().zip(&offsets))
            .map(|(&step, &o)| {
                let by = self.b.ins().iconst(types::I64, stride(step));
                self.b.ins().iadd(o, by)
            })
            .collect();
        let end = self
            .b
            .ins()
            .iconst(types::I64, stride(counter) * i64::from(trips));
        let more = self.b.ins().icmp(IntCC::NotEqual, next[0], end);
        let again: Vec<_> = next.iter().map(|&v| v.into()).collect();
        self.b.ins().brif(more, body, &again, exit, &[]);
        self.b.seal_block(body);
        self.b.switch_to_block(exit);
        self.b.seal_block(exit);
        for k in 0..g.n {
            let r = g.d.start as i64 + g.d.step as i64 * k as i64;
            self.known[r as usize] = None;
        }
        self.clock += g.n as usize;
        (trips * per_trip..g.n).for_each(|j| self.instr(g.at(j)));
    }

    /// A call into the Newton solver, which reads and writes the buffer: nothing
    /// known before it is known after.
    fn newton(&mut self, block: u32) {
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
