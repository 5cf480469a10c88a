//! Zero-crossing detection and location on the dense output of an accepted step.
//!
//! Each guard is sampled at [`SAMPLES`] points per step, so an excursion that leaves
//! and re-enters within one step is still seen. A sign change between two samples is
//! located by the Illinois variant of regula falsi, and the far (post-crossing) end of
//! the final bracket is returned.
//!
//! Sampling is lazy: the step's end and midpoint come first, and the other samples are
//! taken only when a searched guard might cross. That is when its sign at either point
//! is not the one it had, or when the parabola through its start, midpoint and end
//! values comes nearer to zero than the parabola varies over the step (so that a
//! crossing would need the guard to stray from that parabola by more than its whole
//! change) — unless all of it stays inside the zero band, where no sign shows. Steps
//! whose length the guards' resolution limits set are always sampled in full. When
//! the samples are skipped, the outcome is what the full scan would give had the
//! skipped samples kept the signs around them (the largest |g| seen, which sets the
//! zero band, then misses them).
//!
//! Zero band: a guard value with `|g| ≤ ZERO_BAND · max(largest |g| seen, SCALE_FLOOR)`
//! counts as zero and has no sign. Only a change between two non-zero signs is a
//! crossing, so a guard hovering at round-off (an R-S damper at rest, g ≈ ±1e-20) fires
//! nothing. A guard that is zero at a restart (a body starting at rest) takes the sign
//! it has next; leaving the band is located like a crossing (a *departure*), because
//! the relation's mode was set at the zero and may not be the one of the side the guard
//! went to: `f < 0` at f = 0 is false, and must turn true when f goes negative.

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
    /// The guards among `crossings` that left the zero band rather than crossed: the
    /// driver switches them only if their mode disagrees with the side they went to.
    pub departures: Vec<usize>,
}

/// The sign memory of every guard between steps.
pub(crate) struct GuardMonitor {
    last_sign: Vec<i8>,
    scale: Vec<f64>,
    /// Guards whose sign is tracked but whose crossings are not searched for (time
    /// events, which the driver schedules, and the guard currently sliding).
    pub excluded: Vec<bool>,
    /// Guards whose departure from the zero band is located (the model's relations;
    /// not the sliding exits, whose zero is where a slide starts).
    pub departs: Vec<bool>,
    /// The guards at the start of the step: the last restart or accepted step end.
    start: Vec<f64>,
    /// The guards at the step's midpoint (sample `MIDPOINT`) and end, taken first.
    mid: Vec<f64>,
    end: Vec<f64>,
    /// The other samples, one at a time, and the root finder's evaluations.
    samples: Vec<f64>,
}

/// The sample taken with the end before deciding whether to take the others.
const MIDPOINT: usize = SAMPLES / 2;

