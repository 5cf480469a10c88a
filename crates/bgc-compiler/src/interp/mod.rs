//! The interpreter: an `ode::System` lowered to register code, run as a
//! `bgc_runtime::System`.
//!
//! [`lower`] turns the DAG into flat instruction lists (one each for setup, rhs, roots,
//! outputs and the Jacobian) over one `f64` buffer; [`Program`] runs them. A call
//! copies `t` and `x` into their registers, runs its list and copies results out: no
//! hashing, string lookups or allocation.
//!
//! The plans run as machine code compiled in process (`native`, the default
//! [`Engine`]) or, where that is not available, step by step (`exec`): the same
//! operations in the same order on the same buffer, so the two give the same bits.

mod exec;
mod io;
pub mod lower;
mod native;
pub mod newton;
mod plan;
pub mod program;
mod regs;
mod step;

use std::collections::HashMap;
use std::sync::Arc;

use bgc_runtime::{Crossing, System};

use crate::ode::{self, CmpOp};
use exec::Solver;
use io::{Load, Store};
use newton::NewtonWork;
use plan::Plan;
use program::{Lowered, Reg, RegKind};
use regs::{Buffer, Regs};

/// A `--param` override the system cannot take.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    #[error("there is no parameter `{name}`; parameters that can be set: {}", list(.overridable))]
    Unknown {
        name: String,
        overridable: Vec<String>,
    },
    #[error(
        "parameter `{name}` is computed inside the model and cannot be set; parameters that can be set: {}",
        list(.overridable)
    )]
    NotOverridable {
        name: String,
        overridable: Vec<String>,
    },
}

fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

/// How a program runs its plans.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Engine {
    /// Machine code compiled in process (Cranelift), where the host is supported and
    /// the program not too large; else [`Engine::Steps`].
    #[default]
    Native,
    /// The step interpreter.
    Steps,
}

/// An interpreted system, ready to simulate.
pub struct Program {
    code: Lowered,
    plans: Plans,
    regs: Buffer,
    solver: Solver,
    ops: Vec<CmpOp>,
    /// The held floors and ceils, whose values follow the modes in `code.modes`.
    helds: Vec<ode::Held>,
    pattern: Option<Vec<(u32, u32)>>,
    event_times: Vec<(f64, usize)>,
    state_names: Vec<String>,
    output_names: Vec<String>,
    origins: Vec<String>,
    /// Per Newton step, its variables' names, for the failure message.
    block_vars: Vec<String>,
    last_error: Option<String>,
    /// The experiment's settings for this run's param values.
    settings: ode::Settings,
    /// The plans as machine code, when the engine is native (shared by the programs
    /// [`Program::with_overrides`] makes).
    native: Option<Arc<native::NativeCode>>,
    /// Registers in use: the lowered ones and the plans' own.
    n_regs: usize,
}

impl Program {
    /// Lower `sys`, apply `overrides` (by param name) and evaluate the params in order,
    /// so params derived from overridden ones follow them.
    pub fn new(sys: &ode::System, overrides: &[(String, f64)]) -> Result<Program, ParamError> {
        Program::with_engine(sys, overrides, Engine::default())
    }

