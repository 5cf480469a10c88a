//! Damped Newton iteration with a dense Gaussian-elimination solve, for algebraic loops;
//! a singular Jacobian (a guess on a stationary point of the law) moves the iterate off
//! the point instead of failing.
//!
//! This file uses `std` only: the code generator copies it verbatim into every
//! generated crate (`src/newton.rs`), so the interpreter and the generated code run
//! literally the same iteration and their results are bit-identical.

/// Iterations before giving up.
pub const MAX_ITERATIONS: usize = 50;
/// Converged when the Newton step is below this, relative to `1 + |x|` (max norm);
/// convergence is quadratic, so the error left after that step is far smaller.
const STEP_TOLERANCE: f64 = 1e-10;
/// Step halvings tried while the residual does not decrease.
const MAX_HALVINGS: usize = 10;
/// A singular Jacobian (a guess on a stationary point of the law, such as e = 0 for
/// f = exp(−e²) or f = e³) moves the iterate by this much relative to `1 + |x|`, in
/// alternating directions of growing size, at most [`MAX_PERTURBATIONS`] times per
/// solve. Big enough that the slope there gives a step the line search can damp into
/// the root's basin (1e-6 leaves the slope so flat that the first step lands where the
/// law is flat again), small enough to stay near the guess.
const PERTURBATION: f64 = 1e-2;
const MAX_PERTURBATIONS: i32 = 4;

/// Why a solve failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NewtonFailure {
    /// No convergence within [`MAX_ITERATIONS`]; the last residual's max norm.
    NotConverged { residual: f64 },
    /// The Jacobian was singular (or not finite) at an iterate, and stayed so after
    /// [`MAX_PERTURBATIONS`] moves of the iterate.
    Singular,
    /// The residual became NaN or infinite.
    NonFinite,
}

impl std::fmt::Display for NewtonFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NewtonFailure::NotConverged { residual } => write!(
                f,
                "has no solution Newton's method can find: no convergence in \
                 {MAX_ITERATIONS} iterations (residual {residual:e})"
            ),
            NewtonFailure::Singular => {
                write!(
                    f,
                    "has no solution Newton's method can find: singular Jacobian"
                )
            }
            NewtonFailure::NonFinite => write!(
                f,
                "has no solution Newton's method can find: the residual is not finite"
            ),
        }
    }
}

/// Scratch space and the remembered solution of one Newton block; allocated once.
#[derive(Clone, Debug)]
pub struct NewtonWork {
    n: usize,
    /// Where the next solve starts: the last solution, or the initial guess.
    start: Vec<f64>,
    x: Vec<f64>,
    trial: Vec<f64>,
    step: Vec<f64>,
    residual: Vec<f64>,
    jacobian: Vec<f64>,
}

impl NewtonWork {
    pub fn new(n: usize) -> NewtonWork {
        NewtonWork {
            n,
            start: vec![0.0; n],
            x: vec![0.0; n],
            trial: vec![0.0; n],
            step: vec![0.0; n],
            residual: vec![0.0; n],
            jacobian: vec![0.0; n * n],
        }
    }

    /// Forget the remembered solution (at the start of a run), so runs repeat exactly.
    pub fn reset(&mut self) {
        self.start.fill(0.0);
    }

    /// The point of the last evaluation: the solution after success, NaN after failure.
    pub fn solution(&self) -> &[f64] {
        &self.x
    }

    /// Solve `residual(x) = 0`. `eval(x, residual, jacobian)` fills the residual and the
    /// row-major Jacobian at `x`. The last call of `eval` is always at the returned
    /// point, so whatever `eval` computed on the side is consistent with it. On failure
    /// that point is all NaN (so everything downstream is NaN) and the remembered
    /// solution is kept for the next solve.
    pub fn solve(
        &mut self,
        mut eval: impl FnMut(&[f64], &mut [f64], &mut [f64]),
    ) -> Result<(), NewtonFailure> {
        let result = self.iterate(&mut eval);
        match result {
            Ok(()) => self.start.copy_from_slice(&self.x),
            Err(_) => {
                self.x.fill(f64::NAN);
                eval(&self.x, &mut self.residual, &mut self.jacobian);
            }
        }
        result
    }

    fn iterate(
        &mut self,
        eval: &mut impl FnMut(&[f64], &mut [f64], &mut [f64]),
    ) -> Result<(), NewtonFailure> {
        self.x.copy_from_slice(&self.start);
        eval(&self.x, &mut self.residual, &mut self.jacobian);
        let mut norm = max_norm(&self.residual);
        let mut perturbations = 0;
        for _ in 0..MAX_ITERATIONS {
            if !norm.is_finite() {
                return Err(NewtonFailure::NonFinite);
            }
            if norm == 0.0 {
                return Ok(());
            }
            // The step solves J·step = −r; elimination overwrites the Jacobian, which
            // the next evaluation refills.
            for (s, r) in self.step.iter_mut().zip(&self.residual) {
                *s = -r;
            }
            if !eliminate(self.n, &mut self.jacobian, &mut self.step) {
                if perturbations == MAX_PERTURBATIONS {
                    return Err(NewtonFailure::Singular);
                }
                // Zero slope: Newton has no direction here, so move off the point.
                let size = PERTURBATION * (-2.0_f64).powi(perturbations);
                perturbations += 1;
                for x in &mut self.x {
                    *x += size * (1.0 + x.abs());
                }
                eval(&self.x, &mut self.residual, &mut self.jacobian);
                norm = max_norm(&self.residual);
                continue;
            }
            let small = max_norm(&self.step) <= STEP_TOLERANCE * (1.0 + max_norm(&self.x));
            let mut lambda = 1.0;
            for halving in 0..=MAX_HALVINGS {
                for ((t, x), s) in self.trial.iter_mut().zip(&self.x).zip(&self.step) {
                    *t = x + lambda * s;
                }
                eval(&self.trial, &mut self.residual, &mut self.jacobian);
                let trial_norm = max_norm(&self.residual);
                let decreased = trial_norm.is_finite() && trial_norm < norm;
                if small || decreased || halving == MAX_HALVINGS {
                    norm = trial_norm;
                    break;
                }
                lambda *= 0.5;
            }
            self.x.copy_from_slice(&self.trial);
            if small {
                return Ok(());
            }
        }
        Err(NewtonFailure::NotConverged { residual: norm })
    }
}

/// The largest magnitude; NaN if any entry is NaN.
fn max_norm(v: &[f64]) -> f64 {
    let mut m = 0.0_f64;
    for &x in v {
        if x.is_nan() {
            return f64::NAN;
        }
        m = m.max(x.abs());
    }
    m
}

/// Solve `a · x = b` in place (`b` becomes `x`) by Gaussian elimination with partial
/// pivoting; `a` is row-major `n × n` and is destroyed. False when singular.
fn eliminate(n: usize, a: &mut [f64], b: &mut [f64]) -> bool {
    for k in 0..n {
        let mut pivot = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                pivot = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if pivot != k {
            for j in 0..n {
                a.swap(k * n + j, pivot * n + j);
            }
            b.swap(k, pivot);
        }
        for i in k + 1..n {
            let factor = a[i * n + k] / a[k * n + k];
            for j in k + 1..n {
                a[i * n + j] -= factor * a[k * n + j];
            }
            b[i] -= factor * b[k];
        }
    }
    for i in (0..n).rev() {
        let mut sum = b[i];
        for j in i + 1..n {
            sum -= a[i * n + j] * b[j];
        }
        b[i] = sum / a[i * n + i];
    }
    true
}
