//! The N-cell chain (`bgc_tests::chain_model`) by hand: cell i is a mass whose
//! velocity node is joined to the previous one (the ground for cell 1) by a spring and
//! a damper in parallel; a constant 1 N pushes the last mass.

use bgc_runtime::{Crossing, System};

/// States `[m1.p, k1.q, m2.p, k2.q, …]`; outputs `x_end = k_n.q`, `v_end = m_n.f`.
#[derive(Clone, Debug)]
pub struct Chain {
    n: usize,
    m: f64,
    k: f64,
    c: f64,
    push: f64,
}

impl Chain {
    /// `n` cells with the model's default parameters.
    pub fn new(n: usize) -> Chain {
        Chain {
            n,
            m: 1.0,
            k: 100.0,
            c: 0.5,
            push: 1.0,
        }
    }
}

impl System for Chain {
    fn n_states(&self) -> usize {
        2 * self.n
    }

    fn n_roots(&self) -> usize {
        0
    }

    fn n_outputs(&self) -> usize {
        2
    }

    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        x.fill(0.0);
    }

    fn init_modes(&mut self, _t: f64, _x: &[f64]) {}

    /// One pass: the force of link i (between masses i−1 and i) is k·q_i + c·(v_{i−1} −
    /// v_i); it pushes mass i and pulls mass i−1, so ṗ_{i−1} = F_{i−1} − F_i.
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let (x, dx) = (&x[..2 * self.n], &mut dx[..2 * self.n]);
        let mut v_prev = 0.0;
        let mut force_prev = 0.0;
        for i in 0..self.n {
            let v = x[2 * i] / self.m;
            let rel = v_prev - v;
            let force = self.k * x[2 * i + 1] + self.c * rel;
            if i > 0 {
                dx[2 * i - 2] = force_prev - force;
            }
            dx[2 * i + 1] = rel;
            v_prev = v;
            force_prev = force;
        }
        dx[2 * self.n - 2] = force_prev + self.push;
    }

    fn roots(&mut self, _t: f64, _x: &[f64], _g: &mut [f64]) {}

    fn apply_event(&mut self, _t: f64, _x: &mut [f64], _crossings: &[Crossing]) -> bool {
        true
    }

    fn mode(&self, _root: usize) -> bool {
        false
    }

    fn set_mode(&mut self, _root: usize, _value: bool) {}

    fn outputs(&mut self, _t: f64, x: &[f64], y: &mut [f64]) {
        let last = 2 * self.n - 2;
        y.copy_from_slice(&[x[last + 1], x[last] / self.m]);
    }
}
