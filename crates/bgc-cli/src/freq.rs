//! The numerical core of `bgc freq`: linearize `dx/dt = f(x, u)`, `y = g(x, u)` at a
//! point by central finite differences, then evaluate `H(jw) = C (jwI − A)⁻¹ B + D`
//! on a log grid, and describe the poles (eigenvalues of A).
//!
//! The input `u` is reached through three copies of the same system: nominal, with
//! `u + h` and with `u − h` (the CLI builds them with a parameter override), so the
//! runtime's `System` trait is all this needs.

use bgc_runtime::System;
use nalgebra::{Complex, DMatrix, DVector};

/// `dx/dt = A x + B u`, `y = C x + D u` (single input, single output).
#[derive(Clone, Debug)]
pub struct Linear {
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub c: DVector<f64>,
    pub d: f64,
}

/// One point of the frequency response.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    pub w: f64,
    pub magnitude: f64,
    /// Unwrapped along the grid, in degrees.
    pub phase_deg: f64,
}

/// A pole with its natural frequency |λ| and damping ratio −Re λ / |λ|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pole {
    pub value: Complex<f64>,
    pub natural_frequency: f64,
    pub damping: f64,
}

/// The system at the operating point: time, state, and the three input copies.
pub struct Point<'a> {
    pub t: f64,
    pub x: &'a [f64],
    pub nominal: &'a mut dyn System,
    pub plus: &'a mut dyn System,
    pub minus: &'a mut dyn System,
    /// The input perturbation of `plus` and `minus`.
    pub du: f64,
    /// Which output is `y`.
    pub output: usize,
}

/// A step for differencing around `v`: relative for large values, absolute near 0.
fn step_for(v: f64) -> f64 {
    1e-6 * v.abs().max(1.0)
}

pub fn linearize(point: Point<'_>) -> Linear {
    let Point {
        t,
        x,
        nominal,
        plus,
        minus,
        du,
        output,
    } = point;
    let n = x.len();
    let m = nominal.n_outputs();
    for sys in [&mut *nominal, &mut *plus, &mut *minus] {
        sys.init_modes(t, x);
    }
    let mut a = DMatrix::zeros(n, n);
    let mut c = DVector::zeros(n);
    let (mut f_hi, mut f_lo) = (vec![0.0; n], vec![0.0; n]);
    let (mut y_hi, mut y_lo) = (vec![0.0; m], vec![0.0; m]);
    let mut probe = x.to_vec();
    for j in 0..n {
        let h = step_for(x[j]);
        probe[j] = x[j] + h;
        nominal.rhs(t, &probe, &mut f_hi);
        nominal.outputs(t, &probe, &mut y_hi);
        probe[j] = x[j] - h;
        nominal.rhs(t, &probe, &mut f_lo);
        nominal.outputs(t, &probe, &mut y_lo);
        probe[j] = x[j];
        for i in 0..n {
            a[(i, j)] = (f_hi[i] - f_lo[i]) / (2.0 * h);
        }
        c[j] = (y_hi[output] - y_lo[output]) / (2.0 * h);
    }
    plus.rhs(t, x, &mut f_hi);
    minus.rhs(t, x, &mut f_lo);
    plus.outputs(t, x, &mut y_hi);
    minus.outputs(t, x, &mut y_lo);
    let b = DVector::from_iterator(n, (0..n).map(|i| (f_hi[i] - f_lo[i]) / (2.0 * du)));
    let d = (y_hi[output] - y_lo[output]) / (2.0 * du);
    Linear { a, b, c, d }
}

/// `n` frequencies from `w0` to `w1`, evenly spaced in log w (`n = 1`: just `w0`).
pub fn log_grid(w0: f64, w1: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![w0];
    }
    let (l0, l1) = (w0.ln(), w1.ln());
    let mut grid: Vec<f64> = (0..n)
        .map(|i| (l0 + (l1 - l0) * i as f64 / (n - 1) as f64).exp())
        .collect();
    // The ends exactly as asked, not as exp(ln(w)) rounds them.
    grid[0] = w0;
    grid[n - 1] = w1;
    grid
}

impl Linear {
    /// `H(jw)`; `None` when `jwI − A` is singular (a pole on the imaginary axis at w).
    pub fn transfer(&self, w: f64) -> Option<Complex<f64>> {
        let n = self.b.len();
        let jw = Complex::new(0.0, w);
        let m = DMatrix::from_fn(n, n, |i, j| {
            let diagonal = if i == j { jw } else { Complex::new(0.0, 0.0) };
            diagonal - Complex::new(self.a[(i, j)], 0.0)
        });
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let x = if n == 0 { b.clone() } else { m.lu().solve(&b)? };
        let cx: Complex<f64> = self.c.iter().zip(x.iter()).map(|(&ci, &xi)| xi * ci).sum();
        Some(cx + self.d)
    }

