//! The numerical core of `bgc freq`: linearize `dx/dt = f(x, u)`, `y = g(x, u)` at a
//! point exactly (A from the symbolic Jacobian, B, C, D by dual numbers: see
//! [`exact`]), then evaluate `H(jw) = C (jwI − A)⁻¹ B + D` on a log grid, and
//! describe the poles (eigenvalues of A).

mod dual;
pub mod exact;

pub use exact::{Operating, linearize_exact};

use nalgebra::{Complex, DMatrix, DVector};

/// `dx/dt = A x + B u`, `y = C x + D u` (single input, single output).
#[derive(Clone, Debug)]
pub struct Linear {
    pub a: DMatrix<f64>,
    pub b: DVector<f64>,
    pub c: DVector<f64>,
    pub d: f64,
}

/// One point of the frequency response.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Response {
    pub w: f64,
    pub magnitude: f64,
    /// Unwrapped along the grid, in degrees.
    pub phase_deg: f64,
}

/// A pole with its natural frequency |λ| and damping ratio −Re λ / |λ|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pole {
    pub value: Complex<f64>,
    pub natural_frequency: f64,
    pub damping: f64,
}

/// `n` frequencies from `w0` to `w1`, evenly spaced in log w (`n = 1`: just `w0`).
pub fn log_grid(w0: f64, w1: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![w0];
    }
    // In decades, so a grid over whole decades hits 10, 100, … exactly (10^k is exact
    // in powf; exp(k ln 10) is not: 9.999999999999998).
    let (l0, l1) = (w0.log10(), w1.log10());
    let mut grid: Vec<f64> = (0..n)
        .map(|i| 10f64.powf(l0 + (l1 - l0) * i as f64 / (n - 1) as f64))
        .collect();
    // The ends exactly as asked, not as exp(ln(w)) rounds them.
    grid[0] = w0;
    grid[n - 1] = w1;
    grid
}

impl Linear {
    /// `H(jw)`; `None` when `jwI − A` is singular (a pole on the imaginary axis at w).
    pub fn transfer(&self, w: f64) -> Option<Complex<f64>> {
        let n = self.b.len();
        let jw = Complex::new(0.0, w);
        let m = DMatrix::from_fn(n, n, |i, j| {
            let diagonal = if i == j { jw } else { Complex::new(0.0, 0.0) };
            diagonal - Complex::new(self.a[(i, j)], 0.0)
        });
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let x = if n == 0 { b.clone() } else { m.lu().solve(&b)? };
        let cx: Complex<f64> = self.c.iter().zip(x.iter()).map(|(&ci, &xi)| xi * ci).sum();
        Some(cx + self.d)
    }

    /// Magnitude and unwrapped phase over `grid`, skipping frequencies at a pole.
    pub fn response(&self, grid: &[f64]) -> Vec<Response> {
        let mut out: Vec<Response> = Vec::with_capacity(grid.len());
        for &w in grid {
            let Some(h) = self.transfer(w) else { continue };
            let mut phase = h.arg().to_degrees();
            if let Some(prev) = out.last() {
                // Keep the phase continuous: pick the branch nearest the previous point.
                phase += 360.0 * ((prev.phase_deg - phase) / 360.0).round();
            }
            out.push(Response {
                w,
                magnitude: h.norm(),
                phase_deg: phase,
            });
        }
        out
    }

