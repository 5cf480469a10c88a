//! Radau IIA of order 5 (three stages) after Hairer's RADAU5: simplified Newton on
//! the stage increments Z with the real 3n×3n iteration matrix `I − h·(A ⊗ J)`, and
//! Hairer's error estimate through `(γ/h)·I − J`.

use nalgebra::{DMatrix, DVector};

use super::dense::{Dense, StepDense};
use super::{Attempt, RejectCause, Stepper, Tolerance, first_non_finite};
use crate::field::Field;

const MAX_NEWTON: usize = 10;

pub(crate) struct Radau5 {
    a: [[f64; 3]; 3],
    c: [f64; 3],
    /// Hairer's DD1..DD3 (embedded error weights) and the real eigenvalue γ = U1.
    dd: [f64; 3],
    gamma: f64,
    jac: DMatrix<f64>,
    jac_at: Option<f64>,
    x_new: Vec<f64>,
    f_new: Vec<f64>,
    dense: StepDense,
    first: bool,
    last_rejected: bool,
    lu_count: u64,
}

impl Radau5 {
    pub fn new(n: usize) -> Radau5 {
        let s6 = 6.0_f64.sqrt();
        let gamma = 30.0 / (6.0 + 81.0_f64.cbrt() - 9.0_f64.cbrt());
        let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
        Radau5 {
            a: [
                [
                    (88.0 - 7.0 * s6) / 360.0,
                    (296.0 - 169.0 * s6) / 1800.0,
                    (-2.0 + 3.0 * s6) / 225.0,
                ],
                [
                    (296.0 + 169.0 * s6) / 1800.0,
                    (88.0 + 7.0 * s6) / 360.0,
                    (-2.0 - 3.0 * s6) / 225.0,
                ],
                [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
            ],
            c,
            dd: [
                -(13.0 + 7.0 * s6) / 3.0,
                (-13.0 + 7.0 * s6) / 3.0,
                -1.0 / 3.0,
            ],
            gamma,
            jac: DMatrix::zeros(n, n),
            jac_at: None,
            x_new: vec![0.0; n],
            f_new: vec![0.0; n],
            dense: StepDense {
                t0: 0.0,
                h: 0.0,
                dense: Dense::Collocation {
                    x0: vec![0.0; n],
                    z: std::array::from_fn(|_| vec![0.0; n]),
                    c,
                },
            },
            first: true,
            last_rejected: false,
            lu_count: 0,
        }
    }

    /// Solve the collocation equations for Z by simplified Newton. `None`: no convergence.
    fn newton(
        &mut self,
        field: &mut dyn Field,
        t: f64,
        x: &[f64],
        h: f64,
        tol: &Tolerance,
    ) -> Result<Vec<f64>, Attempt> {
        let n = x.len();
        let mut m = DMatrix::identity(3 * n, 3 * n);
        for bi in 0..3 {
            for bj in 0..3 {
                let coeff = h * self.a[bi][bj];
                for i in 0..n {
                    for j in 0..n {
                        m[(bi * n + i, bj * n + j)] -= coeff * self.jac[(i, j)];
                    }
                }
            }
        }
        self.lu_count += 1;
        let lu = m.lu();
        if !lu.is_invertible() {
            return Err(Attempt::Rejected {
                h_next: h * 0.5,
                cause: RejectCause::Singular,
            });
        }
        let mut z = vec![0.0; 3 * n];
        let mut f = vec![0.0; 3 * n];
        let mut stage = vec![0.0; n];
        let mut previous_norm: Option<f64> = None;
        // One increment larger than the one before is forgiven: a jump that the stages
        // straddle (`noevent(q > c)`) shows only once the first update has moved a
        // stage across it, after which the iteration converges. Refusing it rejected
        // every step across the jump at every size, and the run stopped at the jump.
        let mut grew = false;
        for _ in 0..MAX_NEWTON {
            for s in 0..3 {
                for i in 0..n {
                    stage[i] = x[i] + z[s * n + i];
                }
                field.rhs(t + self.c[s] * h, &stage, &mut f[s * n..(s + 1) * n]);
                if let Some((state, value)) = first_non_finite(&f[s * n..(s + 1) * n]) {
                    return Err(Attempt::NonFinite {
                        t: t + self.c[s] * h,
                        state,
                        value,
                    });
                }
            }
            let mut residual = DVector::zeros(3 * n);
            for bi in 0..3 {
                for i in 0..n {
                    let af: f64 = (0..3).map(|bj| self.a[bi][bj] * f[bj * n + i]).sum();
                    residual[bi * n + i] = -z[bi * n + i] + h * af;
                }
            }
            let Some(delta) = lu.solve(&residual) else {
                return Err(Attempt::Rejected {
                    h_next: h * 0.5,
                    cause: RejectCause::Singular,
                });
            };
            for (zi, di) in z.iter_mut().zip(delta.iter()) {
                *zi += di;
            }
            let norm = (0..3)
                .map(|s| tol.norm(&delta.as_slice()[s * n..(s + 1) * n], x, x))
                .fold(0.0, f64::max);
            if !norm.is_finite() {
                break;
            }
            let converged = match previous_norm {
                _ if norm <= 1e-10 => true,
                Some(prev) => {
                    let rate = norm / prev;
                    if rate >= 0.99 {
                        if grew {
                            break;
                        }
                        grew = true;
                        previous_norm = Some(norm);
                        continue;
                    }
                    rate / (1.0 - rate) * norm <= 0.03
                }
                None => false,
            };
            if converged {
                return Ok(z);
            }
            previous_norm = Some(norm);
        }
        Err(Attempt::Rejected {
            h_next: h * 0.5,
            cause: RejectCause::Newton,
        })
    }

    /// Hairer's estimate: ((γ/h) I − J)⁻¹ (f0 + Σ dd_i Z_i / h), refined once by
    /// another solve when it is large at a first or post-rejection step.
    fn error_estimate(
        &mut self,
        field: &mut dyn Field,
        (t, h): (f64, f64),
        x: &[f64],
        f0: &[f64],
        z: &[f64],
        tol: &Tolerance,
    ) -> f64 {
        let n = x.len();
        let e1 = DMatrix::identity(n, n) * (self.gamma / h) - &self.jac;
        self.lu_count += 1;
        let lu = e1.lu();
        let f2: Vec<f64> = (0..n)
            .map(|i| (0..3).map(|s| self.dd[s] * z[s * n + i]).sum::<f64>() / h)
            .collect();
        let solve = |v: Vec<f64>| {
            lu.solve(&DVector::from_vec(v))
                .map(|s| s.as_slice().to_vec())
        };
        let Some(cont) = solve((0..n).map(|i| f0[i] + f2[i]).collect()) else {
            return f64::INFINITY;
        };
        let mut err = tol.norm(&cont, x, &self.x_new).max(1e-10);
        if err >= 1.0 && (self.first || self.last_rejected) {
            let shifted: Vec<f64> = (0..n).map(|i| x[i] + cont[i]).collect();
            let mut fs = vec![0.0; n];
            field.rhs(t, &shifted, &mut fs);
            match solve((0..n).map(|i| fs[i] + f2[i]).collect()) {
                Some(cont2) => err = tol.norm(&cont2, x, &self.x_new).max(1e-10),
                None => return f64::INFINITY,
            }
        }
        err
    }
}

impl Stepper for Radau5 {
    fn order(&self) -> i32 {
        5
    }

