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
    pub wall_time: std::time::Duration,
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
