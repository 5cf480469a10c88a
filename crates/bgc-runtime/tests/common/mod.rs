//! Small hand-written systems and option helpers shared by the runtime's tests.
#![allow(dead_code)]

use bgc_runtime::{Crossing, Options, SolverKind, System};
use nalgebra::DMatrix;

/// Every solver, each with the options it needs for tight accuracy.
pub const ALL_SOLVERS: [SolverKind; 5] = [
    SolverKind::Dopri5,
    SolverKind::Rosenbrock23,
    SolverKind::Radau5,
    SolverKind::Rk4,
    SolverKind::Auto,
];

pub fn options(solver: SolverKind, t_end: f64, rtol: f64, atol: f64) -> Options {
    Options {
        t_end,
        solver,
        rtol,
        atol,
        // RK4 is fixed-step: give it a step small enough for the tolerance asked.
        max_step: (solver == SolverKind::Rk4).then_some(1e-3),
        ..Options::default()
    }
}

/// x' = A x + b, without guards; outputs are the states. `with_jacobian` exposes
/// the dense pattern (otherwise the runtime differences the rhs).
pub struct Linear {
    pub a: DMatrix<f64>,
    pub b: Vec<f64>,
    pub x0: Vec<f64>,
    pub pattern: Option<Vec<(u32, u32)>>,
}

impl Linear {
    pub fn new(a: DMatrix<f64>, b: Vec<f64>, x0: Vec<f64>, with_jacobian: bool) -> Linear {
        let n = a.nrows();
        let pattern = with_jacobian.then(|| {
            (0..n as u32)
                .flat_map(|i| (0..n as u32).map(move |j| (i, j)))
                .collect()
        });
        Linear { a, b, x0, pattern }
    }
}

impl System for Linear {
    fn n_states(&self) -> usize {
        self.x0.len()
    }
    fn n_roots(&self) -> usize {
        0
    }
    fn n_outputs(&self) -> usize {
        self.x0.len()
    }
    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn init_modes(&mut self, _t: f64, _x: &[f64]) {}
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let n = x.len();
        for (i, d) in dx.iter_mut().enumerate() {
            *d = self.b[i] + (0..n).map(|j| self.a[(i, j)] * x[j]).sum::<f64>();
        }
    }
    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        self.pattern.as_deref()
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], values: &mut [f64]) {
        if let Some(pattern) = &self.pattern {
            for (v, &(i, j)) in values.iter_mut().zip(pattern) {
                *v = self.a[(i as usize, j as usize)];
            }
        }
    }
    fn roots(&mut self, _t: f64, _x: &[f64], _g: &mut [f64]) {}
    fn apply_event(&mut self, _t: f64, _x: &mut [f64], _crossings: &[Crossing]) -> bool {
        false
    }
    fn mode(&self, _root: usize) -> bool {
        false
    }
    fn set_mode(&mut self, _root: usize, _value: bool) {}
    fn outputs(&mut self, _t: f64, x: &[f64], y: &mut [f64]) {
        y.copy_from_slice(x);
    }
}

/// A system given by closures: one guard per mode, modes set from `g > 0` at start
/// and flipped by each crossing (unless `on_event` says otherwise).
pub struct Switched<F, G, E>
where
    F: FnMut(f64, &[f64], &[bool], &mut [f64]),
    G: FnMut(f64, &[f64], &[bool], &mut [f64]),
    E: FnMut(f64, &mut [f64], &mut [bool], &[Crossing]),
{
    pub x0: Vec<f64>,
    pub modes: Vec<bool>,
    pub rhs: F,
    pub guards: G,
    pub on_event: E,
    pub time_events: Vec<(f64, usize)>,
}

impl<F, G, E> System for Switched<F, G, E>
where
    F: FnMut(f64, &[f64], &[bool], &mut [f64]),
    G: FnMut(f64, &[f64], &[bool], &mut [f64]),
    E: FnMut(f64, &mut [f64], &mut [bool], &[Crossing]),
{
    fn n_states(&self) -> usize {
        self.x0.len()
    }
    fn n_roots(&self) -> usize {
        self.modes.len()
    }
    fn n_outputs(&self) -> usize {
        self.x0.len()
    }
    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn init_modes(&mut self, t: f64, x: &[f64]) {
        let mut g = vec![0.0; self.modes.len()];
        (self.guards)(t, x, &self.modes, &mut g);
        for (m, gi) in self.modes.iter_mut().zip(&g) {
            *m = *gi > 0.0;
        }
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        (self.rhs)(t, x, &self.modes, dx);
    }
    fn roots(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        (self.guards)(t, x, &self.modes, g);
    }
    fn time_events(&mut self, _t0: f64, _t_end: f64, out: &mut Vec<(f64, usize)>) {
        out.extend_from_slice(&self.time_events);
    }
    fn apply_event(&mut self, t: f64, x: &mut [f64], crossings: &[Crossing]) -> bool {
        (self.on_event)(t, x, &mut self.modes, crossings);
        true
    }
    fn mode(&self, root: usize) -> bool {
        self.modes[root]
    }
    fn set_mode(&mut self, root: usize, value: bool) {
        self.modes[root] = value;
    }
    fn outputs(&mut self, _t: f64, x: &[f64], y: &mut [f64]) {
        y.copy_from_slice(x);
    }
}

/// The usual effect: each crossed guard's mode becomes "the guard is now positive".
pub fn flip_modes(_t: f64, _x: &mut [f64], modes: &mut [bool], crossings: &[Crossing]) {
    for c in crossings {
        modes[c.root] = c.rising;
    }
}

/// The row of `trace` closest to time `t`.
pub fn row_at(trace: &bgc_runtime::Trace, t: f64) -> usize {
    (0..trace.len())
        .min_by(|&a, &b| (trace.t[a] - t).abs().total_cmp(&(trace.t[b] - t).abs()))
        .expect("trace has rows")
}