    /// [`Program::new`], running its plans on `engine` where it can.
    pub fn with_engine(
        sys: &ode::System,
        overrides: &[(String, f64)],
        engine: Engine,
    ) -> Result<Program, ParamError> {
        let overridden = resolve_overrides(sys, overrides)?;
        let code = lower::lower(sys);
        let mut solver = Solver::new(&code);
        let mut regs = param_values(&code, &overridden, &mut solver);
        let values: Vec<f64> = code.params.iter().map(|p| regs[p.reg as usize]).collect();
        let settings = crate::settings::settings_at(sys, &values);
        let event_times = event_times(&code, &regs);
        let state_names: Vec<String> = sys.states.iter().map(|s| s.name.clone()).collect();
        let output_names = if sys.outputs.is_empty() {
            state_names.clone()
        } else {
            sys.outputs.iter().map(|o| o.name.clone()).collect()
        };
        let block_vars = sys
            .steps
            .iter()
            .filter_map(|s| match s {
                ode::Step::Newton { vars, .. } => Some(
                    vars.iter()
                        .map(|v| format!("`{}`", sys.vars[*v as usize].name))
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
                ode::Step::Assign { .. } => None,
            })
            .collect();
        // Each program's results get registers of their own past the lowered ones.
        let persistent: Vec<bool> = (code.regs.iter())
            .map(|k| {
                matches!(
                    k,
                    RegKind::Const(_) | RegKind::Param(_) | RegKind::Derived(_)
                )
            })
            .collect();
        let mut next = code.regs.len();
        let [rhs, roots, outputs, jacobian] = [
            (&code.rhs, &code.derivatives),
            (&code.roots, &code.guards),
            (&code.outputs, &code.output_values),
            (&code.jacobian, &code.jacobian_values),
        ]
        .map(|(program, results)| {
            let plan = plan::plan(program, results, &persistent, &code.states, &mut next);
            Run::new(plan, &code.states)
        });
        let plans = Plans {
            rhs,
            roots,
            outputs,
            jacobian,
        };
        regs.resize(next, 0.0);
        fill(&plans, &mut regs);
        let native = match engine {
            Engine::Native => {
                compile_native(&plans, code.time, code.regs.len(), regs.len()).map(Arc::new)
            }
            Engine::Steps => None,
        };
        Ok(Program {
            plans,
            native,
            n_regs: regs.len(),
            regs: Buffer::new(regs),
            solver,
            ops: sys.relations.iter().map(|r| r.op).collect(),
            helds: sys.helds.clone(),
            pattern: sys
                .jacobian
                .as_ref()
                .map(|j| j.iter().map(|e| (e.row, e.col)).collect()),
            event_times,
            state_names,
            output_names,
            origins: sys.relations.iter().map(|r| r.origin.clone()).collect(),
            block_vars,
            last_error: None,
            settings,
            code,
        })
    }

    /// This program with other `overrides` (by param name) for `sys`, the system it
    /// was built from: the lowered code, the plans and the native code are shared or
    /// copied, only the params and what follows from them are evaluated again. A
    /// sweep's grid points cost one build (the native compile is most of it:
    /// BENCHMARKS.md) instead of one each.
    pub fn with_overrides(
        &self,
        sys: &ode::System,
        overrides: &[(String, f64)],
    ) -> Result<Program, ParamError> {
        let overridden = resolve_overrides(sys, overrides)?;
        let mut solver = Solver::new(&self.code);
        let mut regs = param_values(&self.code, &overridden, &mut solver);
        let values: Vec<f64> = (self.code.params.iter())
            .map(|p| regs[p.reg as usize])
            .collect();
        regs.resize(self.n_regs, 0.0);
        fill(&self.plans, &mut regs);
        Ok(Program {
            code: self.code.clone(),
            plans: self.plans.clone(),
            event_times: event_times(&self.code, &regs),
            regs: Buffer::new(regs),
            solver,
            ops: self.ops.clone(),
            helds: self.helds.clone(),
            pattern: self.pattern.clone(),
            state_names: self.state_names.clone(),
            output_names: self.output_names.clone(),
            origins: self.origins.clone(),
            block_vars: self.block_vars.clone(),
            last_error: None,
            settings: crate::settings::settings_at(sys, &values),
            native: self.native.clone(),
            n_regs: self.n_regs,
        })
    }

    /// The experiment's settings, evaluated after the overrides (`stop = T` follows
    /// `--param T=4`).
    pub fn settings(&self) -> &ode::Settings {
        &self.settings
    }

    pub fn state_names(&self) -> &[String] {
        &self.state_names
    }

    /// The recorded columns: the outputs, or every state when the model has none.
    pub fn output_names(&self) -> &[String] {
        &self.output_names
    }

    /// Where relation (guard) `i` came from, for messages.
    pub fn root_origin(&self, i: usize) -> &str {
        &self.origins[i]
    }

    /// Why the last evaluation produced NaN on purpose (a Newton block that failed).
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The engine the plans run on (native code may fall back to steps).
    pub fn engine(&self) -> Engine {
        match self.native {
            Some(_) => Engine::Native,
            None => Engine::Steps,
        }
    }

    /// The lowered code (for inspection and the code generator's tests).
    pub fn lowered(&self) -> &Lowered {
        &self.code
    }

    /// Run one of the runtime programs at (t, x) and copy its results to `out`.
    /// Inlined into each caller, so `which` is known there and choosing the plan costs
    /// nothing per call.
    #[inline(always)]
    fn eval(&mut self, t: f64, x: &[f64], which: Which, out: &mut [f64]) {
        let run = match which {
            Which::Rhs => &self.plans.rhs,
            Which::Roots => &self.plans.roots,
            Which::Outputs => &self.plans.outputs,
            Which::Jacobian => &self.plans.jacobian,
        };
        if let Some(native) = &self.native
            && native.run(
                which as usize,
                self.regs.slice_mut(),
                &mut self.solver,
                (t, x),
                out,
                (&run.load, &run.store),
            )
        {
            if self.solver.failure.is_some() {
                self.record_failure(t);
            }
            return;
        }
        let time = self.code.time;
        // One match on the buffer per call; everything below is monomorphic.
        let solver = &mut self.solver;
        match &mut self.regs {
            Buffer::Small(r) => call(&mut **r, run, time, solver, (t, x), out),
            Buffer::Large(r) => call(&mut r[..], run, time, solver, (t, x), out),
        }
        if self.solver.failure.is_some() {
            self.record_failure(t);
        }
    }

    #[cold]
    #[inline(never)]
    fn record_failure(&mut self, t: f64) {
        let Some((block, why)) = self.solver.failure.take() else {
            return;
        };
        self.last_error = Some(format!(
            "the algebraic loop in {} {why} at t = {t}",
            self.block_vars[block as usize]
        ));
    }

    fn read(&self, regs: &[program::Reg], out: &mut [f64]) {
        let values = self.regs.slice();
        for (o, &r) in out.iter_mut().zip(regs) {
            *o = values[r as usize];
        }
    }
}

/// Load (t, x) into `r`, run the plan and copy its results to `out`.
#[inline(always)]
fn call<R: Regs + ?Sized>(
    r: &mut R,
    run: &Run,
    time: Reg,
    solver: &mut Solver,
    (t, x): (f64, &[f64]),
    out: &mut [f64],
) {
    r.set(time, t);
    run.load.run(r, x);
    exec::run(&run.plan, r, solver);
    run.store.run(r, out);
}

/// The registers of `code` with its constants, the params (`overridden` where given,
/// else computed in order) and the setup program's hoisted values.
fn param_values(code: &Lowered, overridden: &[Option<f64>], solver: &mut Solver) -> Vec<f64> {
    let mut regs = vec![0.0; code.regs.len()];
    for (slot, kind) in regs.iter_mut().zip(&code.regs) {
        if let RegKind::Const(v) = *kind {
            *slot = v;
        }
    }
    for (param, value) in code.params.iter().zip(overridden) {
        match value {
            Some(v) => regs[param.reg as usize] = *v,
            None => exec::run(&Plan::scalar(&param.code), &mut regs[..], solver),
        }
    }
    exec::run(&Plan::scalar(&code.setup), &mut regs[..], solver);
    solver.failure = None;
    regs
}

/// The times of the relations of `t` alone, from the registers holding them.
fn event_times(code: &Lowered, regs: &[f64]) -> Vec<(f64, usize)> {
    (code.event_times.iter().enumerate())
        .filter_map(|(i, r)| r.map(|r| (regs[r as usize], i)))
        .collect()
}

/// Values fixed for the run, repeated where ranges read them side by side.
fn fill(plans: &Plans, regs: &mut [f64]) {
    for run in [&plans.rhs, &plans.roots, &plans.outputs, &plans.jacobian] {
        for &(block, n, reg) in &run.plan.fills {
            let v = regs[reg as usize];
            regs[block..block + n].fill(v);
        }
    }
}

/// The four plans as machine code, unless they are too large or the host has no
/// native back end.
/// `n_lowered`: the lowered registers, which come before the plans' own.
fn compile_native(
    plans: &Plans,
    time: Reg,
    n_lowered: usize,
    n_regs: usize,
) -> Option<native::NativeCode> {
    let runs = [&plans.rhs, &plans.roots, &plans.outputs, &plans.jacobian];
    let size: usize = runs.iter().map(|r| native::size(&r.plan)).sum();
    // The code addresses registers by 32-bit byte offsets.
    if size > native::MAX_OPS || n_regs >= 1 << 28 {
        return None;
    }
    let io: Vec<(Vec<usize>, Vec<usize>)> = (runs.iter())
        .map(|r| (r.load.targets(), r.store.sources()))
        .collect();
    let with_io: Vec<(&Plan, native::Io)> = (runs.iter().zip(&io).enumerate())
        .map(|(k, (r, (states, results)))| {
            let io = native::Io {
                time,
                states,
                results,
                first_private: n_lowered,
                // The event code reads the roots (plan 1) from the buffer. Today it
                // does so only after calls with an empty `out`, which run stepped;
                // the native roots keep them there too, so that no later caller
                // reads a stale buffer (no test can tell the difference now).
                buffer_results: k == 1,
            };
            (&r.plan, io)
        })
        .collect();
    native::compile(&with_io, n_regs)
}

/// A plan with how its states come in and its results go out.
#[derive(Clone)]
struct Run {
    plan: Plan,
    load: Load,
    store: Store,
}

impl Run {
    fn new(plan: Plan, states: &[Reg]) -> Run {
        Run {
            load: Load::new(&plan, states),
            store: Store::new(&plan),
            plan,
        }
    }
}

/// The runtime programs, scheduled for the interpreter.
#[derive(Clone)]
struct Plans {
    rhs: Run,
    roots: Run,
    outputs: Run,
    jacobian: Run,
}

/// Which runtime program to run.
#[derive(Clone, Copy)]
enum Which {
    Rhs,
    Roots,
    Outputs,
    Jacobian,
}

/// Per param, its overriding value; errors name the params that can be set.
pub(crate) fn resolve_overrides(
    sys: &ode::System,
    overrides: &[(String, f64)],
) -> Result<Vec<Option<f64>>, ParamError> {
    let by_name: HashMap<&str, usize> = sys
        .params
        .iter()
        .enumerate()
        .map(|(i, p)| (p.name.as_str(), i))
        .collect();
    let settable = || {
        sys.params
            .iter()
            .filter(|p| p.overridable)
            .map(|p| p.name.clone())
            .collect()
    };
    let mut values = vec![None; sys.params.len()];
    for (name, value) in overrides {
        match by_name.get(name.as_str()) {
            None => {
                return Err(ParamError::Unknown {
                    name: name.clone(),
                    overridable: settable(),
                });
            }
            Some(&i) if !sys.params[i].overridable => {
                return Err(ParamError::NotOverridable {
                    name: name.clone(),
                    overridable: settable(),
                });
            }
            Some(&i) => values[i] = Some(*value),
        }
    }
    Ok(values)
}

impl Program {
    /// Each held floor or ceil's integer becomes the one nearest its argument at
    /// (t, x), from its guard `a - c` (`ode::Held::refreshed`); again while one
    /// changes, as a held value may read another.
    fn refresh_helds(&mut self, t: f64, x: &[f64]) {
        let n = self.ops.len();
        for _ in 0..=self.helds.len() {
            if self.helds.is_empty() {
                return;
            }
            self.eval(t, x, Which::Roots, &mut []);
            let mut changed = false;
            for (i, h) in self.helds.iter().enumerate() {
                let g = self.regs.slice()[self.plans.roots.plan.result(h.mid as usize)];
                let reg = self.code.modes[n + i] as usize;
                let k = self.regs.slice()[reg];
                let next = h.refreshed(k, g);
                changed |= next.to_bits() != k.to_bits();
                self.regs.slice_mut()[reg] = next;
            }
            if !changed {
                return;
            }
        }
    }
}

impl System for Program {
    fn n_states(&self) -> usize {
        self.code.states.len()
    }

