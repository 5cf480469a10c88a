//! Zero-crossing detection and location on the dense output of an accepted step.
//!
//! Each guard is sampled at [`SAMPLES`] points per step, so an excursion that leaves
//! and re-enters within one step is still seen. A sign change between two samples is
//! located by the Illinois variant of regula falsi, and the far (post-crossing) end of
//! the final bracket is returned.
//!
//! Zero band: a guard value with `|g| ≤ ZERO_BAND · max(largest |g| seen, SCALE_FLOOR)`
//! counts as zero and has no sign. Only a change between two non-zero signs is a
//! crossing, so a guard hovering at round-off (an R-S damper at rest, g ≈ ±1e-20) fires
//! nothing, and a guard that is zero at a restart takes the sign it has next.

use crate::system::Crossing;

/// Samples per step (the step's end included, its start carried from the last step).
pub(crate) const SAMPLES: usize = 8;
/// Relative width of the zero band: guard values within it count as zero.
pub const ZERO_BAND: f64 = 1e-14;
/// Lower bound on a guard's scale for the zero band.
pub const SCALE_FLOOR: f64 = 1e-3;

/// A located event: the post-crossing time and the guards that crossed there.
#[derive(Clone, Debug)]
pub(crate) struct Located {
    pub t: f64,
    pub crossings: Vec<Crossing>,
    /// A guard crossed more than once between two samples (an earlier crossing was
    /// found before the located one): the step is too long to resolve it.
    pub unresolved: bool,
}

/// The sign memory of every guard between steps.
pub(crate) struct GuardMonitor {
    last_sign: Vec<i8>,
    scale: Vec<f64>,
    /// Guards whose sign is tracked but whose crossings are not searched for (time
    /// events, which the driver schedules, and the guard currently sliding).
    pub excluded: Vec<bool>,
    samples: Vec<f64>,
}

impl GuardMonitor {
    pub fn new(n_guards: usize) -> GuardMonitor {
        GuardMonitor {
            last_sign: vec![0; n_guards],
            scale: vec![0.0; n_guards],
            excluded: vec![false; n_guards],
            samples: vec![0.0; n_guards],
        }
    }

    fn sign(&self, i: usize, g: f64) -> i8 {
        let band = ZERO_BAND * self.scale[i].max(SCALE_FLOOR);
        if g > band {
            1
        } else if g < -band {
            -1
        } else {
            0
        }
    }

    fn observe(&mut self, g: &[f64]) {
        for (s, v) in self.scale.iter_mut().zip(g) {
            if v.is_finite() {
                *s = s.max(v.abs());
            }
        }
    }

    /// After a restart: every guard takes its sign at the restart point, or none if it
    /// is in the zero band (it then adopts the first sign it shows).
    pub fn restart(&mut self, g: &[f64]) {
        self.observe(g);
        for (i, &gi) in g.iter().enumerate() {
            self.last_sign[i] = self.sign(i, gi);
        }
    }

    /// The last non-zero sign guard `i` showed (0: none since the last restart).
    pub fn last_sign(&self, i: usize) -> i8 {
        self.last_sign[i]
    }

    /// Scan the step [t0, t1]; `guards(τ, g)` evaluates every guard at τ on the dense
    /// output. Returns the earliest crossing, with the guards crossing simultaneously.
    pub fn scan(
        &mut self,
        t0: f64,
        t1: f64,
        guards: &mut dyn FnMut(f64, &mut [f64]),
    ) -> Option<Located> {
        let mut g = std::mem::take(&mut self.samples);
        let mut result = None;
        let mut previous = t0;
        for j in 1..=SAMPLES {
            let tau = if j == SAMPLES {
                t1
            } else {
                t0 + (t1 - t0) * (j as f64 / SAMPLES as f64)
            };
            guards(tau, &mut g);
            self.observe(&g);
            let mut candidates = Vec::new();
            for (i, &gi) in g.iter().enumerate() {
                let s = self.sign(i, gi);
                if s == 0 {
                    continue;
                }
                if !self.excluded[i] && self.last_sign[i] != 0 && s != self.last_sign[i] {
                    candidates.push((i, self.last_sign[i]));
                } else {
                    self.last_sign[i] = s;
                }
            }
            if !candidates.is_empty() {
                result = Some(self.locate(previous, tau, &candidates, guards, &mut g));
                break;
            }
            previous = tau;
        }
        self.samples = g;
        result
    }