    fn reset(&mut self) {
        self.jac_at = None;
        self.first = true;
        self.last_rejected = false;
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
        if self.jac_at != Some(t) {
            field.jacobian(t, x, f0, &mut self.jac);
            self.jac_at = Some(t);
        }
        let z = match self.newton(field, t, x, h, tol) {
            Ok(z) => z,
            Err(outcome) => {
                self.last_rejected = true;
                return outcome;
            }
        };
        for i in 0..n {
            self.x_new[i] = x[i] + z[2 * n + i];
        }
        let err = self.error_estimate(field, (t, h), x, f0, &z, tol);
        let fac = if err.is_finite() {
            (0.9 * err.powf(-0.25)).clamp(0.2, 4.0)
        } else {
            0.1
        };
        if err <= 1.0 {
            field.rhs(t + h, &self.x_new, &mut self.f_new);
            if let Some((state, value)) = first_non_finite(&self.f_new) {
                return Attempt::NonFinite {
                    t: t + h,
                    state,
                    value,
                };
            }
            let h_next = if self.last_rejected {
                h * fac.min(1.0)
            } else {
                h * fac
            };
            let stages = std::array::from_fn(|s| z[s * n..(s + 1) * n].to_vec());
            self.dense = StepDense {
                t0: t,
                h,
                dense: Dense::Collocation {
                    x0: x.to_vec(),
                    z: stages,
                    c: self.c,
                },
            };
            self.first = false;
            self.last_rejected = false;
            self.jac_at = None;
            Attempt::Accepted { h_next }
        } else {
            self.last_rejected = true;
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
