//! models/bicycle.bg by hand: a planar body (heave and pitch) on two wheels, each with
//! a tyre spring and a Rakheja–Sankar strut (damping `c_max` when travel·rate < 0,
//! else `c_min`), the road bump reaching the front wheel at d₁/v, the rear (a + b)/v
//! later.

use bgc_runtime::{Crossing, System};

use super::{Op, bump_velocity};

/// Relations in the compiler's order: front on bump (start, end), front R-S switch,
/// rear on bump (start, end), rear R-S switch.
const OPS: [Op; 6] = [Op::Ge, Op::Le, Op::Lt, Op::Ge, Op::Le, Op::Lt];

/// One corner's values at a state.
#[derive(Clone, Copy, Debug)]
struct Corner {
    /// Road minus wheel velocity (the tyre's compression rate).
    tyre_rate: f64,
    tyre_force: f64,
    /// Wheel minus body-point velocity (the strut's compression rate).
    rate: f64,
    damping: f64,
    damper_force: f64,
    strut_force: f64,
}

/// States `[body.p, heave.q, pitch.p, pitch.q, tyre_front.q, wheel_front.p,
/// strut_front.q, tyre_rear.q, wheel_rear.p, strut_rear.q]`; outputs as in the model.
#[derive(Clone, Debug)]
pub struct Bicycle {
    a: f64,
    b: f64,
    m_c: f64,
    j_c: f64,
    m_w: f64,
    k_f: f64,
    k_r: f64,
    c_f: f64,
    c_r: f64,
    beta: f64,
    k_w: f64,
    v: f64,
    h: f64,
    l: f64,
    t_front: f64,
    t_rear: f64,
    modes: [bool; 6],
}

impl Default for Bicycle {
    fn default() -> Bicycle {
        Bicycle::new()
    }
}

impl Bicycle {
    /// The model's default parameters (Table 4.1/4.3 of the thesis, as in the file).
    pub fn new() -> Bicycle {
        let (a, b, m_c, k_f, k_r, zeta, v, d1) = (1.0, 1.0, 200.0, 2e4, 2e4, 1.2, 1.0, 5.0);
        Bicycle {
            a,
            b,
            m_c,
            j_c: 20.0,
            m_w: 20.0,
            k_f,
            k_r,
            // Each strut carries its axle's share of the body mass.
            c_f: 2.0 * zeta * f64::sqrt(k_f * m_c * b / (a + b)),
            c_r: 2.0 * zeta * f64::sqrt(k_r * m_c * a / (a + b)),
            beta: 0.002,
            k_w: 2e5,
            v,
            h: 0.1,
            l: 0.3,
            t_front: d1 / v,
            t_rear: (d1 + a + b) / v,
            modes: [false; 6],
        }
    }

    /// Body velocity, pitch rate, and both corners.
    fn corners(&self, t: f64, x: &[f64]) -> (f64, f64, Corner, Corner) {
        let v_body = x[0] / self.m_c;
        let omega = x[2] / self.j_c;
        // Small angles: the front point moves at ż + aθ̇, the rear at ż − bθ̇.
        let front = self.corner(
            (self.modes[0] && self.modes[1], self.modes[2]),
            t,
            self.t_front,
            [x[4], x[5], x[6]],
            v_body + self.a * omega,
            (self.k_f, self.c_f),
        );
        let rear = self.corner(
            (self.modes[3] && self.modes[4], self.modes[5]),
            t,
            self.t_rear,
            [x[7], x[8], x[9]],
            v_body - self.b * omega,
            (self.k_r, self.c_r),
        );
        (v_body, omega, front, rear)
    }

    /// `(on_bump, high_damping)` modes, the corner's `[tyre q, wheel p, strut q]`, the
    /// velocity of its body point and its strut's `(k, c_max)`.
    fn corner(
        &self,
        (on_bump, high): (bool, bool),
        t: f64,
        t0: f64,
        [tyre_q, wheel_p, strut_q]: [f64; 3],
        v_point: f64,
        (k, c_max): (f64, f64),
    ) -> Corner {
        let v_wheel = wheel_p / self.m_w;
        let road = bump_velocity(on_bump, t, self.h, self.l, self.v, t0);
        let rate = v_wheel - v_point;
        let damping = if high { c_max } else { self.beta * c_max };
        let damper_force = damping * rate;
        Corner {
            tyre_rate: road - v_wheel,
            tyre_force: self.k_w * tyre_q,
            rate,
            damping,
            damper_force,
            strut_force: k * strut_q + damper_force,
        }
    }

    fn guards(&self, t: f64, x: &[f64]) -> [f64; 6] {
        let (_, _, front, rear) = self.corners(t, x);
        [
            t - self.t_front,
            t - (self.t_front + self.l / self.v),
            x[6] * front.rate,
            t - self.t_rear,
            t - (self.t_rear + self.l / self.v),
            x[9] * rear.rate,
        ]
    }
}

impl System for Bicycle {
    fn n_states(&self) -> usize {
        10
    }

    fn n_roots(&self) -> usize {
        6
    }

    fn n_outputs(&self) -> usize {
        10
    }

    fn initial_state(&mut self, _t0: f64, x: &mut [f64]) {
        x.fill(0.0);
    }

    fn init_modes(&mut self, t: f64, x: &[f64]) {
        let g = self.guards(t, x);
        for i in 0..6 {
            self.modes[i] = OPS[i].holds(g[i]);
        }
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let (v_body, omega, front, rear) = self.corners(t, x);
        dx[0] = front.strut_force + rear.strut_force;
        dx[1] = v_body;
        dx[2] = self.a * front.strut_force - self.b * rear.strut_force;
        dx[3] = omega;
        dx[4] = front.tyre_rate;
        dx[5] = front.tyre_force - front.strut_force;
        dx[6] = front.rate;
        dx[7] = rear.tyre_rate;
        dx[8] = rear.tyre_force - rear.strut_force;
        dx[9] = rear.rate;
    }

    fn roots(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        g.copy_from_slice(&self.guards(t, x));
    }

    fn time_events(&mut self, t0: f64, t_end: f64, out: &mut Vec<(f64, usize)>) {
        let times = [
            (self.t_front, 0),
            (self.t_front + self.l / self.v, 1),
            (self.t_rear, 3),
            (self.t_rear + self.l / self.v, 4),
        ];
        out.extend(times.into_iter().filter(|(t, _)| (t0..=t_end).contains(t)));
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

    fn outputs(&mut self, t: f64, x: &[f64], y: &mut [f64]) {
        let (v_body, _, front, rear) = self.corners(t, x);
        y.copy_from_slice(&[
            x[1],
            x[3],
            v_body,
            (front.strut_force + rear.strut_force) / self.m_c,
            x[6],
            x[9],
            front.damper_force,
            rear.damper_force,
            front.damping,
            rear.damping,
        ]);
    }
}
