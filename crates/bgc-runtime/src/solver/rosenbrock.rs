//! The L-stable Rosenbrock 2(3) pair of Shampine and Reichelt (MATLAB's ode23s), with
//! its own dense output. W = I − h·d·J is factored once per attempt.

use nalgebra::{DMatrix, DVector};

use super::dense::{Dense, StepDense};
use super::{Attempt, RejectCause, Stepper, Tolerance, first_non_finite};
use crate::field::Field;

pub(crate) struct Rosenbrock23 {
    d: f64,
    e32: f64,
    jac: DMatrix<f64>,
    /// The (t, x) at which `jac` and `dfdt` were computed, so rejections reuse them.
    jac_at: Option<f64>,
    dfdt: Vec<f64>,
    x_new: Vec<f64>,
    f_new: Vec<f64>,
    dense: StepDense,
    lu_count: u64,
}

impl Rosenbrock23 {
    pub fn new(n: usize) -> Rosenbrock23 {
        let d = 1.0 / (2.0 + std::f64::consts::SQRT_2);
        Rosenbrock23 {
            d,
            e32: 6.0 + std::f64::consts::SQRT_2,
            jac: DMatrix::zeros(n, n),
            jac_at: None,
            dfdt: vec![0.0; n],
            x_new: vec![0.0; n],
            f_new: vec![0.0; n],
            dense: StepDense {
                t0: 0.0,
                h: 0.0,
                dense: Dense::Rosenbrock {
                    x0: vec![0.0; n],
                    k1: vec![0.0; n],
                    k2: vec![0.0; n],
                    d,
                },
            },
            lu_count: 0,
        }
    }

    fn update_jacobian(&mut self, field: &mut dyn Field, t: f64, x: &[f64], f0: &[f64]) {
        if self.jac_at == Some(t) {
            return;
        }
        field.jacobian(t, x, f0, &mut self.jac);
        // ∂f/∂t by a forward difference in time.
        let dt = (f64::EPSILON.sqrt()) * t.abs().max(1.0);
        let mut f_t = vec![0.0; x.len()];
        field.rhs(t + dt, x, &mut f_t);
        for i in 0..x.len() {
            self.dfdt[i] = (f_t[i] - f0[i]) / dt;
        }
        self.jac_at = Some(t);
    }
}

impl Stepper for Rosenbrock23 {
    fn order(&self) -> i32 {
        3
    }

    fn reset(&mut self) {
        self.jac_at = None;
    }

    fn attempt(
        &mut self,
        field: &mut dyn Field,
        t: f64,
        x: &[f64],
        f0: &[f64],
        h: f64,
        tol: &Tolerance,
    ) -> Attempt {
        let n = x.len();
        let d = self.d;
        self.update_jacobian(field, t, x, f0);
        let w = DMatrix::identity(n, n) - &self.jac * (h * d);
        self.lu_count += 1;
        let lu = w.lu();
        if !lu.is_invertible() {
            return Attempt::Rejected {
                h_next: h * 0.25,
                cause: RejectCause::Singular,
            };
        }
        let solve = |rhs: Vec<f64>| -> Vec<f64> {
            lu.solve(&DVector::from_vec(rhs))
                .map(|v| v.as_slice().to_vec())
                .unwrap_or_else(|| vec![f64::NAN; n])
        };
        let k1 = solve((0..n).map(|i| f0[i] + h * d * self.dfdt[i]).collect());
        let mid: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * k1[i]).collect();
        let mut f1 = vec![0.0; n];
        field.rhs(t + 0.5 * h, &mid, &mut f1);
        if let Some((state, value)) = first_non_finite(&f1) {
            return Attempt::NonFinite {
                t: t + 0.5 * h,
                state,
                value,
            };
        }
        let k2: Vec<f64> = solve((0..n).map(|i| f1[i] - k1[i]).collect())
            .iter()
            .zip(&k1)
            .map(|(a, b)| a + b)
            .collect();
        for i in 0..n {
            self.x_new[i] = x[i] + h * k2[i];
        }
        field.rhs(t + h, &self.x_new, &mut self.f_new);
        if let Some((state, value)) = first_non_finite(&self.f_new) {
            return Attempt::NonFinite {
                t: t + h,
                state,
                value,
            };
        }
        let k3 = solve(
            (0..n)
                .map(|i| {
                    self.f_new[i] - self.e32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i])
                        + h * d * self.dfdt[i]
                })
                .collect(),
        );
        let err_vec: Vec<f64> = (0..n)
            .map(|i| h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i]))
            .collect();
        let err = tol.norm(&err_vec, x, &self.x_new);
        let fac = if err.is_finite() {
            (0.8 * err.max(1e-12).powf(-1.0 / 3.0)).clamp(0.2, 5.0)
        } else {
            0.1
        };
        if err <= 1.0 {
            self.dense = StepDense {
                t0: t,
                h,
                dense: Dense::Rosenbrock {
                    x0: x.to_vec(),
                    k1,
                    k2,
                    d,
                },
            };
            self.jac_at = None;
            Attempt::Accepted { h_next: h * fac }
        } else {
            Attempt::Rejected {
                h_next: h * fac.min(0.5),
                cause: RejectCause::Error,
            }
        }
    }

    fn x_new(&self) -> &[f64] {
        &self.x_new
    }

    fn f_new(&self) -> &[f64] {
        &self.f_new
    }

    fn dense(&self) -> &StepDense {
        &self.dense
    }

    fn lu_decompositions(&self) -> u64 {
        self.lu_count
    }
}