    pub fn poles(&self) -> Vec<Pole> {
        if self.a.is_empty() {
            return Vec::new();
        }
        let mut poles: Vec<Pole> = self
            .a
            .complex_eigenvalues()
            .iter()
            .map(|&value| {
                let wn = value.norm();
                Pole {
                    value,
                    natural_frequency: wn,
                    damping: if wn > 0.0 { -value.re / wn } else { 1.0 },
                }
            })
            .collect();
        poles.sort_by(|p, q| {
            p.natural_frequency
                .total_cmp(&q.natural_frequency)
                .then(p.value.im.total_cmp(&q.value.im))
        });
        poles
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bgc_compiler::ode::{
        BinOp, Experiment, JacEntry, Node, NodeId, Output, Param, State, StateKind, System, UnOp,
    };

    /// m ẍ + c ẋ + k x = u with states (p, q) = (m v, x): the bond-graph form of a
    /// driven mass-spring-damper (m = 2, c = 0.8, k = 50), outputs y0 = k x + 0.5 u (a
    /// direct feed-through, to check D) and y1 = x. `with_jacobian` adds the symbolic
    /// Jacobian the compiler would emit, so A comes from it instead of dual numbers.
    fn oscillator(with_jacobian: bool) -> System {
        let n = NodeId;
        let nodes = vec![
            Node::Const(2.0),                       // 0: m
            Node::Const(0.8),                       // 1: c
            Node::Const(50.0),                      // 2: k
            Node::Const(0.0),                       // 3: u
            Node::Param(0),                         // 4
            Node::Param(1),                         // 5
            Node::Param(2),                         // 6
            Node::Param(3),                         // 7
            Node::State(0),                         // 8: p
            Node::State(1),                         // 9: x
            Node::Binary(BinOp::Div, n(8), n(4)),   // 10: v = p/m
            Node::Binary(BinOp::Mul, n(5), n(10)),  // 11: c v
            Node::Binary(BinOp::Mul, n(6), n(9)),   // 12: k x
            Node::Binary(BinOp::Sub, n(7), n(11)),  // 13: u − c v
            Node::Binary(BinOp::Sub, n(13), n(12)), // 14: ṗ
            Node::Const(0.5),                       // 15
            Node::Binary(BinOp::Mul, n(15), n(7)),  // 16: 0.5 u
            Node::Binary(BinOp::Add, n(12), n(16)), // 17: y0
            Node::Binary(BinOp::Div, n(5), n(4)),   // 18: c/m
            Node::Unary(UnOp::Neg, n(18)),          // 19: ∂ṗ/∂p
            Node::Unary(UnOp::Neg, n(6)),           // 20: ∂ṗ/∂x
            Node::Binary(BinOp::Div, n(15), n(15)), // 21: 1
            Node::Binary(BinOp::Div, n(21), n(4)),  // 22: ∂ẋ/∂p = 1/m
        ];
        let param = |name: &str, value: u32| Param {
            name: name.into(),
            value: n(value),
            overridable: true,
        };
        let state = |name: &str| State {
            name: name.into(),
            element: name.into(),
            kind: StateKind::Momentum,
            init: n(3),
        };
        let entry = |row, col, value| JacEntry {
            row,
            col,
            value: n(value),
        };
        System {
            name: "Oscillator".into(),
            nodes,
            params: vec![param("m", 0), param("c", 1), param("k", 2), param("u", 3)],
            states: vec![state("p"), state("x")],
            vars: vec![],
            steps: vec![],
            derivatives: vec![n(14), n(10)],
            outputs: vec![
                Output {
                    name: "y0".into(),
                    value: n(17),
                },
                Output {
                    name: "y1".into(),
                    value: n(9),
                },
            ],
            relations: vec![],
            helds: vec![],
            jacobian: with_jacobian
                .then(|| vec![entry(0, 0, 19), entry(0, 1, 20), entry(1, 0, 22)]),
            experiment: Experiment::default(),
        }
    }

    fn oscillator_linear(output: usize, with_jacobian: bool) -> Linear {
        let system = oscillator(with_jacobian);
        linearize_exact(&Operating {
            system: &system,
            overrides: &[],
            input: "u",
            output,
            t: 0.0,
            x: Some(&[0.3, -0.1]),
        })
        .unwrap()
    }

    #[test]
    fn linearization_is_exact_with_and_without_the_symbolic_jacobian() {
        for with_jacobian in [true, false] {
            let lin = oscillator_linear(0, with_jacobian);
            // A = [[-c/m, -k], [1/m, 0]], B = [1, 0], C = [0, k], D = 0.5: exactly,
            // every entry being one or two correctly rounded operations.
            let expected = [[-0.4, -50.0], [0.5, 0.0]];
            for (i, row) in expected.iter().enumerate() {
                for (j, &v) in row.iter().enumerate() {
                    assert_eq!(lin.a[(i, j)], v, "A[{i}][{j}], jacobian {with_jacobian}");
                }
            }
            assert_eq!((lin.b[0], lin.b[1]), (1.0, 0.0));
            assert_eq!((lin.c[0], lin.c[1]), (0.0, 50.0));
            assert_eq!(lin.d, 0.5);
        }
    }

    #[test]
    fn overridden_parameters_are_constants_of_the_linearization() {
        // With u as the input and the override list setting k, D is still 0.5 and the
        // C row still k: an overridden parameter is a constant, not the input.
        let system = oscillator(true);
        let lin = linearize_exact(&Operating {
            system: &system,
            overrides: &[("k".into(), 8.0)],
            input: "u",
            output: 0,
            t: 0.0,
            x: None,
        })
        .unwrap();
        assert_eq!((lin.c[1], lin.d, lin.a[(0, 1)]), (8.0, 0.5, -8.0));
        let unknown = Operating {
            system: &system,
            overrides: &[],
            input: "nope",
            output: 0,
            t: 0.0,
            x: None,
        };
        assert!(linearize_exact(&unknown).is_err());
    }

    #[test]
    fn response_is_the_closed_form_transfer_function() {
        // X(s)/U(s) = 1 / (m s² + c s + k).
        let lin = oscillator_linear(1, true);
        for r in lin.response(&log_grid(0.1, 100.0, 31)) {
            let den = Complex::new(50.0 - 2.0 * r.w * r.w, 0.8 * r.w);
            let exact = Complex::new(1.0, 0.0) / den;
            assert!(
                (r.magnitude - exact.norm()).abs() < 1e-12 * exact.norm(),
                "w = {}",
                r.w
            );
            let phase = exact.arg().to_degrees();
            assert!(
                (r.phase_deg - phase).abs() < 1e-9,
                "w = {}: {} vs {phase}",
                r.w,
                r.phase_deg
            );
        }
        assert!((lin.transfer(1e-9).unwrap().norm() - 1.0 / 50.0).abs() < 1e-15);
    }

    #[test]
    fn poles_give_natural_frequency_and_damping() {
        // wn = sqrt(k/m) = 5, zeta = c / (2 sqrt(k m)) = 0.8 / 20 = 0.04.
        let poles = oscillator_linear(1, true).poles();
        assert_eq!(poles.len(), 2);
        for pole in poles {
            assert!((pole.natural_frequency - 5.0).abs() < 1e-12);
            assert!((pole.damping - 0.04).abs() < 1e-12);
        }
    }

    #[test]
    fn log_grid_spans_the_decades() {
        // Whole decades come out exact, as a user comparing `w` columns expects.
        assert_eq!(log_grid(1.0, 1000.0, 4), [1.0, 10.0, 100.0, 1000.0]);
        assert_eq!(log_grid(0.1, 1000.0, 5), [0.1, 1.0, 10.0, 100.0, 1000.0]);
        // Between decades: evenly spaced in log w, sqrt(10) between 1 and 10.
        let grid = log_grid(1.0, 10.0, 3);
        assert!((grid[1] - 10f64.sqrt()).abs() < 1e-15 * grid[1]);
    }
}
