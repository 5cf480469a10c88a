//! The `System` trait: what the runtime needs of a model. It knows ODEs, guards and
//! modes; it knows no bond graphs, names or spans (errors carry indices).

/// One guard that crossed zero during a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Crossing {
    /// Index of the zero-crossing function (the relation).
    pub root: usize,
    /// True when the guard went from negative to positive.
    pub rising: bool,
}

/// An explicit ODE `dx/dt = f(t, x, modes)` with zero-crossing guards `g_i(t, x)` and
/// boolean modes that change only at events.
///
/// Mode `i` is the truth of relation `i`; the right-hand side reads modes, never
/// re-evaluates relations, so it is smooth between events.
pub trait System {
    fn n_states(&self) -> usize;
    /// Number of zero-crossing functions (= number of modes).
    fn n_roots(&self) -> usize;
    fn n_outputs(&self) -> usize;

    /// Initial state at the start time (parameters already applied).
    fn initial_state(&mut self, t0: f64, x: &mut [f64]);

    /// Set every mode from the relations evaluated directly at (t, x): at start and
    /// after the solver restarts from a state it did not integrate to.
    fn init_modes(&mut self, t: f64, x: &[f64]);

    /// dx/dt at (t, x) under the current modes.
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]);

    /// The sparsity pattern of the Jacobian (row, col), or `None` if the system
    /// provides no Jacobian (the runtime then differences `rhs`).
    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        None
    }

    /// Values of d rhs / d x at the pattern's entries, in pattern order.
    fn jacobian(&mut self, _t: f64, _x: &[f64], _values: &mut [f64]) {}

    /// Zero-crossing functions at (t, x) under the current modes.
    fn roots(&mut self, t: f64, x: &[f64], g: &mut [f64]);

    /// Times of the scheduled (time-only) events in `[t0, t_end]`, in any order; the
    /// solver hits each exactly. Each time event is also a root, so the crossing is
    /// reported through `apply_event` as usual.
    fn time_events(&mut self, _t0: f64, _t_end: f64, _out: &mut Vec<(f64, usize)>) {}

    /// Switch the modes of the crossed guards (the runtime has located the crossing and
    /// passes the post-crossing state). May change `x` (a reset). Returns true if
    /// anything changed that invalidates the solver's history.
    fn apply_event(&mut self, t: f64, x: &mut [f64], crossings: &[Crossing]) -> bool;

    fn mode(&self, root: usize) -> bool;
    /// Force one mode (for Filippov sliding: the runtime evaluates both sides).
    fn set_mode(&mut self, root: usize, value: bool);

    /// Recorded outputs at (t, x).
    fn outputs(&mut self, t: f64, x: &[f64], y: &mut [f64]);
}
