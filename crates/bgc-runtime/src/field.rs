//! The vector field the solvers integrate: the model's right-hand side, or, while the
//! motion slides on a switching surface, the Filippov combination of both sides.

use nalgebra::DMatrix;

use crate::sliding::{self, Slide};
use crate::system::System;

/// What a solver needs: f(t, x) and its Jacobian.
pub(crate) trait Field {
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
    /// d f / d x at (t, x) into `jac`; `f0` is f(t, x) (used by finite differences).
    fn jacobian(&mut self, t: f64, x: &[f64], f0: &[f64], jac: &mut DMatrix<f64>);
}

/// A `System` seen as a field, counting evaluations, with an optional sliding mode.
pub(crate) struct Model<'s, S: System + ?Sized> {
    pub sys: &'s mut S,
    pub sliding: Option<Slide>,
    pub rhs_evals: u64,
    pub jacobian_evals: u64,
    pub scratch: sliding::Scratch,
    /// The outputs of the side g < 0 while sliding (`outputs`).
    y_neg: Vec<f64>,
}

/// Number of virtual guards appended to the model's own (the sliding exits α, 1 − α).
pub(crate) const VIRTUAL_GUARDS: usize = 2;

impl<'s, S: System + ?Sized> Model<'s, S> {
    pub fn new(sys: &'s mut S) -> Model<'s, S> {
        let scratch = sliding::Scratch::new(sys.n_states(), sys.n_roots());
        let y_neg = vec![0.0; sys.n_outputs()];
        Model {
            sys,
            sliding: None,
            rhs_evals: 0,
            jacobian_evals: 0,
            scratch,
            y_neg,
        }
    }

    /// The outputs at (t, x). While sliding, the motion follows α f⁺ + (1 − α) f⁻, so
    /// the outputs are combined with the same weights: one side's alone would show, say,
    /// a stuck body's full Coulomb force and a net force that its constant velocity
    /// contradicts. An output equal on both sides is kept as it is, to the bit.
    pub fn outputs(&mut self, t: f64, x: &[f64], y: &mut [f64]) {
        let Some(slide) = self.sliding else {
            self.sys.outputs(t, x, y);
            return;
        };
        let mut f_pos = std::mem::take(&mut self.scratch.f);
        let mut f_neg = std::mem::take(&mut self.scratch.f_neg);
        let (rate_pos, rate_neg) = sliding::side_rates(
            self.sys,
            slide,
            t,
            x,
            &mut f_pos,
            &mut f_neg,
            &mut self.scratch,
        );
        self.scratch.f = f_pos;
        self.scratch.f_neg = f_neg;
        self.rhs_evals += 2;
        let alpha = sliding::alpha(rate_pos, rate_neg);
        let saved = self.sys.mode(slide.root);
        self.sys.set_mode(slide.root, slide.positive_mode);
        self.sys.outputs(t, x, y);
        self.sys.set_mode(slide.root, !slide.positive_mode);
        self.sys.outputs(t, x, &mut self.y_neg);
        self.sys.set_mode(slide.root, saved);
        for (pos, &neg) in y.iter_mut().zip(&self.y_neg) {
            if *pos != neg {
                *pos = alpha * *pos + (1.0 - alpha) * neg;
            }
        }
    }

    /// Number of guards the event monitor watches (model roots + virtual ones).
    pub fn n_guards(&self) -> usize {
        self.sys.n_roots() + VIRTUAL_GUARDS
    }

    /// All guards at (t, x): the model's roots, then α and 1 − α while sliding
    /// (constant 1 otherwise, so they never cross).
    pub fn guards(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        let n_roots = self.sys.n_roots();
        self.sys.roots(t, x, &mut g[..n_roots]);
        match self.sliding {
            Some(slide) => {
                let mut f = std::mem::take(&mut self.scratch.f);
                let alpha = sliding::filippov(self.sys, slide, t, x, &mut f, &mut self.scratch);
                self.scratch.f = f;
                self.rhs_evals += 2;
                g[n_roots] = alpha;
                g[n_roots + 1] = 1.0 - alpha;
            }
            None => {
                g[n_roots] = 1.0;
                g[n_roots + 1] = 1.0;
            }
        }
    }
}

impl<S: System + ?Sized> Field for Model<'_, S> {
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        match self.sliding {
            Some(slide) => {
                sliding::filippov(self.sys, slide, t, x, dx, &mut self.scratch);
                self.rhs_evals += 2;
            }
            None => {
                self.sys.rhs(t, x, dx);
                self.rhs_evals += 1;
            }
        }
    }

    fn jacobian(&mut self, t: f64, x: &[f64], f0: &[f64], jac: &mut DMatrix<f64>) {
        self.jacobian_evals += 1;
        if self.sliding.is_none()
            && let Some(pattern) = self.sys.jacobian_pattern()
        {
            let pattern: Vec<(u32, u32)> = pattern.to_vec();
            let mut values = vec![0.0; pattern.len()];
            self.sys.jacobian(t, x, &mut values);
            jac.fill(0.0);
            for (&(row, col), value) in pattern.iter().zip(values) {
                jac[(row as usize, col as usize)] += value;
            }
            return;
        }
        finite_difference_jacobian(self, t, x, f0, jac);
    }
}

/// Forward differences, column by column, with Hairer's increment
/// `sqrt(ε · max(1e-5, |x_j|))`.
pub(crate) fn finite_difference_jacobian(
    field: &mut dyn Field,
    t: f64,
    x: &[f64],
    f0: &[f64],
    jac: &mut DMatrix<f64>,
) {
    let n = x.len();
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; n];
    for j in 0..n {
        let delta = (f64::EPSILON * x[j].abs().max(1e-5)).sqrt();
        xp[j] = x[j] + delta;
        field.rhs(t, &xp, &mut fp);
        for i in 0..n {
            jac[(i, j)] = (fp[i] - f0[i]) / delta;
        }
        xp[j] = x[j];
    }
}
