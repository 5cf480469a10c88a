//! What the caller asks of a simulation.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverKind {
    /// Dormand–Prince 5(4) with Hairer's dense output: the default for non-stiff models.
    Dopri5,
    /// L-stable Rosenbrock 2(3) of Shampine–Reichelt (ode23s), using the Jacobian.
    Rosenbrock23,
    /// Radau IIA order 5 (stiff, accurate).
    Radau5,
    /// Classical fixed-step Runge–Kutta 4 (step = `max_step`, or `interval`).
    Rk4,
    /// Start with Dopri5 and switch to a stiff method when stiffness is detected.
    Auto,
}

impl SolverKind {
    /// Parse a user's spelling (`--solver`, `experiment { solver = "…" }`).
    /// `bdf`, `stiff` and `implicit` are accepted as the stiff default.
    pub fn parse(name: &str) -> Option<SolverKind> {
        Some(match name.to_ascii_lowercase().as_str() {
            "dopri5" | "dopri" | "rk45" | "dp5" => SolverKind::Dopri5,
            "rosenbrock23" | "rosenbrock" | "ode23s" | "rodas" => SolverKind::Rosenbrock23,
            "radau5" | "radau" | "bdf" | "stiff" | "implicit" => SolverKind::Radau5,
            "rk4" | "euler4" | "fixed" => SolverKind::Rk4,
            "auto" => SolverKind::Auto,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Dopri5 => "dopri5",
            SolverKind::Rosenbrock23 => "rosenbrock23",
            SolverKind::Radau5 => "radau5",
            SolverKind::Rk4 => "rk4",
            SolverKind::Auto => "auto",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Options {
    pub t0: f64,
    pub t_end: f64,
    /// Output on the exact grid t0, t0+dt, … (via dense output); `None`: every
    /// accepted step plus event instants.
    pub interval: Option<f64>,
    pub solver: SolverKind,
    pub rtol: f64,
    pub atol: f64,
    pub max_step: Option<f64>,
    pub initial_step: Option<f64>,
    /// Hard cap on accepted + rejected steps.
    pub max_steps: u64,
    /// Wall-clock limit.
    pub timeout: Option<Duration>,
    /// Set from another thread (Ctrl-C) to stop cleanly with what was computed.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            t0: 0.0,
            t_end: 1.0,
            interval: None,
            solver: SolverKind::Dopri5,
            rtol: 1e-6,
            atol: 1e-9,
            max_step: None,
            initial_step: None,
            max_steps: 10_000_000,
            timeout: None,
            cancel: None,
        }
    }
}
