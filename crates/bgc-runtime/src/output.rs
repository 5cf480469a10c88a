//! Which instants become rows of the trace: the exact grid `t0 + k·interval` (plus
//! `t_end`) read off the dense output, or every accepted step and event instant.

use crate::error::SimError;
use crate::field::Model;
use crate::solver::{Dense, StepDense};
use crate::system::System;
use crate::trace::Trace;

/// The most output rows reserved up front.
const RESERVE_ROWS: f64 = 1e6;

pub(crate) struct Recorder {
    t0: f64,
    t_end: f64,
    interval: Option<f64>,
    next_k: u64,
    done: bool,
    y: Vec<f64>,
    x_scratch: Vec<f64>,
}

impl Recorder {
    pub fn new(
        t0: f64,
        t_end: f64,
        interval: Option<f64>,
        n_outputs: usize,
        n_states: usize,
    ) -> Recorder {
        let interval = interval.filter(|dt| dt.is_finite() && *dt > 0.0);
        Recorder {
            t0,
            t_end,
            interval,
            next_k: 0,
            done: false,
            y: vec![0.0; n_outputs],
            x_scratch: vec![0.0; n_states],
        }
    }

    /// The next grid instant, snapped to `t_end` when within 1e-9 of a grid spacing.
    fn grid_time(&self, k: u64) -> f64 {
        let dt = self.interval.unwrap_or(self.t_end - self.t0);
        let t = self.t0 + k as f64 * dt;
        if t > self.t_end - 1e-9 * dt {
            self.t_end
        } else {
            t
        }
    }

    pub fn push<S: System + ?Sized>(
        &mut self,
        sys: &mut Model<'_, S>,
        trace: &mut Trace,
        t: f64,
        x: &[f64],
    ) -> Result<(), SimError> {
        sys.outputs(t, x, &mut self.y);
        if let Some(output) = self.y.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFiniteOutput {
                output,
                value: self.y[output],
                t,
            });
        }
        trace.push(t, &self.y);
        Ok(())
    }

    /// The row at t0.
    pub fn start<S: System + ?Sized>(
        &mut self,
        sys: &mut Model<'_, S>,
        trace: &mut Trace,
        x: &[f64],
    ) -> Result<(), SimError> {
        self.next_k = 1;
        self.done = self.t_end <= self.t0;
        if let Some(dt) = self.interval {
            // The grid's rows, known in advance: grow the trace once, not by doubling.
            // Capped, because a tiny interval may ask for more rows than memory holds
            // (the run then fails by its step limit long before filling them).
            let rows = ((self.t_end - self.t0) / dt).clamp(0.0, RESERVE_ROWS) as usize + 2;
            trace.t.reserve(rows);
            trace.y.reserve(rows * self.y.len());
        }
        self.push(sys, trace, self.t0, x)
    }

    /// Rows for the (possibly cut) step [.., t_hi], whose state at `t_hi` is `x_hi`.
    /// `event_at_end`: an event fires at `t_hi`, so a grid instant there is left to
    /// [`Recorder::instant`], after the switch: the row at an event instant holds the
    /// values after it, as Modelica's result files and a relation like `t >= t0` at
    /// `t = t0` have it.
    pub fn step<S: System + ?Sized>(
        &mut self,
        sys: &mut Model<'_, S>,
        trace: &mut Trace,
        dense: &StepDense,
        (t_hi, x_hi): (f64, &[f64]),
        event_at_end: bool,
    ) -> Result<(), SimError> {
        if self.interval.is_none() {
            return self.push(sys, trace, t_hi, x_hi);
        }
        while !self.done {
            let t = self.grid_time(self.next_k);
            if t > t_hi || (event_at_end && t == t_hi) {
                break;
            }
            let mut x = std::mem::take(&mut self.x_scratch);
            if t == t_hi {
                x.copy_from_slice(x_hi);
            } else {
                dense.eval(t, &mut x);
            }
            let pushed = self.push(sys, trace, t, &x);
            self.x_scratch = x;
            pushed?;
            self.done = t >= self.t_end;
            self.next_k += 1;
        }
        Ok(())
    }

    /// Rows up to `t`, reached by a step too short to integrate: the state is `x`
    /// (`event_at_end` as for [`Recorder::step`]).
    pub fn snap<S: System + ?Sized>(
        &mut self,
        sys: &mut Model<'_, S>,
        trace: &mut Trace,
        (t, x): (f64, &[f64]),
        event_at_end: bool,
    ) -> Result<(), SimError> {
        let constant = StepDense {
            t0: t,
            h: 0.0,
            dense: Dense::Hermite {
                x0: x.to_vec(),
                x1: x.to_vec(),
                f0: vec![0.0; x.len()],
                f1: vec![0.0; x.len()],
            },
        };
        self.step(sys, trace, &constant, (t, x), event_at_end)
    }

    /// A row at an event instant (after the switch): always without an output grid,
    /// and on a grid when the instant is the next grid point.
    pub fn instant<S: System + ?Sized>(
        &mut self,
        sys: &mut Model<'_, S>,
        trace: &mut Trace,
        t: f64,
        x: &[f64],
    ) -> Result<(), SimError> {
        if self.interval.is_none() {
            return self.push(sys, trace, t, x);
        }
        if !self.done && self.grid_time(self.next_k) == t {
            self.push(sys, trace, t, x)?;
            self.done = t >= self.t_end;
            self.next_k += 1;
        }
        Ok(())
    }
}