impl GuardMonitor {
    pub fn new(n_guards: usize) -> GuardMonitor {
        GuardMonitor {
            last_sign: vec![0; n_guards],
            scale: vec![0.0; n_guards],
            excluded: vec![false; n_guards],
            departs: vec![true; n_guards],
            start: vec![0.0; n_guards],
            mid: vec![0.0; n_guards],
            end: vec![0.0; n_guards],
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
        self.start.copy_from_slice(g);
    }

    /// The last non-zero sign guard `i` showed (0: none since the last restart).
    pub fn last_sign(&self, i: usize) -> i8 {
        self.last_sign[i]
    }

    /// Scan the step [t0, t1]; `guards(τ, g)` evaluates every guard at τ on the dense
    /// output. Returns the earliest crossing, with the guards crossing simultaneously.
    /// `thorough`: take every sample whatever the end and midpoint show.
    pub fn scan(
        &mut self,
        t0: f64,
        t1: f64,
        thorough: bool,
        guards: &mut dyn FnMut(f64, &mut [f64]),
    ) -> Option<Located> {
        let tau = |j: usize| {
            if j == SAMPLES {
                t1
            } else {
                t0 + (t1 - t0) * (j as f64 / SAMPLES as f64)
            }
        };
        guards(t1, &mut self.end);
        // With every guard excluded (time events only, not sliding) there is nothing
        // to search: the end alone carries the signs on.
        let searching = self.excluded.contains(&false);
        if searching {
            guards(tau(MIDPOINT), &mut self.mid);
        }
        if !searching || (!thorough && self.quiet()) {
            // What the full scan would conclude, from the samples taken.
            let (mid, end) = (std::mem::take(&mut self.mid), std::mem::take(&mut self.end));
            let taken: &[&Vec<f64>] = if searching { &[&mid, &end] } else { &[&end] };
            for &g in taken {
                self.observe(g);
                for (i, &gi) in g.iter().enumerate() {
                    let s = self.sign(i, gi);
                    if s != 0 {
                        self.last_sign[i] = s;
                    }
                }
            }
            self.start.copy_from_slice(&end);
            (self.mid, self.end) = (mid, end);
            return None;
        }
        let mut sample = std::mem::take(&mut self.samples);
        let (mid, end) = (std::mem::take(&mut self.mid), std::mem::take(&mut self.end));
        let mut result = None;
        let mut previous = t0;
        for j in 1..=SAMPLES {
            let tau = tau(j);
            let g: &[f64] = match j {
                MIDPOINT => &mid,
                SAMPLES => &end,
                _ => {
                    guards(tau, &mut sample);
                    &sample
                }
            };
            self.observe(g);
            let mut candidates = Vec::new();
            for (i, &gi) in g.iter().enumerate() {
                let s = self.sign(i, gi);
                if s == 0 {
                    continue;
                }
                if !self.excluded[i] && self.last_sign[i] != 0 && s != self.last_sign[i] {
                    candidates.push((i, self.last_sign[i]));
                } else if !self.excluded[i] && self.last_sign[i] == 0 && self.departs[i] {
                    // From the zero band to sign s: located as a crossing from -s.
                    candidates.push((i, -s));
                } else {
                    self.last_sign[i] = s;
                }
            }
            if !candidates.is_empty() {
                result = Some(self.locate(previous, tau, &candidates, guards, &mut sample));
                break;
            }
            previous = tau;
        }
        if result.is_none() {
            self.start.copy_from_slice(&end);
        }
        (self.samples, self.mid, self.end) = (sample, mid, end);
        result
    }

    /// True when no searched guard can cross in the step by the midpoint test (module
    /// docs). A guard passes when the parabola through its start, midpoint and end
    /// values either keeps inside the zero band by its variation (it shows no sign,
    /// as a damper at rest), or keeps the guard's last sign and farther from zero than
    /// it varies. Bands are taken at their narrowest for the first test and at their
    /// widest, with these samples' values in the scale, for the second.
    fn quiet(&self) -> bool {
        (0..self.last_sign.len()).all(|i| {
            if self.excluded[i] {
                return true;
            }
            let (g0, gm, g1) = (self.start[i], self.mid[i], self.end[i]);
            // q(θ) = g0 + bθ + cθ² through (0, g0), (½, gm), (1, g1); |b| + |c| bounds
            // its change over the step.
            let c = 2.0 * (g1 - 2.0 * gm + g0);
            let b = g1 - g0 - c;
            let variation = b.abs() + c.abs();
            let narrow = ZERO_BAND * self.scale[i].max(SCALE_FLOOR);
            // NaN compares false, so a NaN guard is never quiet.
            if g0.abs() + 2.0 * variation <= narrow {
                return true;
            }
            let last = self.last_sign[i];
            let s = f64::from(last);
            let wide = ZERO_BAND * self.scale[i].max(gm.abs()).max(g1.abs()).max(SCALE_FLOOR);
            if last == 0 || !(s * gm > wide && s * g1 > wide) {
                return false;
            }
            // s·q stays above its smallest value on [0, 1]: at an end or the vertex.
            let (v0, v1, b, c) = (s * g0, s * g1, s * b, s * c);
            let mut lowest = v0.min(v1);
            if c > 0.0 && b < 0.0 && -b < 2.0 * c {
                lowest = lowest.min(v0 - b * b / (4.0 * c));
            }
            lowest - wide > variation
        })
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
        let departures = group
            .iter()
            .filter(|l| self.last_sign[l.0] == 0)
            .map(|l| l.0)
            .collect();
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
            departures,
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
