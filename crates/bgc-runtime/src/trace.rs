//! The result of a simulation: output rows, events, statistics and how it ended.

use crate::error::SimError;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    pub steps: u64,
    pub rejected: u64,
    pub rhs_evals: u64,
    pub jacobian_evals: u64,
    pub lu_decompositions: u64,
    pub events: u64,
    /// Time spent in Filippov sliding motion, summed over sliding episodes.
    pub sliding_time: f64,
    /// When Dopri5's stiffness test (Hairer's: h·|λ| ≥ 3.25 on 15 accepted steps) first
    /// fired: the end of that step. Only a `Dopri5` run sets it; `Auto` switches to
    /// Radau5 there instead, and the other methods have no test.
    pub stiff_at: Option<f64>,
    /// The accepted steps from that step on (it included): the stiff stretch's cost.
    pub stiff_steps: u64,
    pub wall_time: std::time::Duration,
}

impl Stats {
    /// When the problem turned stiff for Dopri5, if the stiff stretch took at least
    /// half of the run's accepted steps: then a stiff method would have saved most of
    /// the work. A stretch at the end of a run that settles to rest (the test fires once
    /// the fast modes have decayed and the accuracy allows long steps) is not reported.
    pub fn costly_stiffness(&self) -> Option<f64> {
        self.stiff_at.filter(|_| 2 * self.stiff_steps >= self.steps)
    }
}

/// One located event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventRecord {
    pub t: f64,
    pub root: usize,
    pub rising: bool,
}

#[derive(Clone, Debug)]
pub struct Trace {
    pub n_outputs: usize,
    /// Output instants.
    pub t: Vec<f64>,
    /// Row-major: row i is `y[i * n_outputs .. (i + 1) * n_outputs]`.
    pub y: Vec<f64>,
    pub events: Vec<EventRecord>,
    pub stats: Stats,
    /// `Err` when the run stopped early; the rows above are still valid.
    pub status: Result<(), SimError>,
}

impl Trace {
    pub fn new(n_outputs: usize) -> Trace {
        Trace {
            n_outputs,
            t: Vec::new(),
            y: Vec::new(),
            events: Vec::new(),
            stats: Stats::default(),
            status: Ok(()),
        }
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    pub fn row(&self, i: usize) -> &[f64] {
        &self.y[i * self.n_outputs..(i + 1) * self.n_outputs]
    }

    pub fn column(&self, j: usize) -> Vec<f64> {
        (0..self.len())
            .map(|i| self.y[i * self.n_outputs + j])
            .collect()
    }

    pub fn push(&mut self, t: f64, y: &[f64]) {
        debug_assert_eq!(y.len(), self.n_outputs);
        self.t.push(t);
        // An element loop rather than `extend_from_slice`, whose memcpy call costs
        // more than a row of a few outputs.
        self.y.extend(y.iter().copied());
    }
}
