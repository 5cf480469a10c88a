//! Chattering detection: too many events of one guard in a vanishing time window.

use std::collections::VecDeque;

/// Events of one guard that make chattering when they fall within the window.
pub(crate) const CHATTER_EVENTS: usize = 50;
/// The window, relative to the simulated span `t_end − t0`.
pub(crate) const CHATTER_WINDOW: f64 = 1e-6;

pub(crate) struct ChatterWatch {
    recent: Vec<VecDeque<f64>>,
    window: f64,
}

impl ChatterWatch {
    pub fn new(n_guards: usize, span: f64) -> ChatterWatch {
        let window = (CHATTER_WINDOW * span.abs()).max(f64::MIN_POSITIVE);
        ChatterWatch {
            recent: vec![VecDeque::with_capacity(CHATTER_EVENTS); n_guards],
            window,
        }
    }

    /// Note an event of `root` at `t`; `Some((count, window))` when it chatters.
    pub fn record(&mut self, root: usize, t: f64) -> Option<(u64, f64)> {
        let times = &mut self.recent[root];
        times.push_back(t);
        while times.len() > CHATTER_EVENTS {
            times.pop_front();
        }
        let first = *times.front()?;
        (times.len() == CHATTER_EVENTS && t - first <= self.window)
            .then_some((CHATTER_EVENTS as u64, t - first))
    }

    pub fn clear(&mut self, root: usize) {
        self.recent[root].clear();
    }
}
