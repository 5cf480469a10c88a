//! The interpreter: an `ode::System` lowered to register code, run as a
//! `bgc_runtime::System`.
//!
//! [`lower`] turns the DAG into flat instruction lists (one each for setup, rhs, roots,
//! outputs and the Jacobian) over one `f64` buffer; [`Program`] runs them. A call
//! copies `t` and `x` into their registers, runs its list and copies results out: no
//! hashing, string lookups or allocation.

mod exec;
pub mod lower;
pub mod newton;
mod plan;
pub mod program;
mod regs;
mod step;

use std::collections::HashMap;

use bgc_runtime::{Crossing, System};

use crate::ode::{self, CmpOp};
use exec::Solver;
use newton::{NewtonFailure, NewtonWork};
use plan::{Layout, Plan};
use program::{Lowered, RegKind};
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

/// An interpreted system, ready to simulate.
pub struct Program {
    code: Lowered,
    plans: Plans,
    /// The first state register when they are side by side (as lowering makes them).
    state_base: Option<usize>,
    regs: Buffer,
    solver: Solver,
    ops: Vec<CmpOp>,
    pattern: Option<Vec<(u32, u32)>>,
    event_times: Vec<(f64, usize)>,
    state_names: Vec<String>,
    output_names: Vec<String>,
    origins: Vec<String>,
    /// Per Newton step, its variables' names, for the failure message.
    block_vars: Vec<String>,
    last_error: Option<String>,
}

impl Program {
    /// Lower `sys`, apply `overrides` (by param name) and evaluate the params in order,
    /// so params derived from overridden ones follow them.
    pub fn new(sys: &ode::System, overrides: &[(String, f64)]) -> Result<Program, ParamError> {
        let overridden = resolve_overrides(sys, overrides)?;
        let code = lower::lower(sys);
        let mut regs = vec![0.0; code.regs.len()];
        for (slot, kind) in regs.iter_mut().zip(&code.regs) {
            if let RegKind::Const(v) = *kind {
                *slot = v;
            }
        }
        let mut solver = Solver {
            blocks: code.blocks.clone(),
            work: (code.newton_sizes.iter())
                .map(|&n| NewtonWork::new(n))
                .collect(),
            failure: None,
        };
        for (param, value) in code.params.iter().zip(&overridden) {
            match value {
                Some(v) => regs[param.reg as usize] = *v,
                None => exec::run(&Plan::scalar(&param.code), &mut regs[..], &mut solver),
            }
        }
        exec::run(&Plan::scalar(&code.setup), &mut regs[..], &mut solver);
        solver.failure = None;
        let event_times = (code.event_times.iter().enumerate())
            .filter_map(|(i, r)| r.map(|r| (regs[r as usize], i)))
            .collect();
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
            plan::plan(program, results, &persistent, &code.states, &mut next)
        });
        let plans = Plans {
            rhs,
            roots,
            outputs,
            jacobian,
        };
        regs.resize(next, 0.0);
        // Values fixed for the run, repeated where ranges read them side by side.
        for plan in [&plans.rhs, &plans.roots, &plans.outputs, &plans.jacobian] {
            for &(block, n, reg) in &plan.fills {
                let v = regs[reg as usize];
                regs[block..block + n].fill(v);
            }
        }
        let state_base = contiguous(&code.states);
        Ok(Program {
            plans,
            state_base,
            regs: Buffer::new(regs),
            solver,
            ops: sys.relations.iter().map(|r| r.op).collect(),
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
            code,
        })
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

    /// The lowered code (for inspection and the code generator's tests).
    pub fn lowered(&self) -> &Lowered {
        &self.code
    }

    /// Run one of the runtime programs at (t, x) and copy its results to `out`.
    /// Inlined into each caller, so `which` is known there and choosing the plan costs
    /// nothing per call.
    #[inline(always)]
    fn eval(&mut self, t: f64, x: &[f64], which: Which, out: &mut [f64]) {
        let plan = match which {
            Which::Rhs => &self.plans.rhs,
            Which::Roots => &self.plans.roots,
            Which::Outputs => &self.plans.outputs,
            Which::Jacobian => &self.plans.jacobian,
        };
        let parts = Parts {
            code: &self.code,
            state_base: self.state_base,
            plan,
        };
        // One match on the buffer per call; everything below is monomorphic.
        let solver = &mut self.solver;
        match &mut self.regs {
            Buffer::Small(r) => call(&mut **r, parts, solver, t, x, out),
            Buffer::Large(r) => call(&mut r[..], parts, solver, t, x, out),
        }
        if let Some((block, why)) = self.solver.failure.take() {
            self.record_failure(block, why, t);
        }
    }

    #[cold]
    #[inline(never)]
    fn record_failure(&mut self, block: u32, why: NewtonFailure, t: f64) {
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

/// Fewer states than this are loaded one by one.
const FEW: usize = 16;

/// What a call reads besides the registers.
struct Parts<'a> {
    code: &'a Lowered,
    state_base: Option<usize>,
    plan: &'a Plan,
}

