//! Benchmark figure (not a test): nanoseconds per accepted Dopri5 step on a 10-state
//! linear system (a chain of damped oscillators). Run with
//! `cargo run --release -p bgc-runtime --example dopri5_step_cost`.

use std::time::Instant;

use bgc_runtime::{Crossing, Options, SolverKind, System, simulate};

/// Five coupled oscillators: states (x_i, v_i), v_i' = −2x_i + x_{i−1} + x_{i+1} − 0.01 v_i.
struct Chain;

impl System for Chain {
    fn n_states(&self) -> usize {
        10
    }
    fn n_roots(&self) -> usize {
        0
    }
    fn n_outputs(&self) -> usize {
        1
    }
    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        x.fill(0.0);
        x[0] = 1.0;
    }
    fn init_modes(&mut self, _t: f64, _x: &[f64]) {}
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        for i in 0..5 {
            let left = if i > 0 { x[2 * (i - 1)] } else { 0.0 };
            let right = if i < 4 { x[2 * (i + 1)] } else { 0.0 };
            dx[2 * i] = x[2 * i + 1];
            dx[2 * i + 1] = -2.0 * x[2 * i] + left + right - 0.01 * x[2 * i + 1];
        }
    }
    fn roots(&mut self, _t: f64, _x: &[f64], _g: &mut [f64]) {}
    fn apply_event(&mut self, _t: f64, _x: &mut [f64], _c: &[Crossing]) -> bool {
        false
    }
    fn mode(&self, _root: usize) -> bool {
        false
    }
    fn set_mode(&mut self, _root: usize, _value: bool) {}
    fn outputs(&mut self, _t: f64, x: &[f64], y: &mut [f64]) {
        y[0] = x[0];
    }
}

fn main() {
    let opts = Options {
        t_end: 2000.0,
        solver: SolverKind::Dopri5,
        rtol: 1e-8,
        atol: 1e-10,
        interval: Some(1.0),
        ..Options::default()
    };
    let mut best = f64::INFINITY;
    let mut steps = 0;
    for _ in 0..5 {
        let start = Instant::now();
        let trace = simulate(&mut Chain, &opts, &mut |_| {});
        let elapsed = start.elapsed().as_secs_f64();
        steps = trace.stats.steps;
        best = best.min(elapsed * 1e9 / steps as f64);
    }
    println!("dopri5, 10 states: {steps} steps, {best:.0} ns per step (best of 5)");
}