    fn n_roots(&self) -> usize {
        self.code.guards.len()
    }

    fn n_outputs(&self) -> usize {
        self.code.output_values.len()
    }

    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        self.solver.work.iter_mut().for_each(NewtonWork::reset);
        self.last_error = None;
        self.read(&self.code.init, x);
    }

    fn init_modes(&mut self, t: f64, x: &[f64]) {
        self.refresh_helds(t, x);
        self.eval(t, x, Which::Roots, &mut []);
        for (i, op) in self.ops.iter().enumerate() {
            let g = self.regs.slice()[self.plans.roots.plan.result(i)];
            self.regs.slice_mut()[self.code.modes[i] as usize] =
                if op.holds(g) { 1.0 } else { 0.0 };
        }
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.eval(t, x, Which::Rhs, dx);
    }

    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        self.pattern.as_deref()
    }

    fn jacobian(&mut self, t: f64, x: &[f64], values: &mut [f64]) {
        self.eval(t, x, Which::Jacobian, values);
    }

    fn roots(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        self.eval(t, x, Which::Roots, g);
    }

    fn time_events(&mut self, t0: f64, t_end: f64, out: &mut Vec<(f64, usize)>) {
        out.extend(
            self.event_times
                .iter()
                .filter(|(t, _)| (t0..=t_end).contains(t)),
        );
    }

    fn apply_event(&mut self, t: f64, x: &mut [f64], crossings: &[Crossing]) -> bool {
        for c in crossings {
            let on = self.ops[c.root].after_crossing(c.rising);
            self.set_mode(c.root, on);
        }
        if !self.helds.is_empty() {
            self.refresh_helds(t, x);
            // A held value's three relations read it: their modes follow its new value.
            self.eval(t, x, Which::Roots, &mut []);
            for i in 0..self.helds.len() {
                let h = self.helds[i];
                for r in h.relations().map(|r| r as usize) {
                    let g = self.regs.slice()[self.plans.roots.plan.result(r)];
                    let on = self.ops[r].holds(g);
                    self.set_mode(r, on);
                }
            }
        }
        true
    }

    fn mode(&self, root: usize) -> bool {
        self.regs.slice()[self.code.modes[root] as usize] != 0.0
    }

    fn set_mode(&mut self, root: usize, value: bool) {
        self.regs.slice_mut()[self.code.modes[root] as usize] = if value { 1.0 } else { 0.0 };
    }

    fn outputs(&mut self, t: f64, x: &[f64], y: &mut [f64]) {
        self.eval(t, x, Which::Outputs, y);
    }
}
