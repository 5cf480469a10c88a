//! Chattering detection: too many events of one guard in a vanishing time window, or
//! events of one guard accumulating at a finite time (Zeno behaviour).
//!
//! The window test catches switching at round-off (a relay that reached its surface).
//! The accumulation test catches a motion that reaches a switching point through
//! infinitely many switchings, with intervals shrinking geometrically (the twisting
//! relay ẍ = −2 sign x − sign ẋ): its events are never dense enough in absolute time
//! for the window test before round-off takes over and the run loops.

use std::collections::VecDeque;

use crate::events::SAMPLES;

/// Events of one guard that make chattering when they fall within the window.
pub(crate) const CHATTER_EVENTS: usize = 50;
/// The window, relative to the simulated span `t_end − t0`.
pub(crate) const CHATTER_WINDOW: f64 = 1e-6;
/// The fewest consecutive events of one guard, each interval shrinking, that can make
/// an accumulation.
pub(crate) const ZENO_EVENTS: usize = 10;
/// Every interval at most this fraction of the one before.
pub(crate) const ZENO_RATIO: f64 = 0.9;
/// The predicted time left until the accumulation point, relative to the time those
/// events took: below it the run is at the accumulation for all practical purposes.
pub(crate) const ZENO_REMAINING: f64 = 1e-2;

/// How long, in units of its last interval, a guard's switching pace limits the step
/// after its last event.
pub(crate) const QUIET_INTERVALS: f64 = 16.0;

/// Why a guard counts as chattering.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Chatter {
    /// `count` events within `window` seconds.
    Dense { count: u64, window: f64 },
    /// `count` events with geometrically shrinking intervals, converging on `at`.
    Accumulating { count: u64, at: f64 },
}

pub(crate) struct ChatterWatch {
    recent: Vec<VecDeque<f64>>,
    /// Per guard with two events or more: (its last event, the interval before it),
    /// kept apart from `recent` because `step_limit` reads them before every step.
    pace: Vec<Option<(f64, f64)>>,
    window: f64,
}

impl ChatterWatch {
    pub fn new(n_guards: usize, span: f64) -> ChatterWatch {
        let window = (CHATTER_WINDOW * span.abs()).max(f64::MIN_POSITIVE);
        ChatterWatch {
            recent: vec![VecDeque::with_capacity(CHATTER_EVENTS); n_guards],
            pace: vec![None; n_guards],
            window,
        }
    }

    /// Note an event of `root` at `t`; `Some(why)` when it chatters.
    pub fn record(&mut self, root: usize, t: f64) -> Option<Chatter> {
        let times = &mut self.recent[root];
        times.push_back(t);
        while times.len() > CHATTER_EVENTS {
            times.pop_front();
        }
        let n = times.len();
        self.pace[root] = (n >= 2).then(|| (times[n - 1], times[n - 1] - times[n - 2]));
        let first = *times.front()?;
        if times.len() == CHATTER_EVENTS && t - first <= self.window {
            return Some(Chatter::Dense {
                count: CHATTER_EVENTS as u64,
                window: t - first,
            });
        }
        accumulation(times).map(|(count, at)| Chatter::Accumulating { count, at })
    }

    /// The longest step whose samples (spaced step/[`SAMPLES`]) still fall twice
    /// between two events of any guard that switched recently at that pace: without
    /// it, a step that grew during a quiet stretch can step over an even number of
    /// crossings, whose samples all show the same sign. "Recently": within
    /// [`QUIET_INTERVALS`] of its last interval after its last event.
    pub fn step_limit(&self, t: f64) -> f64 {
        let mut limit = f64::INFINITY;
        for &(last, spacing) in self.pace.iter().flatten() {
            if spacing > 0.0 && t - last <= QUIET_INTERVALS * spacing {
                limit = limit.min(0.5 * SAMPLES as f64 * spacing);
            }
        }
        limit
    }

    pub fn clear(&mut self, root: usize) {
        self.recent[root].clear();
        self.pace[root] = None;
    }
}

/// The length of the run and its accumulation point, if `times` (ascending) end in a
/// run of at least [`ZENO_EVENTS`] events whose every interval is at most [`ZENO_RATIO`] of the one
/// before and whose geometric tail, at the largest ratio of the run, is under
/// [`ZENO_REMAINING`] of the run's span. A steady ratio r fires once r^(n−1) ≲ 1e-2
/// over the n ≤ 50 events remembered: after 10 events at r = 0.6, 45 at r = 0.9.
fn accumulation(times: &VecDeque<f64>) -> Option<(u64, f64)> {
    let n = times.len();
    if n < ZENO_EVENTS {
        return None;
    }
    let interval = |k: usize| times[k + 1] - times[k];
    let last = interval(n - 2);
    if last <= 0.0 {
        return None;
    }
    // Walk back while each interval is at most ZENO_RATIO of the one before it.
    let (mut first, mut largest_ratio) = (n - 2, 0.0_f64);
    while first > 0 {
        let (before, after) = (interval(first - 1), interval(first));
        if !(before > 0.0 && after <= ZENO_RATIO * before) {
            break;
        }
        largest_ratio = largest_ratio.max(after / before);
        first -= 1;
    }
    if n - first < ZENO_EVENTS {
        return None;
    }
    let remaining = last * largest_ratio / (1.0 - largest_ratio);
    (remaining <= ZENO_REMAINING * (times[n - 1] - times[first]))
        .then_some(((n - first) as u64, times[n - 1] + remaining))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometric_events_accumulate_where_the_series_sums() {
        // Intervals 1, ½, ¼, …: the events converge on t = 2.
        let mut watch = ChatterWatch::new(1, 100.0);
        let mut t = 0.0;
        let mut found = None;
        for k in 0..ZENO_EVENTS {
            found = watch.record(0, t);
            t += 0.5_f64.powi(k as i32);
        }
        let Some(Chatter::Accumulating { count, at }) = found else {
            panic!("not detected: {found:?}");
        };
        assert_eq!(count, ZENO_EVENTS as u64);
        assert!((at - 2.0).abs() < 1e-12, "accumulates at {at}");
    }

    #[test]
    fn steady_or_slowly_shrinking_events_do_not_accumulate() {
        // A steady switching (a PWM) and a chirp whose intervals shrink like 1/k.
        let mut watch = ChatterWatch::new(2, 100.0);
        for k in 1..200 {
            assert_eq!(watch.record(0, 0.01 * k as f64), None);
            assert_eq!(watch.record(1, (k as f64).ln()), None);
        }
    }
}
