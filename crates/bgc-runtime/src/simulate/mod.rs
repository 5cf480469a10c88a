//! The driver: steps a method across [t0, t_end], lands on time events, locates state
//! events, switches modes, detects chattering and slides, and records the trace.
//!
//! `SolverKind::Auto` starts with Dopri5 and switches to Radau5 for the rest of the run
//! when Hairer's stiffness test fires (h·|λ| ≥ 3.25 on 15 accepted steps) or when more
//! than half of at least 100 attempts were rejected. A plain `Dopri5` run keeps going
//! and reports when the test fired in `Stats::stiff_at`.

use std::sync::atomic::Ordering;
use std::time::Instant;

mod switching;

use crate::chatter::ChatterWatch;
use crate::error::SimError;
use crate::events::{GuardMonitor, SAMPLES};
use crate::field::{Field, Model, VIRTUAL_GUARDS};
use crate::options::{Options, SolverKind};
use crate::output::Recorder;
use crate::solver::{self, Attempt, RejectCause, Stepper, Tolerance, step_control};
use crate::system::System;
use crate::trace::Trace;

/// Integrate `sys` over `[opts.t0, opts.t_end]`. Failures end the run with
/// `trace.status = Err(…)`, keeping the rows computed so far. `progress(t)` is called
/// every 1000 accepted steps.
pub fn simulate<S: System + ?Sized>(
    sys: &mut S,
    opts: &Options,
    progress: &mut dyn FnMut(f64),
) -> Trace {
    let started = Instant::now();
    let mut trace = Trace::new(sys.n_outputs());
    let mut run = Run::new(sys, opts, started);
    let status = run.run(&mut trace, progress);
    run.finish_stats(&mut trace);
    trace.status = status;
    trace.stats.wall_time = started.elapsed();
    trace
}

/// Smallest first step after a (re)start, relative to max(1, |t|).
const RESTART_STEP_FLOOR: f64 = 1e-10;

struct Run<'o, 's, S: System + ?Sized> {
    opts: &'o Options,
    started: Instant,
    model: Model<'s, S>,
    stepper: Box<dyn Stepper>,
    retired_lu: u64,
    auto_pending: bool,
    tol: Tolerance,
    monitor: GuardMonitor,
    chatter: ChatterWatch,
    recorder: Recorder,
    /// Scheduled times (ascending) with the roots each one fires.
    time_events: Vec<(f64, Vec<usize>)>,
    next_time_event: usize,
    slide_started: f64,
    /// Longest step allowed since a guard was seen crossing several times between two
    /// samples; it doubles with every step that locates no event.
    resolution_cap: f64,
    t: f64,
    x: Vec<f64>,
    f: Vec<f64>,
    /// Scratch: a state on the step's dense output, and the guards at a restart.
    x_scratch: Vec<f64>,
    g_scratch: Vec<f64>,
    h: f64,
    last_cause: RejectCause,
    steps: u64,
    rejected: u64,
    events: u64,
    sliding_time: f64,
}

impl<'o, 's, S: System + ?Sized> Run<'o, 's, S> {
    fn new(sys: &'s mut S, opts: &'o Options, started: Instant) -> Run<'o, 's, S> {
        let n = sys.n_states();
        let span = opts.t_end - opts.t0;
        let fixed_step = opts
            .max_step
            .or(opts.interval)
            .filter(|h| *h > 0.0)
            .unwrap_or(span / 1000.0);
        let model = Model::new(sys);
        let n_guards = model.n_guards();
        let mut monitor = GuardMonitor::new(n_guards);
        // The sliding exits are constant until a slide starts (enter_sliding).
        for excluded in &mut monitor.excluded[n_guards - VIRTUAL_GUARDS..] {
            *excluded = true;
        }
        for departs in &mut monitor.departs[n_guards - VIRTUAL_GUARDS..] {
            *departs = false;
        }
        Run {
            opts,
            started,
            stepper: solver::new_stepper(opts.solver, n, fixed_step),
            retired_lu: 0,
            auto_pending: opts.solver == SolverKind::Auto,
            tol: Tolerance {
                rtol: opts.rtol,
                atol: opts.atol,
                max_step: opts.max_step.filter(|h| *h > 0.0).unwrap_or(f64::INFINITY),
            },
            monitor,
            chatter: ChatterWatch::new(n_guards, span),
            recorder: Recorder::new(opts.t0, opts.t_end, opts.interval, model.sys.n_outputs(), n),
            model,
            time_events: Vec::new(),
            next_time_event: 0,
            slide_started: opts.t0,
            resolution_cap: f64::INFINITY,
            t: opts.t0,
            x: vec![0.0; n],
            f: vec![0.0; n],
            x_scratch: vec![0.0; n],
            g_scratch: vec![0.0; n_guards],
            h: 0.0,
            last_cause: RejectCause::Error,
            steps: 0,
            rejected: 0,
            events: 0,
            sliding_time: 0.0,
        }
    }

