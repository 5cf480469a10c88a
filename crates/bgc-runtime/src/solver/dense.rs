//! Dense output: the continuous solution over the last accepted step [t0, t0 + h].

/// The interpolant of one step, in the form its method provides.
#[derive(Clone, Debug)]
pub(crate) enum Dense {
    /// Hairer's DOPRI5 `contd5`: `r1 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ) r5)))`.
    Dopri { coeffs: [Vec<f64>; 5] },
    /// Cubic Hermite through (x0, f0) and (x1, f1).
    Hermite {
        x0: Vec<f64>,
        x1: Vec<f64>,
        f0: Vec<f64>,
        f1: Vec<f64>,
    },
    /// Shampine–Reichelt ode23s: `x0 + h(θ(1−θ)/(1−2d) k1 + θ(θ−2d)/(1−2d) k2)`.
    Rosenbrock {
        x0: Vec<f64>,
        k1: Vec<f64>,
        k2: Vec<f64>,
        d: f64,
    },
    /// Radau IIA collocation polynomial through (0, 0), (c_i, Z_i) added to x0.
    Collocation {
        x0: Vec<f64>,
        z: [Vec<f64>; 3],
        c: [f64; 3],
    },
}

/// A step's interpolant with the interval it covers.
#[derive(Clone, Debug)]
pub(crate) struct StepDense {
    pub t0: f64,
    pub h: f64,
    pub dense: Dense,
}

impl StepDense {
    /// The solution at time `t` (meant for t in [t0, t0 + h]).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let h = self.h;
        let theta = if h == 0.0 { 1.0 } else { (t - self.t0) / h };
        let theta1 = 1.0 - theta;
        // Every vector is resliced to `out`'s length first, so the loops carry no
        // bounds checks (this runs at every guard sample and output row).
        let n = out.len();
        match &self.dense {
            Dense::Dopri {
                coeffs: [r1, r2, r3, r4, r5],
            } => {
                let (r1, r2, r3, r4, r5) = (&r1[..n], &r2[..n], &r3[..n], &r4[..n], &r5[..n]);
                for i in 0..n {
                    out[i] = r1[i]
                        + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
                }
            }
            Dense::Hermite { x0, x1, f0, f1 } => {
                let h00 = (1.0 + 2.0 * theta) * theta1 * theta1;
                let h10 = theta * theta1 * theta1;
                let h01 = theta * theta * (3.0 - 2.0 * theta);
                let h11 = -theta * theta * theta1;
                for i in 0..out.len() {
                    out[i] = h00 * x0[i] + h * h10 * f0[i] + h01 * x1[i] + h * h11 * f1[i];
                }
            }
            Dense::Rosenbrock { x0, k1, k2, d } => {
                let w1 = theta * theta1 / (1.0 - 2.0 * d);
                let w2 = theta * (theta - 2.0 * d) / (1.0 - 2.0 * d);
                for i in 0..out.len() {
                    out[i] = x0[i] + h * (w1 * k1[i] + w2 * k2[i]);
                }
            }
            Dense::Collocation { x0, z, c } => {
                // Lagrange basis on the nodes 0, c1, c2, c3; the node 0 carries value 0.
                let weight = |k: usize| {
                    let mut w = theta / c[k];
                    for (m, cm) in c.iter().enumerate() {
                        if m != k {
                            w *= (theta - cm) / (c[k] - cm);
                        }
                    }
                    w
                };
                let w = [weight(0), weight(1), weight(2)];
                for i in 0..out.len() {
                    out[i] = x0[i] + w[0] * z[0][i] + w[1] * z[1][i] + w[2] * z[2][i];
                }
            }
        }
    }
}
