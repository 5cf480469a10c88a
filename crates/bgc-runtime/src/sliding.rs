//! Filippov sliding motion on a switching surface g(x) = 0.
//!
//! With f⁺ the field on the side g > 0 and f⁻ the field on the side g < 0, the
//! sliding field is `f = α f⁺ + (1 − α) f⁻` with `α = ∇g·f⁻ / (∇g·f⁻ − ∇g·f⁺)`, which
//! makes the motion tangent to the surface. It exists while α ∈ [0, 1], i.e. while both
//! fields point at the surface; the runtime watches α and 1 − α as guards.

use crate::system::System;

/// An active sliding episode on one guard.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Slide {
    pub root: usize,
    /// The mode value that holds on the side g > 0.
    pub positive_mode: bool,
}

/// Buffers for the sliding computations, which run at every stage and guard sample
/// while sliding: the guards, f⁻, a field and a displaced state.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    g: Vec<f64>,
    pub f_neg: Vec<f64>,
    pub f: Vec<f64>,
    moved: Vec<f64>,
}

impl Scratch {
    pub fn new(n_states: usize, n_roots: usize) -> Scratch {
        Scratch {
            g: vec![0.0; n_roots],
            f_neg: vec![0.0; n_states],
            f: vec![0.0; n_states],
            moved: vec![0.0; n_states],
        }
    }
}

/// The rates of change of guard `slide.root` along the fields of both sides at (t, x),
/// as `(∇g·f⁺, ∇g·f⁻)`, with the fields written into `f_pos`, `f_neg`.
pub(crate) fn side_rates<S: System + ?Sized>(
    sys: &mut S,
    slide: Slide,
    t: f64,
    x: &[f64],
    f_pos: &mut [f64],
    f_neg: &mut [f64],
    scratch: &mut Scratch,
) -> (f64, f64) {
    let saved = sys.mode(slide.root);
    sys.set_mode(slide.root, slide.positive_mode);
    sys.rhs(t, x, f_pos);
    let rate_pos = directional_rate(sys, slide.root, t, x, f_pos, scratch);
    sys.set_mode(slide.root, !slide.positive_mode);
    sys.rhs(t, x, f_neg);
    let rate_neg = directional_rate(sys, slide.root, t, x, f_neg, scratch);
    sys.set_mode(slide.root, saved);
    (rate_pos, rate_neg)
}

/// The sliding field into `f` and its α at (t, x).
pub(crate) fn filippov<S: System + ?Sized>(
    sys: &mut S,
    slide: Slide,
    t: f64,
    x: &[f64],
    f: &mut [f64],
    scratch: &mut Scratch,
) -> f64 {
    let mut f_neg = std::mem::take(&mut scratch.f_neg);
    let (rate_pos, rate_neg) = side_rates(sys, slide, t, x, f, &mut f_neg, scratch);
    let alpha = alpha(rate_pos, rate_neg);
    for (fi, ni) in f.iter_mut().zip(&f_neg) {
        *fi = alpha * *fi + (1.0 - alpha) * ni;
    }
    scratch.f_neg = f_neg;
    alpha
}

/// α from the two rates; ½ when both are tangent (any convex combination then slides).
pub(crate) fn alpha(rate_pos: f64, rate_neg: f64) -> f64 {
    let denominator = rate_neg - rate_pos;
    if denominator.abs() <= f64::MIN_POSITIVE {
        0.5
    } else {
        rate_neg / denominator
    }
}

/// d/dτ g(t + τ, x + τ f) at τ = 0 by a forward difference; time is included so that
/// guards depending on t are differentiated along the motion.
fn directional_rate<S: System + ?Sized>(
    sys: &mut S,
    root: usize,
    t: f64,
    x: &[f64],
    f: &[f64],
    scratch: &mut Scratch,
) -> f64 {
    let Scratch { g, moved, .. } = scratch;
    let x_norm = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let f_norm = f.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
    let tau = f64::EPSILON.sqrt() * x_norm.max(t.abs()).max(1.0) / f_norm;
    sys.roots(t, x, g);
    let g0 = g[root];
    for ((m, xi), fi) in moved.iter_mut().zip(x).zip(f) {
        *m = xi + tau * fi;
    }
    sys.roots(t + tau, moved, g);
    (g[root] - g0) / tau
}