/// Load (t, x) into `r`, run the plan and copy its results to `out`.
#[inline(always)]
fn call<R: Regs + ?Sized>(
    r: &mut R,
    p: Parts<'_>,
    solver: &mut Solver,
    t: f64,
    x: &[f64],
    out: &mut [f64],
) {
    r.set(p.code.time, t);
    if let Some((block, layout)) = p.plan.states {
        let n = p.code.states.len();
        let block = &mut r.slice()[block..block + n];
        match x.get(..n) {
            Some(x) => spread(x, block, layout),
            // Too few values (never from the runtime): those there, one by one.
            None => (x.iter().enumerate()).for_each(|(i, &v)| block[layout.at(i, n)] = v),
        }
    } else {
        load_states(r, &p, x);
    }
    exec::run(p.plan, r, solver);
    match &p.plan.gather {
        Some(regs) => {
            for (o, &reg) in out.iter_mut().zip(regs) {
                *o = r.get(reg);
            }
        }
        None => {
            let n = p.plan.n_out;
            let block = &r.slice()[p.plan.out..p.plan.out + n];
            match out.get_mut(..n) {
                Some(out) => collect(block, out, p.plan.out_layout),
                // Room for fewer (never from the runtime): those, one by one.
                None => (out.iter_mut().enumerate())
                    .for_each(|(i, o)| *o = block[p.plan.out_layout.at(i, n)]),
            }
        }
    }
}

/// `x` into the lowered state registers.
#[inline(always)]
fn load_states<R: Regs + ?Sized>(r: &mut R, p: &Parts<'_>, x: &[f64]) {
    match p.state_base {
        Some(base) => {
            let n = x.len().min(p.code.states.len());
            let block = &mut r.slice()[base..base + n];
            if n >= FEW {
                block.copy_from_slice(&x[..n]);
            } else {
                copy_few(block, x);
            }
        }
        _ => {
            for (&reg, &v) in p.code.states.iter().zip(x) {
                r.set(reg, v);
            }
        }
    }
}

/// `x` into `block` as `layout` places it (lane by lane).
fn spread(x: &[f64], block: &mut [f64], layout: Layout) {
    let k = layout.k as usize;
    let m = x.len() / k;
    if k == 2 {
        let (a, b) = block.split_at_mut(m);
        for ((pair, a), b) in x.chunks_exact(2).zip(a).zip(b) {
            (*a, *b) = (pair[0], pair[1]);
        }
        return;
    }
    for (lane, dst) in block.chunks_exact_mut(m.max(1)).enumerate() {
        for (d, &v) in dst.iter_mut().zip(x[lane..].iter().step_by(k)) {
            *d = v;
        }
    }
}

/// The inverse of [`spread`]: `block`, laid out by `layout`, into `out` in order.
#[inline(always)]
fn collect(block: &[f64], out: &mut [f64], layout: Layout) {
    let k = layout.k as usize;
    if k == 1 {
        if out.len() >= FEW {
            out.copy_from_slice(block);
        } else {
            copy_few(out, block);
        }
        return;
    }
    let m = out.len() / k;
    if k == 2 {
        let (a, b) = block.split_at(m);
        for ((pair, &a), &b) in out.chunks_exact_mut(2).zip(a).zip(b) {
            (pair[0], pair[1]) = (a, b);
        }
        return;
    }
    for (lane, src) in block.chunks_exact(m.max(1)).enumerate() {
        for (o, &v) in out[lane..].iter_mut().step_by(k).zip(src) {
            *o = v;
        }
    }
}

/// The first `dst.len()` values of `src` into `dst`, four per move: a few values are
/// cheaper copied inline than through a memcpy call, and groups of four took the
/// bicycle 30 instructions per call fewer than one value at a time (950 -> 920).
#[inline(always)]
fn copy_few(dst: &mut [f64], src: &[f64]) {
    let src = &src[..dst.len()];
    let (d4, d_rest) = dst.as_chunks_mut::<4>();
    let (s4, s_rest) = src.as_chunks::<4>();
    for (d, s) in d4.iter_mut().zip(s4) {
        *d = *s;
    }
    // The last one to three as one move of their exact size, not a loop.
    match (d_rest, s_rest) {
        ([d], [s]) => *d = *s,
        ([d0, d1], [s0, s1]) => (*d0, *d1) = (*s0, *s1),
        ([d0, d1, d2], [s0, s1, s2]) => (*d0, *d1, *d2) = (*s0, *s1, *s2),
        _ => {}
    }
}

/// The first of `regs` when they are consecutive.
fn contiguous(regs: &[program::Reg]) -> Option<usize> {
    let first = *regs.first()? as usize;
    let consecutive = regs
        .iter()
        .enumerate()
        .all(|(i, &r)| r as usize == first + i);
    consecutive.then_some(first)
}

/// The runtime programs, scheduled for the interpreter.
struct Plans {
    rhs: Plan,
    roots: Plan,
    outputs: Plan,
    jacobian: Plan,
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
fn resolve_overrides(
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
        self.eval(t, x, Which::Roots, &mut []);
        for (i, op) in self.ops.iter().enumerate() {
            let g = self.regs.slice()[self.plans.roots.result(i)];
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

    fn apply_event(&mut self, _t: f64, _x: &mut [f64], crossings: &[Crossing]) -> bool {
        for c in crossings {
            let on = self.ops[c.root].after_crossing(c.rising);
            self.set_mode(c.root, on);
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