    fn finish_stats(&self, trace: &mut Trace) {
        let stats = &mut trace.stats;
        stats.steps = self.steps;
        stats.rejected = self.rejected;
        stats.rhs_evals = self.model.rhs_evals;
        stats.jacobian_evals = self.model.jacobian_evals;
        stats.lu_decompositions = self.retired_lu + self.stepper.lu_decompositions();
        stats.events = self.events;
        // Auto acts on the test (it switches) rather than reporting it.
        if self.opts.solver == SolverKind::Dopri5
            && let Some((t, steps)) = self.stepper.stiff_since()
        {
            stats.stiff_at = Some(t);
            stats.stiff_steps = steps;
        }
        // An episode still open when the run ends counts up to where it ended.
        let open_episode = if self.model.sliding.is_some() {
            self.t - self.slide_started
        } else {
            0.0
        };
        stats.sliding_time = self.sliding_time + open_episode;
    }

    fn run(&mut self, trace: &mut Trace, progress: &mut dyn FnMut(f64)) -> Result<(), SimError> {
        let (t0, t_end) = (self.opts.t0, self.opts.t_end);
        self.model.sys.initial_state(t0, &mut self.x);
        if let Some((state, value)) = solver::first_non_finite(&self.x) {
            return Err(SimError::NonFiniteState {
                state,
                value,
                t: t0,
            });
        }
        self.model.sys.init_modes(t0, &self.x);
        self.recorder.start(&mut self.model, trace, &self.x)?;
        if t_end.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
            return Ok(());
        }
        self.schedule_time_events();
        self.restart()?;
        while self.t < t_end {
            self.check_limits()?;
            let target = self
                .time_events
                .get(self.next_time_event)
                .map_or(t_end, |e| e.0);
            // The guards' resolution limits, never below the restart floor: a relay
            // chattering at round-off must not shrink the step to underflow.
            let resolution = (self.resolution_cap.min(self.chatter.step_limit(self.t)))
                .max(RESTART_STEP_FLOOR * self.t.abs().max(1.0));
            let mut h = self.h.min(self.tol.max_step);
            // A step the guards' limits shorten gets every guard sample (events.rs).
            let thorough = resolution < h;
            h = h.min(resolution);
            // Stretch a step by up to 1% to land on the target rather than leave a
            // sliver, but never beyond max_step: then split the rest in two.
            let near = self.t + 1.01 * h >= target;
            let landing = near && target - self.t <= self.tol.max_step;
            if landing {
                h = target - self.t;
            } else if near {
                h = 0.5 * (target - self.t);
            }
            if step_control::underflows(h, self.t) {
                if landing {
                    // An event left us within round-off of the target: step onto it
                    // without integrating (the state moves by O(1e-14·|f|)).
                    self.snap_to(trace, target)?;
                    continue;
                }
                return Err(self.underflow_error(h));
            }
            let (t, h_before) = (self.t, h);
            let outcome = self
                .stepper
                .attempt(&mut self.model, t, &self.x, &self.f, h, &self.tol);
            match outcome {
                Attempt::Accepted { h_next } => {
                    let t_new = if landing { target } else { t + h };
                    let on_time_event = landing && target < t_end;
                    self.accept(trace, t_new, h_next, on_time_event, thorough)?;
                    if self.steps.is_multiple_of(1000) {
                        progress(self.t);
                    }
                }
                Attempt::Rejected { h_next, cause } => {
                    self.rejected += 1;
                    self.last_cause = cause;
                    self.h = h_next;
                }
                Attempt::NonFinite {
                    t: t_bad,
                    state,
                    value,
                } => {
                    self.rejected += 1;
                    let distance = t_bad - t;
                    if distance <= 1e-9 * t.abs().max(1.0)
                        || step_control::underflows(0.5 * distance, t)
                    {
                        return Err(SimError::NonFiniteDerivative {
                            state,
                            value,
                            t: t_bad,
                        });
                    }
                    self.h = 0.5 * distance.min(h_before);
                }
            }
        }
        Ok(())
    }

    /// Move to `target` (a hair away) without a step, then fire its time event if any.
    fn snap_to(&mut self, trace: &mut Trace, target: f64) -> Result<(), SimError> {
        self.t = target;
        let fires = target < self.opts.t_end;
        self.recorder
            .snap(&mut self.model, trace, (target, &self.x), fires)?;
        if target < self.opts.t_end {
            self.time_event(trace)?;
        }
        Ok(())
    }

    fn check_limits(&self) -> Result<(), SimError> {
        let t = self.t;
        if let Some(cancel) = &self.opts.cancel
            && cancel.load(Ordering::Relaxed)
        {
            return Err(SimError::Cancelled { t });
        }
        if let Some(limit) = self.opts.timeout
            && self.started.elapsed() >= limit
        {
            return Err(SimError::Timeout { t });
        }
        if self.steps + self.rejected >= self.opts.max_steps {
            return Err(SimError::MaxSteps {
                t,
                max_steps: self.opts.max_steps,
            });
        }
        Ok(())
    }

    fn underflow_error(&self, h: f64) -> SimError {
        let t = self.t;
        match self.last_cause {
            RejectCause::Newton => SimError::NewtonFailure { t },
            RejectCause::Singular => SimError::SingularMatrix { t },
            RejectCause::Error => SimError::StepSizeUnderflow {
                t,
                h,
                state: self.fastest_state(),
            },
        }
    }

    /// The state with the largest |ẋ|/(atol + rtol·|x|) at the current point (finite
    /// values only; `None` without states).
    fn fastest_state(&self) -> Option<usize> {
        let (rtol, atol) = (self.tol.rtol, self.tol.atol);
        self.x
            .iter()
            .zip(&self.f)
            .map(|(x, f)| f.abs() / (atol + rtol * x.abs()))
            .enumerate()
            .filter(|(_, rate)| rate.is_finite())
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// Collect the scheduled events strictly inside (t0, t_end), grouped by time.
    fn schedule_time_events(&mut self) {
        let (t0, t_end) = (self.opts.t0, self.opts.t_end);
        let mut raw = Vec::new();
        self.model.sys.time_events(t0, t_end, &mut raw);
        let n_roots = self.model.sys.n_roots();
        raw.retain(|&(t, root)| t.is_finite() && t > t0 && t < t_end && root < n_roots);
        raw.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (t, root) in raw {
            self.monitor.excluded[root] = true;
            match self.time_events.last_mut() {
                Some((last, roots)) if *last == t => {
                    if !roots.contains(&root) {
                        roots.push(root);
                    }
                }
                _ => self.time_events.push((t, vec![root])),
            }
        }
    }

    /// Start afresh from (t, x): new derivative, guard signs, method history and step.
    fn restart(&mut self) -> Result<(), SimError> {
        let (t, n) = (self.t, self.x.len());
        self.model.rhs(t, &self.x, &mut self.f);
        if let Some((state, value)) = solver::first_non_finite(&self.f) {
            return Err(SimError::NonFiniteDerivative { state, value, t });
        }
        self.model.guards(t, &self.x, &mut self.g_scratch);
        self.monitor.restart(&self.g_scratch);
        self.stepper.reset();
        let remaining = self.opts.t_end - t;
        self.h = match (self.stepper.fixed_step(), self.opts.initial_step) {
            (Some(step), _) => step,
            (None, Some(h0)) if h0 > 0.0 => h0,
            _ if n == 0 => remaining,
            _ => {
                let order = self.stepper.order();
                let guess = step_control::initial_step(
                    &mut self.model,
                    t,
                    &self.x,
                    &self.f,
                    order,
                    &self.tol,
                    remaining,
                );
                // A state near zero with a tiny atol makes `hinit` guess steps near the
                // underflow limit; start no smaller than 100 event-location widths.
                guess
                    .max(RESTART_STEP_FLOOR * t.abs().max(1.0))
                    .min(remaining)
            }
        };
        Ok(())
    }

    fn accept(
        &mut self,
        trace: &mut Trace,
        t_new: f64,
        h_next: f64,
        on_time_event: bool,
        thorough: bool,
    ) -> Result<(), SimError> {
        self.steps += 1;
        let t = self.t;
        if let Some((state, value)) = solver::first_non_finite(self.stepper.x_new()) {
            return Err(SimError::NonFiniteState {
                state,
                value,
                t: t_new,
            });
        }
        if let Some((state, value)) = solver::first_non_finite(self.stepper.f_new()) {
            return Err(SimError::NonFiniteDerivative {
                state,
                value,
                t: t_new,
            });
        }
        let stepper = &self.stepper;
        let model = &mut self.model;
        let xs = &mut self.x_scratch;
        // Without guards (and not sliding) there is nothing to sample.
        let watching = model.sys.n_roots() > 0 || model.sliding.is_some();
        let mut sample = |tau: f64, g: &mut [f64]| {
            if tau == t_new {
                xs.copy_from_slice(stepper.x_new());
            } else {
                stepper.dense().eval(tau, xs);
            }
            model.guards(tau, xs, g);
        };
        let located = if watching {
            self.monitor.scan(t, t_new, thorough, &mut sample)
        } else {
            None
        };
        if let Some(event) = located {
            let h = t_new - t;
            let retry = h / SAMPLES as f64;
            if event.unresolved && retry >= RESTART_STEP_FLOOR * t.abs().max(1.0) {
                // A guard crossed several times between two samples: the step cannot
                // resolve it. Retry with the sample spacing as the step, so the first
                // crossing is the one found (a storm then shows as chattering).
                self.steps -= 1;
                self.rejected += 1;
                self.stepper.reset();
                self.h = retry;
                self.resolution_cap = retry;
                return Ok(());
            }
            let mut x_event = vec![0.0; self.x.len()];
            self.stepper.dense().eval(event.t, &mut x_event);
            self.recorder.step(
                &mut self.model,
                trace,
                self.stepper.dense(),
                (event.t, &x_event),
                true,
            )?;
            let crossings = self.switching(event.t, &x_event, event.crossings, &event.departures);
            return self.state_event(trace, event.t, x_event, &crossings);
        }
        self.recorder.step(
            &mut self.model,
            trace,
            self.stepper.dense(),
            (t_new, self.stepper.x_new()),
            on_time_event,
        )?;
        self.resolution_cap *= 2.0;
        self.t = t_new;
        self.x.copy_from_slice(self.stepper.x_new());
        self.f.copy_from_slice(self.stepper.f_new());
        self.h = h_next;
        if on_time_event {
            self.time_event(trace)?;
        }
        if self.auto_pending {
            let attempts = self.steps + self.rejected;
            if self.stepper.stiff_since().is_some()
                || (attempts >= 100 && 2 * self.rejected > attempts)
            {
                self.auto_pending = false;
                self.retired_lu += self.stepper.lu_decompositions();
                self.stepper = solver::new_stepper(SolverKind::Radau5, self.x.len(), 0.0);
            }
        }
        Ok(())
    }
}
