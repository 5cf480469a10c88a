//! models/quarter_car.bg by hand: a body mass on a spring–damper strut over a wheel
//! mass on a tyre spring, the road a velocity source through a half-sine bump.

use bgc_runtime::{Crossing, System};

use super::{Op, bump_velocity};

/// Relations: the wheel is past the bump's start, and before its end (time events).
const OPS: [Op; 2] = [Op::Ge, Op::Le];

/// States `[tyre.q, wheel.p, spring.q, body.p]`; outputs `v_body, v_wheel, travel,
/// tyre_deflection, a_body, strut_force`.
#[derive(Clone, Debug)]
pub struct QuarterCar {
    ms: f64,
    mu: f64,
    ks: f64,
    kt: f64,
    cs: f64,
    h: f64,
    l: f64,
    v: f64,
    t0: f64,
    modes: [bool; 2],
}

impl Default for QuarterCar {
    fn default() -> QuarterCar {
        QuarterCar::new()
    }
}

impl QuarterCar {
    /// The model's default parameters.
    pub fn new() -> QuarterCar {
        let (ms, ks, zeta) = (100.0, 2e4, 1.2);
        QuarterCar {
            ms,
            mu: 20.0,
            ks,
            kt: 2e5,
            cs: 2.0 * zeta * f64::sqrt(ks * ms),
            h: 0.1,
            l: 0.3,
            v: 1.0,
            t0: 1.0,
            modes: [false; 2],
        }
    }

    fn guards(&self, t: f64) -> [f64; 2] {
        [t - self.t0, t - (self.t0 + self.l / self.v)]
    }

    /// Wheel velocity, body velocity, strut relative velocity and strut force.
    fn flows(&self, x: &[f64]) -> (f64, f64, f64, f64) {
        let v_wheel = x[1] / self.mu;
        let v_body = x[3] / self.ms;
        // The strut's 0-junction passes the wheel-minus-body velocity to its 1-junction,
        // where spring and damper forces add.
        let rel = v_wheel - v_body;
        let force = self.ks * x[2] + self.cs * rel;
        (v_wheel, v_body, rel, force)
    }
}

impl System for QuarterCar {
    fn n_states(&self) -> usize {
        4
    }

    fn n_roots(&self) -> usize {
        2
    }

    fn n_outputs(&self) -> usize {
        6
    }

    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        x.fill(0.0);
    }

    fn init_modes(&mut self, t: f64, _x: &[f64]) {
        let g = self.guards(t);
        for i in 0..2 {
            self.modes[i] = OPS[i].holds(g[i]);
        }
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let road = bump_velocity(
            self.modes[0] && self.modes[1],
            t,
            self.h,
            self.l,
            self.v,
            self.t0,
        );
        let (v_wheel, _, rel, force) = self.flows(x);
        dx[0] = road - v_wheel;
        dx[1] = self.kt * x[0] - force;
        dx[2] = rel;
        dx[3] = force;
    }

    fn roots(&mut self, t: f64, _x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&self.guards(t));
    }

    fn time_events(&mut self, t0: f64, t_end: f64, out: &mut Vec<(f64, usize)>) {
        let times = [self.t0, self.t0 + self.l / self.v];
        out.extend(
            (times.into_iter().enumerate())
                .filter(|(_, t)| (t0..=t_end).contains(t))
                .map(|(i, t)| (t, i)),
        );
    }

    fn apply_event(&mut self, _t: f64, _x: &mut [f64], crossings: &[Crossing]) -> bool {
        for c in crossings {
            self.modes[c.root] = OPS[c.root].after_crossing(c.rising);
        }
        true
    }

    fn mode(&self, root: usize) -> bool {
        self.modes[root]
    }

    fn set_mode(&mut self, root: usize, value: bool) {
        self.modes[root] = value;
    }

    fn outputs(&mut self, _t: f64, x: &[f64], y: &mut [f64]) {
        let (v_wheel, v_body, _, force) = self.flows(x);
        y.copy_from_slice(&[v_body, v_wheel, x[2], x[0], force / self.ms, force]);
    }
}
