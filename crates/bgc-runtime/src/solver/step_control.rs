//! Shared step-size machinery: the weighted RMS error norm, tolerances and Hairer's
//! initial step guess (`hinit`).

use crate::field::Field;

/// Tolerances and the step-size bound every method honours.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tolerance {
    pub rtol: f64,
    pub atol: f64,
    pub max_step: f64,
}

impl Tolerance {
    /// Weighted RMS norm of `err` with weights `atol + rtol·max(|a|, |b|)`.
    pub fn norm(&self, err: &[f64], a: &[f64], b: &[f64]) -> f64 {
        if err.is_empty() {
            return 0.0;
        }
        let sum: f64 = err
            .iter()
            .zip(a.iter().zip(b))
            .map(|(e, (ai, bi))| {
                let scale = self.atol + self.rtol * ai.abs().max(bi.abs());
                (e / scale).powi(2)
            })
            .sum();
        (sum / err.len() as f64).sqrt()
    }
}

/// Hairer's initial step (`hinit` in DOPRI5): a step whose Euler error estimate is
/// about the tolerance, for a method of the given order. `f0` is f(t, x).
pub(crate) fn initial_step(
    field: &mut dyn Field,
    t: f64,
    x: &[f64],
    f0: &[f64],
    order: i32,
    tol: &Tolerance,
    direction_span: f64,
) -> f64 {
    let dnf = tol.norm(f0, x, x);
    let dny = tol.norm(x, x, x);
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        0.01 * dny / dnf
    };
    h = h.min(tol.max_step).min(direction_span);
    let x1: Vec<f64> = x.iter().zip(f0).map(|(xi, fi)| xi + h * fi).collect();
    let mut f1 = vec![0.0; x.len()];
    field.rhs(t + h, &x1, &mut f1);
    let diff: Vec<f64> = f1.iter().zip(f0).map(|(a, b)| a - b).collect();
    let der2 = tol.norm(&diff, x, x) / h;
    let der12 = der2.max(dnf.sqrt());
    let h1 = if !der12.is_finite() {
        h * 1e-3
    } else if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / f64::from(order))
    };
    (100.0 * h).min(h1).min(tol.max_step).min(direction_span)
}

/// True when `h` is too small to make progress at `t` (the underflow rule).
pub(crate) fn underflows(h: f64, t: f64) -> bool {
    h < 1e-14 * t.abs().max(1.0)
}
