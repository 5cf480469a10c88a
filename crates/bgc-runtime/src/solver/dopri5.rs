//! Dormand–Prince 5(4) after Hairer's DOPRI5: FSAL, PI step-size control, the
//! 5th-order continuous extension (`contd5`) and Hairer's stiffness test, run on every
//! accepted step: `Auto` switches to Radau5 when it fires, plain `Dopri5` reports when.

use super::dense::{Dense, StepDense};
use super::{Attempt, RejectCause, Stepper, Tolerance, first_non_finite};
use crate::field::Field;

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Difference between the 5th- and 4th-order weights (Hairer's E1…E7).
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Dense output weights (Hairer's D1…D7).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// Hairer's bound on h·|λ| above which a step counts as limited by stability (the
/// stability region reaches about −3.3 on the real axis).
const HLAMB_STIFF: f64 = 3.25;

/// The controller's memory after a (re)start.
const FAC_OLD_START: f64 = 1e-4;
/// Hairer's PI controller constants.
const BETA: f64 = 0.04;
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

pub(crate) struct Dopri5 {
    k: [Vec<f64>; 7],
    stage: Vec<f64>,
    /// The 6th stage's state: a buffer of its own (the other stages share `stage`), so
    /// the stiffness test reads it without a copy.
    stage6: Vec<f64>,
    x_new: Vec<f64>,
    err: Vec<f64>,
    dense: StepDense,
    fac_old: f64,
    /// `fac_old^BETA`, computed once per accepted step rather than once per attempt.
    fac_old_pow: f64,
    last_rejected: bool,
    stiff_count: u32,
    nonstiff_count: u32,
    /// The end of the step on which the test first fired; it is not run after that.
    stiff_since: Option<f64>,
    /// Accepted steps from that one on (it included).
    stiff_steps: u64,
}

impl Dopri5 {
    pub fn new(n: usize) -> Dopri5 {
        Dopri5 {
            k: std::array::from_fn(|_| vec![0.0; n]),
            stage: vec![0.0; n],
            stage6: vec![0.0; n],
            x_new: vec![0.0; n],
            err: vec![0.0; n],
            dense: StepDense {
                t0: 0.0,
                h: 0.0,
                dense: Dense::Dopri {
                    coeffs: std::array::from_fn(|_| vec![0.0; n]),
                },
            },
            fac_old: 1e-4,
            fac_old_pow: FAC_OLD_START.powf(BETA),
            last_rejected: false,
            stiff_count: 0,
            nonstiff_count: 0,
            stiff_since: None,
            stiff_steps: 0,
        }
    }

    /// Hairer's test: h·|λ| ≈ h‖k7 − k6‖ / ‖x_new − stage6‖ ≥ 3.25 on 15 accepted steps
    /// (with fewer than 6 non-stiff steps in between) means the step is limited by
    /// stability, not accuracy. `t_end` is the end of the accepted step.
    fn stiffness_test(&mut self, h: f64, t_end: f64) {
        // One pass for both sums, and the squares compared (no root, no division): the
        // test runs on every accepted step.
        let n = self.x_new.len();
        let (k7, k6) = (&self.k[6][..n], &self.k[5][..n]);
        let (x_new, stage6) = (&self.x_new[..n], &self.stage6[..n]);
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..n {
            let (dk, dx) = (k7[i] - k6[i], x_new[i] - stage6[i]);
            num += dk * dk;
            den += dx * dx;
        }
        if den > 0.0 && h * h * num > HLAMB_STIFF * HLAMB_STIFF * den {
            self.nonstiff_count = 0;
            self.stiff_count += 1;
            if self.stiff_count >= 15 {
                self.stiff_since = Some(t_end);
                self.stiff_steps = 1;
            }
        } else {
            self.nonstiff_count += 1;
            if self.nonstiff_count >= 6 {
                self.stiff_count = 0;
            }
        }
    }
}

impl Stepper for Dopri5 {
    fn order(&self) -> i32 {
        5
    }

    fn reset(&mut self) {
        self.fac_old = FAC_OLD_START;
        self.fac_old_pow = FAC_OLD_START.powf(BETA);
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
        self.k[0].copy_from_slice(f0);
        for s in 1..7 {
            // One monomorphic kernel per stage, so the sum over earlier stages unrolls.
            let stage = if s == 5 {
                &mut self.stage6
            } else {
                &mut self.stage
            };
            let k = &self.k;
            match s {
                1 => combine::<1>(stage, x, h, k, &A[1]),
                2 => combine::<2>(stage, x, h, k, &A[2]),
                3 => combine::<3>(stage, x, h, k, &A[3]),
                4 => combine::<4>(stage, x, h, k, &A[4]),
                5 => combine::<5>(stage, x, h, k, &A[5]),
                _ => combine::<6>(stage, x, h, k, &A[6]),
            }
            field.rhs(t + C[s] * h, stage, &mut self.k[s]);
            if let Some((state, value)) = first_non_finite(&self.k[s]) {
                self.last_rejected = true;
                return Attempt::NonFinite {
                    t: t + C[s] * h,
                    state,
                    value,
                };
            }
        }
        // Stage 7 is evaluated at the 5th-order solution (FSAL).
        self.x_new.copy_from_slice(&self.stage);
        weighted_sum(&mut self.err, h, &self.k, &E);
        let err = tol.norm(&self.err, x, &self.x_new);
        let expo = 0.2 - BETA * 0.75;
        let fac11 = err.powf(expo);
        if err <= 1.0 {
            let fac = (fac11 / self.fac_old_pow / SAFETY).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
            let mut h_next = h / fac;
            if self.last_rejected {
                h_next = h_next.min(h);
            }
            self.fac_old = err.max(FAC_OLD_START);
            self.fac_old_pow = self.fac_old.powf(BETA);
            self.last_rejected = false;
            match self.stiff_since {
                None => self.stiffness_test(h, t + h),
                Some(_) => self.stiff_steps += 1,
            }
            self.store_dense(t, x, h);
            Attempt::Accepted { h_next }
        } else {
            self.last_rejected = true;
            let h_next = if err.is_finite() {
                h / (fac11 / SAFETY).min(1.0 / FAC_MIN)
            } else {
                h * 0.1
            };
            Attempt::Rejected {
                h_next,
                cause: RejectCause::Error,
            }
        }
    }

    fn x_new(&self) -> &[f64] {
        &self.x_new
    }

    fn f_new(&self) -> &[f64] {
        &self.k[6]
    }

    fn dense(&self) -> &StepDense {
        &self.dense
    }

    fn stiff_since(&self) -> Option<(f64, u64)> {
        Some((self.stiff_since?, self.stiff_steps))
    }
}

impl Dopri5 {
    fn store_dense(&mut self, t: f64, x: &[f64], h: f64) {
        let Dense::Dopri { coeffs } = &mut self.dense.dense else {
            unreachable!("Dopri5 always stores its own dense output")
        };
        let [r1, r2, r3, r4, r5] = coeffs;
        weighted_sum(r5, h, &self.k, &D);
        let n = r5.len();
        let (x, x_new, k0, k6) = (&x[..n], &self.x_new[..n], &self.k[0][..n], &self.k[6][..n]);
        let (r1, r2, r3, r4) = (&mut r1[..n], &mut r2[..n], &mut r3[..n], &mut r4[..n]);
        for i in 0..n {
            let dx = x_new[i] - x[i];
            let bspl = h * k0[i] - dx;
            r1[i] = x[i];
            r2[i] = dx;
            r3[i] = bspl;
            r4[i] = dx - h * k6[i] - bspl;
        }
        self.dense.t0 = t;
        self.dense.h = h;
    }
}

/// `out = x + h·Σ_{j<S} a_j k_j`, summed in stage order (as Hairer's code does).
fn combine<const S: usize>(out: &mut [f64], x: &[f64], h: f64, k: &[Vec<f64>; 7], a: &[f64; 6]) {
    let n = out.len();
    let x = &x[..n];
    let k: [&[f64]; S] = std::array::from_fn(|j| &k[j][..n]);
    for i in 0..n {
        let mut acc = 0.0;
        for j in 0..S {
            acc += a[j] * k[j][i];
        }
        out[i] = x[i] + h * acc;
    }
}

/// `out = h·Σ_j w_j k_j` over all seven stages, summed in stage order.
fn weighted_sum(out: &mut [f64], h: f64, k: &[Vec<f64>; 7], w: &[f64; 7]) {
    let n = out.len();
    let k: [&[f64]; 7] = std::array::from_fn(|j| &k[j][..n]);
    for i in 0..n {
        let mut acc = 0.0;
        for j in 0..7 {
            acc += w[j] * k[j][i];
        }
        out[i] = h * acc;
    }
}
