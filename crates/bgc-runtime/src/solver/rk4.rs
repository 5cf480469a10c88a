//! Classical fixed-step Runge–Kutta 4 with a cubic Hermite interpolant for events and
//! grid output. It never rejects; the driver only shortens the step to land on event
//! times and the end time.

use super::dense::{Dense, StepDense};
use super::{Attempt, Stepper, Tolerance, first_non_finite};
use crate::field::Field;

pub(crate) struct Rk4 {
    step: f64,
    x_new: Vec<f64>,
    f_new: Vec<f64>,
    dense: StepDense,
}

impl Rk4 {
    pub fn new(n: usize, step: f64) -> Rk4 {
        Rk4 {
            step,
            x_new: vec![0.0; n],
            f_new: vec![0.0; n],
            dense: StepDense {
                t0: 0.0,
                h: 0.0,
                dense: Dense::Hermite {
                    x0: vec![0.0; n],
                    x1: vec![0.0; n],
                    f0: vec![0.0; n],
                    f1: vec![0.0; n],
                },
            },
        }
    }
}

impl Stepper for Rk4 {
    fn order(&self) -> i32 {
        4
    }

    fn reset(&mut self) {}

    fn attempt(
        &mut self,
        field: &mut dyn Field,
        t: f64,
        x: &[f64],
        f0: &[f64],
        h: f64,
        _tol: &Tolerance,
    ) -> Attempt {
        let n = x.len();
        let mut k2 = vec![0.0; n];
        let mut k3 = vec![0.0; n];
        let mut k4 = vec![0.0; n];
        let mut stage: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * f0[i]).collect();
        field.rhs(t + 0.5 * h, &stage, &mut k2);
        for i in 0..n {
            stage[i] = x[i] + 0.5 * h * k2[i];
        }
        field.rhs(t + 0.5 * h, &stage, &mut k3);
        for i in 0..n {
            stage[i] = x[i] + h * k3[i];
        }
        field.rhs(t + h, &stage, &mut k4);
        for (k, tk) in [(&k2, t + 0.5 * h), (&k3, t + 0.5 * h), (&k4, t + h)] {
            if let Some((state, value)) = first_non_finite(k) {
                return Attempt::NonFinite {
                    t: tk,
                    state,
                    value,
                };
            }
        }
        for i in 0..n {
            self.x_new[i] = x[i] + h / 6.0 * (f0[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        field.rhs(t + h, &self.x_new, &mut self.f_new);
        self.dense = StepDense {
            t0: t,
            h,
            dense: Dense::Hermite {
                x0: x.to_vec(),
                x1: self.x_new.clone(),
                f0: f0.to_vec(),
                f1: self.f_new.clone(),
            },
        };
        Attempt::Accepted { h_next: self.step }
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

    fn fixed_step(&self) -> Option<f64> {
        Some(self.step)
    }
}
