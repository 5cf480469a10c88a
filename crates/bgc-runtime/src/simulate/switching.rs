//! What the driver does at an event: switch modes through the model, record the
//! events, watch for chattering, enter and leave Filippov sliding, and restart.

use super::Run;
use crate::chatter::Chatter;
use crate::error::SimError;
use crate::field::VIRTUAL_GUARDS;
use crate::sliding::{self, Slide};
use crate::system::{Crossing, System};
use crate::trace::{EventRecord, Trace};

impl<S: System + ?Sized> Run<'_, '_, S> {
    /// A located state event at `t` with post-crossing state `x`. The pre-switch row
    /// has been recorded.
    pub(super) fn state_event(
        &mut self,
        trace: &mut Trace,
        t: f64,
        mut x: Vec<f64>,
        crossings: &[Crossing],
    ) -> Result<(), SimError> {
        if crossings.is_empty() {
            // Only departures that switched nothing: no event, no second row.
            self.t = t;
            self.x = x;
            return self.restart();
        }
        let n_roots = self.model.sys.n_roots();
        let (model_crossings, exits): (Vec<Crossing>, Vec<Crossing>) =
            crossings.iter().partition(|c| c.root < n_roots);
        if let Some(slide) = self.model.sliding {
            if let Some(exit) = exits.first() {
                // α reached 0: only f⁻ remains, the motion leaves into g < 0; α reached 1:
                // it leaves into g > 0.
                let to_positive = exit.root == n_roots + 1;
                self.leave_sliding(trace, slide, t, to_positive);
            } else if !model_crossings.is_empty() {
                let mut f = vec![0.0; x.len()];
                let alpha = sliding::filippov(
                    self.model.sys,
                    slide,
                    t,
                    &x,
                    &mut f,
                    &mut self.model.scratch,
                );
                self.leave_sliding(trace, slide, t, alpha >= 0.5);
            }
        }
        debug_assert!(exits.len() <= VIRTUAL_GUARDS);
        if !model_crossings.is_empty() {
            self.model.sys.apply_event(t, &mut x, &model_crossings);
            for c in &model_crossings {
                self.record_event(trace, t, c.root, c.rising);
            }
            for c in &model_crossings {
                if let Some(why) = self.chatter.record(c.root, t) {
                    self.enter_sliding(t, &x, *c, why)?;
                    break;
                }
            }
        }
        self.t = t;
        self.x = x;
        self.recorder.instant(&mut self.model, trace, t, &self.x)?;
        self.restart()
    }

    /// The crossings proper, once the departures from the zero band (events.rs) are
    /// settled: a departed guard's mode becomes its relation's truth on the side the
    /// guard went to, read through `init_modes` (every other mode kept), with no event
    /// and no `apply_event` (which may reset states: a bouncing ball leaving the floor
    /// it was put on is not an impact).
    pub(super) fn switching(
        &mut self,
        t: f64,
        x: &[f64],
        crossings: Vec<Crossing>,
        departures: &[usize],
    ) -> Vec<Crossing> {
        if departures.is_empty() {
            return crossings;
        }
        let sys = &mut *self.model.sys;
        let kept: Vec<bool> = (0..sys.n_roots()).map(|i| sys.mode(i)).collect();
        sys.init_modes(t, x);
        let departed: Vec<(usize, bool)> = departures.iter().map(|&i| (i, sys.mode(i))).collect();
        for (i, mode) in kept.into_iter().enumerate() {
            sys.set_mode(i, mode);
        }
        for (i, mode) in departed {
            sys.set_mode(i, mode);
        }
        crossings
            .into_iter()
            .filter(|c| !departures.contains(&c.root))
            .collect()
    }

    /// The step has landed on the next scheduled time; fire its roots.
    pub(super) fn time_event(&mut self, trace: &mut Trace) -> Result<(), SimError> {
        let (t, roots) = self.time_events[self.next_time_event].clone();
        self.next_time_event += 1;
        let n_roots = self.model.sys.n_roots();
        let mut after: Option<Vec<f64>> = None;
        let mut crossings = Vec::with_capacity(roots.len());
        for root in roots {
            let before = self.monitor.last_sign(root);
            let rising = if before != 0 {
                before < 0
            } else {
                // No sign before (the guard sat at zero): use its sign just after.
                let g = after.get_or_insert_with(|| {
                    let mut g = vec![0.0; n_roots];
                    let probe = t + 1e-9 * t.abs().max(1.0);
                    self.model.sys.roots(probe, &self.x, &mut g);
                    g
                });
                g[root] > 0.0
            };
            crossings.push(Crossing { root, rising });
        }
        let mut x = self.x.clone();
        self.model.sys.apply_event(t, &mut x, &crossings);
        for c in &crossings {
            self.record_event(trace, t, c.root, c.rising);
        }
        self.x = x;
        self.recorder.instant(&mut self.model, trace, t, &self.x)?;
        self.restart()
    }

    /// Watch the sliding exits (α, 1 − α) for crossings, or not: outside a slide they
    /// are constant and need no search.
    fn set_exits_searched(&mut self, n_roots: usize, searched: bool) {
        for excluded in &mut self.monitor.excluded[n_roots..n_roots + VIRTUAL_GUARDS] {
            *excluded = !searched;
        }
    }

    fn record_event(&mut self, trace: &mut Trace, t: f64, root: usize, rising: bool) {
        self.events += 1;
        trace.events.push(EventRecord { t, root, rising });
    }

    /// Guard `c.root` chatters at (t, x): slide on it if both fields point at the
    /// surface, else report the chattering.
    fn enter_sliding(
        &mut self,
        t: f64,
        x: &[f64],
        c: Crossing,
        why: Chatter,
    ) -> Result<(), SimError> {
        // After the switch the model is in the mode of the side the guard went to.
        let mode_now = self.model.sys.mode(c.root);
        let slide = Slide {
            root: c.root,
            positive_mode: if c.rising { mode_now } else { !mode_now },
        };
        let n = x.len();
        let (mut f_pos, mut f_neg) = (vec![0.0; n], vec![0.0; n]);
        let (rate_pos, rate_neg) = sliding::side_rates(
            self.model.sys,
            slide,
            t,
            x,
            &mut f_pos,
            &mut f_neg,
            &mut self.model.scratch,
        );
        self.model.rhs_evals += 2;
        if !(rate_pos < 0.0 && rate_neg > 0.0) {
            let root = c.root;
            return Err(match why {
                Chatter::Dense { count, window } => SimError::Chattering {
                    root,
                    t,
                    count,
                    window,
                },
                Chatter::Accumulating { count, at } => {
                    SimError::Accumulation { root, t, count, at }
                }
            });
        }
        self.chatter.clear(c.root);
        self.model.sliding = Some(slide);
        self.monitor.excluded[c.root] = true;
        let n_roots = self.model.sys.n_roots();
        self.set_exits_searched(n_roots, true);
        self.slide_started = t;
        Ok(())
    }

    fn leave_sliding(&mut self, trace: &mut Trace, slide: Slide, t: f64, to_positive: bool) {
        self.model.sliding = None;
        let n_roots = self.model.sys.n_roots();
        self.set_exits_searched(n_roots, false);
        self.monitor.excluded[slide.root] = self
            .time_events
            .iter()
            .any(|(_, roots)| roots.contains(&slide.root));
        self.sliding_time += t - self.slide_started;
        let mode = if to_positive {
            slide.positive_mode
        } else {
            !slide.positive_mode
        };
        self.model.sys.set_mode(slide.root, mode);
        self.record_event(trace, t, slide.root, to_positive);
    }
}
