//! models/hydraulic_chambers.bg by hand: a pump filling chamber A, a regularised
//! square-root orifice from A to B, and a laminar leak from B to tank. Stiff, so it
//! also has an analytic Jacobian (used by Radau5).

use bgc_runtime::{Crossing, System};

/// States `[oil_a.q, oil_b.q]` (oil volumes stored by compressibility); outputs
/// `p_a, p_b, q_orifice, dp`.
#[derive(Clone, Debug)]
pub struct HydraulicChambers {
    /// Chamber stiffnesses β/V [Pa/m³].
    k_a: f64,
    k_b: f64,
    q_pump: f64,
    /// Orifice conductance factor C_d·A·sqrt(2/ρ).
    g: f64,
    p_trans: f64,
    r_leak: f64,
}

impl Default for HydraulicChambers {
    fn default() -> HydraulicChambers {
        HydraulicChambers::new()
    }
}

static PATTERN: [(u32, u32); 4] = [(0, 0), (0, 1), (1, 0), (1, 1)];

impl HydraulicChambers {
    /// The model's default parameters.
    pub fn new() -> HydraulicChambers {
        let beta = 1.5e9;
        let (cd, area, rho) = (0.6, 1e-6, 875.0);
        HydraulicChambers {
            k_a: beta / 1e-4,
            k_b: beta / 1e-3,
            q_pump: 1e-5,
            g: cd * area * f64::sqrt(2.0 / rho),
            p_trans: 100.0,
            r_leak: 1e12,
        }
    }

    /// Pressures of A and B, the drop A − B and the orifice flow A → B.
    fn flows(&self, x: &[f64]) -> (f64, f64, f64, f64) {
        let p_a = self.k_a * x[0];
        let p_b = self.k_b * x[1];
        let dp = p_a - p_b;
        let q = self.g * dp / (dp * dp + self.p_trans * self.p_trans).sqrt().sqrt();
        (p_a, p_b, dp, q)
    }
}

impl System for HydraulicChambers {
    fn n_states(&self) -> usize {
        2
    }

    fn n_roots(&self) -> usize {
        0
    }

    fn n_outputs(&self) -> usize {
        4
    }

    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        x.fill(0.0);
    }

    fn init_modes(&mut self, _t: f64, _x: &[f64]) {}

    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let (_, p_b, _, q) = self.flows(x);
        dx[0] = self.q_pump - q;
        dx[1] = q - p_b / self.r_leak;
    }

    fn jacobian_pattern(&self) -> Option<&[(u32, u32)]> {
        Some(&PATTERN)
    }

    fn jacobian(&mut self, _t: f64, x: &[f64], values: &mut [f64]) {
        let (_, _, dp, _) = self.flows(x);
        // Q = g·dp·w^(−1/4) with w = dp² + p_t², so dQ/d(dp) = g·w^(−1/4)·(1 − dp²/(2w)).
        let w = dp * dp + self.p_trans * self.p_trans;
        let slope = self.g / w.sqrt().sqrt() * (1.0 - dp * dp / (2.0 * w));
        values.copy_from_slice(&[
            -slope * self.k_a,
            slope * self.k_b,
            slope * self.k_a,
            -slope * self.k_b - self.k_b / self.r_leak,
        ]);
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
        let (p_a, p_b, dp, q) = self.flows(x);
        y.copy_from_slice(&[p_a, p_b, q, dp]);
    }
}