    /// Locate each candidate's crossing in [a, b] and keep the earliest group.
    fn locate(
        &self,
        a: f64,
        b: f64,
        candidates: &[(usize, i8)],
        guards: &mut dyn FnMut(f64, &mut [f64]),
        g: &mut [f64],
    ) -> Located {
        let tol = 1e-12 * b.abs().max(1.0);
        let mut unresolved = false;
        let located: Vec<(usize, i8, f64)> = candidates
            .iter()
            .map(|&(i, s)| {
                let band = ZERO_BAND * self.scale[i].max(SCALE_FLOOR);
                // φ ≥ 0: not yet crossed; φ < 0: crossed.
                let mut phi = |tau: f64| {
                    guards(tau, g);
                    f64::from(s) * g[i] + band
                };
                let (t, refined) = earliest_crossing(a, b, tol, &mut phi);
                unresolved |= refined;
                (i, s, t)
            })
            .collect();
        let earliest = located.iter().map(|l| l.2).fold(f64::INFINITY, f64::min);
        let group: Vec<&(usize, i8, f64)> =
            located.iter().filter(|l| l.2 <= earliest + tol).collect();
        let t = group.iter().map(|l| l.2).fold(earliest, f64::max);
        Located {
            t,
            crossings: group
                .iter()
                .map(|&&(root, s, _)| Crossing {
                    root,
                    rising: s < 0,
                })
                .collect(),
            unresolved,
        }
    }
}

/// The first crossing of φ in [a, b] (φ(a) ≥ 0 > φ(b)) that sampling can see, and
/// whether an earlier one than the first located was found. After each location the
/// stretch before it is sampled again at [`SAMPLES`] points, and a sample already past
/// the crossing means an earlier one, searched for in its smaller bracket. A guard
/// oscillating far faster than the step (sin(1e9·t)) would otherwise give an
/// arbitrary one of its many crossings, and the storm would go unnoticed.
fn earliest_crossing(a: f64, b: f64, tol: f64, phi: &mut dyn FnMut(f64) -> f64) -> (f64, bool) {
    let (mut lo, mut hi) = (a, b);
    let mut refined = false;
    loop {
        let t = illinois(lo, hi, tol, phi);
        // Each pass shrinks the bracket at least eightfold: this ends within ~60.
        if t - lo <= SAMPLES as f64 * tol {
            return (t, refined);
        }
        let mut previous = lo;
        let earlier = (1..SAMPLES).find_map(|j| {
            let tau = lo + (t - lo) * (j as f64 / SAMPLES as f64);
            let crossed = phi(tau) < 0.0;
            let bracket = (previous, tau);
            previous = tau;
            crossed.then_some(bracket)
        });
        match earlier {
            Some((l, h)) => {
                (lo, hi) = (l, h);
                refined = true;
            }
            None => return (t, refined),
        }
    }
}

/// Regula falsi with the Illinois modification on φ with φ(a) ≥ 0 > φ(b); returns the
/// right end of a bracket no wider than `tol`. Trial points keep `tol/2` from the ends,
/// and a bisection is forced whenever two trials fail to halve the bracket.
fn illinois(mut a: f64, mut b: f64, tol: f64, phi: &mut dyn FnMut(f64) -> f64) -> f64 {
    let mut fa = phi(a).max(0.0);
    let mut fb = phi(b);
    let mut side = 0_i8;
    let mut width_two_ago = b - a;
    for iteration in 0..200 {
        if b - a <= tol {
            break;
        }
        let force_bisection = iteration % 2 == 1 && (b - a) > 0.5 * width_two_ago;
        if iteration % 2 == 1 {
            width_two_ago = b - a;
        }
        let secant = if fa - fb > 0.0 {
            b - fb * (b - a) / (fb - fa)
        } else {
            0.5 * (a + b)
        };
        let mut m = if force_bisection || !secant.is_finite() {
            0.5 * (a + b)
        } else {
            secant
        };
        m = m.clamp(a + 0.5 * tol, b - 0.5 * tol);
        let fm = phi(m);
        if fm < 0.0 {
            b = m;
            fb = fm;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = m;
            fa = fm;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    b
}