    /// Magnitude and unwrapped phase over `grid`, skipping frequencies at a pole.
    pub fn response(&self, grid: &[f64]) -> Vec<Response> {
        let mut out: Vec<Response> = Vec::with_capacity(grid.len());
        for &w in grid {
            let Some(h) = self.transfer(w) else { continue };
            let mut phase = h.arg().to_degrees();
            if let Some(prev) = out.last() {
                // Keep the phase continuous: pick the branch nearest the previous point.
                phase += 360.0 * ((prev.phase_deg - phase) / 360.0).round();
            }
            out.push(Response {
                w,
                magnitude: h.norm(),
                phase_deg: phase,
            });
        }
        out
    }

    pub fn poles(&self) -> Vec<Pole> {
        if self.a.is_empty() {
            return Vec::new();
        }
        let mut poles: Vec<Pole> = self
            .a
            .complex_eigenvalues()
            .iter()
            .map(|&value| {
                let wn = value.norm();
                Pole {
                    value,
                    natural_frequency: wn,
                    damping: if wn > 0.0 { -value.re / wn } else { 1.0 },
                }
            })
            .collect();
        poles.sort_by(|p, q| {
            p.natural_frequency
                .total_cmp(&q.natural_frequency)
                .then(p.value.im.total_cmp(&q.value.im))
        });
        poles
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bgc_runtime::Crossing;

    /// m ẍ + c ẋ + k x = u with states (p, q) = (m v, x) and y = q: the bond-graph
    /// form of a driven mass-spring-damper.
    struct Oscillator {
        m: f64,
        c: f64,
        k: f64,
        u: f64,
    }

    impl System for Oscillator {
        fn n_states(&self) -> usize {
            2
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
        fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
            let v = x[0] / self.m;
            dx[0] = self.u - self.c * v - self.k * x[1];
            dx[1] = v;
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
            // y0 = spring force (k x) + 0.5 u: a direct feed-through to check D.
            y[0] = self.k * x[1] + 0.5 * self.u;
            y[1] = x[1];
        }
    }

    fn oscillator_linear(output: usize) -> Linear {
        let make = |u| Oscillator {
            m: 2.0,
            c: 0.8,
            k: 50.0,
            u,
        };
        let (mut nominal, mut plus, mut minus) = (make(0.0), make(1e-3), make(-1e-3));
        linearize(Point {
            t: 0.0,
            x: &[0.3, -0.1],
            nominal: &mut nominal,
            plus: &mut plus,
            minus: &mut minus,
            du: 1e-3,
            output,
        })
    }

    #[test]
    fn linearization_matches_the_hand_derived_matrices() {
        let lin = oscillator_linear(0);
        // A = [[-c/m, -k], [1/m, 0]], B = [1, 0], C = [0, k], D = 0.5.
        let expected = [[-0.4, -50.0], [0.5, 0.0]];
        for (i, row) in expected.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                assert!(
                    (lin.a[(i, j)] - v).abs() < 1e-6,
                    "A[{i}][{j}] = {}",
                    lin.a[(i, j)]
                );
            }
        }
        assert!((lin.b[0] - 1.0).abs() < 1e-9 && lin.b[1].abs() < 1e-9);
        assert!(lin.c[0].abs() < 1e-6 && (lin.c[1] - 50.0).abs() < 1e-6);
        assert!((lin.d - 0.5).abs() < 1e-9);
    }

    #[test]
    fn response_is_the_closed_form_transfer_function() {
        // X(s)/U(s) = 1 / (m s² + c s + k).
        let lin = oscillator_linear(1);
        for r in lin.response(&log_grid(0.1, 100.0, 31)) {
            let den = Complex::new(50.0 - 2.0 * r.w * r.w, 0.8 * r.w);
            let exact = Complex::new(1.0, 0.0) / den;
            assert!(
                (r.magnitude - exact.norm()).abs() < 1e-6 * exact.norm(),
                "w = {}",
                r.w
            );
            let phase = exact.arg().to_degrees();
            assert!(
                (r.phase_deg - phase).abs() < 1e-4,
                "w = {}: {} vs {phase}",
                r.w,
                r.phase_deg
            );
        }
        // At resonance-free DC the gain is 1/k.
        assert!((lin.transfer(1e-9).unwrap().norm() - 1.0 / 50.0).abs() < 1e-9);
    }

    #[test]
    fn poles_give_natural_frequency_and_damping() {
        // wn = sqrt(k/m) = 5, zeta = c / (2 sqrt(k m)) = 0.8 / 20 = 0.04.
        let poles = oscillator_linear(1).poles();
        assert_eq!(poles.len(), 2);
        for pole in poles {
            assert!((pole.natural_frequency - 5.0).abs() < 1e-6);
            assert!((pole.damping - 0.04).abs() < 1e-6);
        }
    }

    #[test]
    fn log_grid_spans_the_decades() {
        let grid = log_grid(1.0, 1000.0, 4);
        let expected = [1.0, 10.0, 100.0, 1000.0];
        for (g, e) in grid.iter().zip(expected) {
            assert!((g - e).abs() < 1e-9 * e);
        }
        assert_eq!((grid[0], grid[3]), (1.0, 1000.0));
    }
}
