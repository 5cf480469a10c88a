//! The interpreter's native tier: each of a program's four plans compiled to machine
//! code in process with Cranelift when the program is built, so `bgc sim` runs at
//! near the generated crate's speed without a cargo build.
//!
//! The native code runs the same plan on the same register buffer as the step
//! interpreter and gives the same bits (see [`emit`]). It is used when the host is
//! one Cranelift supports and the program is not too large to compile quickly;
//! otherwise, and for a call whose slices are shorter than the plan needs, the step
//! interpreter runs instead.

#![allow(unsafe_code)]

mod calls;
mod emit;
mod fused;
mod loops;

use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::FunctionBuilderContext;
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{Linkage, Module, default_libcall_names};

pub(super) use calls::Context;
pub(super) use emit::Io;

use super::io::{Load, Store};
use super::plan::Plan;

/// Programs compiling to more operations than this (a range loop counted as the
/// elements it does not loop over, plus one) stay with the step interpreter.
/// Compiling costs about 11 µs per operation here (random programs of 900 to 8300
/// lowered instructions: 12 to 108 ms, linear), and saves a few ns per operation
/// and RHS evaluation: 20 000 bounds the wait at about 0.2 s, which a run of a few
/// thousand evaluations repays.
pub(super) const MAX_OPS: usize = 20_000;

/// A compiled plan: `(regs, x, out, t, context)`.
type PlanFn = unsafe extern "C" fn(*mut f64, *const f64, *mut f64, f64, *mut Context);

/// A plan's entry point and what it needs of the slices it is given.
struct Entry {
    code: PlanFn,
    n_states: usize,
    n_results: usize,
    /// Whether the code loads the states itself (else `Load::run` does, before).
    loads: bool,
    /// Whether the code writes `out` itself (else `Store::run` does, after).
    stores: bool,
}

/// The four plans' machine code, and the module that owns its memory.
pub(super) struct NativeCode {
    /// Behind a mutex only so that programs on several threads can share the code
    /// (a sweep's grid points): the module is touched again only to be freed.
    module: std::sync::Mutex<Option<JITModule>>,
    entries: Vec<Entry>,
    n_regs: usize,
}

impl std::fmt::Debug for NativeCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NativeCode")
            .field("plans", &self.entries.len())
            .finish()
    }
}

impl Drop for NativeCode {
    fn drop(&mut self) {
        let module = self
            .module
            .get_mut()
            .map_or_else(|e| e.into_inner().take(), Option::take);
        if let Some(module) = module {
            // SAFETY: the entry points die with `self`, and no call can be running
            // while `self` is being dropped (a call borrows it).
            unsafe { module.free_memory() };
        }
    }
}

/// The number of operations `plan` compiles to, loops counted once.
pub(super) fn size(plan: &Plan) -> usize {
    use super::plan::Op;
    (plan.ops.iter())
        .map(|op| match *op {
            Op::One(_) => 1,
            Op::Range(i) => emit::range_size(&plan.ranges[i as usize]),
            Op::Arm { i, .. } => {
                let arm = &plan.arms[i as usize];
                1 + arm.then_instrs.len() + arm.else_instrs.len()
            }
        })
        .sum()
}

/// Compile `plans` for a buffer of at least `n_regs` registers, or `None` when the
/// host has no Cranelift back end or the code cannot be compiled.
pub(super) fn compile(plans: &[(&Plan, Io)], n_regs: usize) -> Option<NativeCode> {
    let mut flags = settings::builder();
    flags.set("opt_level", "speed").ok()?;
    // Cranelift's IR verifier makes a mistake of this module's a fallback to steps
    // instead of wrong code; the test builds keep it, release builds skip its ~20 %
    // of the compile time (a 20 000-node random program: 108 -> 90 ms).
    let verify = if cfg!(debug_assertions) {
        "true"
    } else {
        "false"
    };
    flags.set("enable_verifier", verify).ok()?;
    let isa = cranelift_native::builder()
        .ok()?
        .finish(settings::Flags::new(flags))
        .ok()?;
    let mut module = JITModule::new(JITBuilder::with_isa(isa, default_libcall_names()));
    let ptr = module.target_config().pointer_type();
    let call_conv = module.target_config().default_call_conv;
    let mut context = module.make_context();
    let mut builder = FunctionBuilderContext::new();
    let mut ids = Vec::new();
    for (k, (plan, io)) in plans.iter().enumerate() {
        context.func.signature = emit::signature(ptr, call_conv);
        let target = module.target_config();
        let handles =
            emit::plan_function(&mut context.func, &mut builder, plan, io, n_regs, target);
        let id =
            (module.declare_function(&format!("plan{k}"), Linkage::Local, &context.func.signature))
                .ok()?;
        module.define_function(id, &mut context).ok()?;
        module.clear_context(&mut context);
        ids.push((id, io.states.len(), io.results.len(), handles));
    }
    module.finalize_definitions().ok()?;
    let entries = (ids.into_iter())
        .map(|(id, n_states, n_results, handles)| {
            let address = module.get_finalized_function(id);
            // SAFETY: `address` is the finalised code of a function declared with
            // `emit::signature`, which is `PlanFn`'s (pointers, pointers, f64, pointer
            // in the host's C calling convention).
            let code = unsafe { std::mem::transmute::<*const u8, PlanFn>(address) };
            Entry {
                code,
                n_states,
                n_results,
                loads: handles.states,
                stores: handles.results,
            }
        })
        .collect();
    Some(NativeCode {
        module: std::sync::Mutex::new(Some(module)),
        entries,
        n_regs,
    })
}

impl NativeCode {
    /// Run plan `k` at `(t, x)` on `regs`, writing its results to `out` (many states
    /// or results are copied by `load` and `store`, in Rust, rather than by code one
    /// instruction per value); `false` (nothing run) when a slice is too short.
    #[inline(always)]
    pub fn run(
        &self,
        k: usize,
        regs: &mut [f64],
        solver: &mut super::exec::Solver,
        (t, x): (f64, &[f64]),
        out: &mut [f64],
        (load, store): (&Load, &Store),
    ) -> bool {
        let entry = &self.entries[k];
        if regs.len() < self.n_regs || x.len() < entry.n_states || out.len() < entry.n_results {
            return false;
        }
        if !entry.loads {
            load.run(regs, x);
        }
        let mut context = Context {
            solver,
            regs: regs.as_mut_ptr(),
            n_regs: regs.len(),
        };
        // SAFETY: the code reads and writes registers below `n_regs` only (every index
        // is checked against it when emitted), reads `n_states` values of `x` and
        // writes `n_results` of `out`, all checked above; its Newton callback gets
        // `context`, which lives and is borrowed by nothing else until it returns.
        unsafe { (entry.code)(context.regs, x.as_ptr(), out.as_mut_ptr(), t, &mut context) };
        if !entry.stores {
            store.run(regs, out);
        }
        true
    }
}
