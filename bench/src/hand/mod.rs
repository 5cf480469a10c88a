//! Hand-written right-hand sides of the benchmarked models: the physical limit the
//! interpreter and the generated code are measured against.
//!
//! Each model's equations were derived by hand from its bond graph (the `.bg` file's
//! drawing), not copied from the compiler's output; only the state, root and output
//! orders follow the compiler's so that the three backends can be compared entry by
//! entry. Each is a full `bgc_runtime::System` (roots, time events, modes, outputs),
//! so whole simulations run through the same `bgc_runtime::simulate`.

mod bicycle;
mod chain;
mod hydraulic;
mod quarter_car;

pub use bicycle::Bicycle;
pub use chain::Chain;
pub use hydraulic::HydraulicChambers;
pub use quarter_car::QuarterCar;

use std::f64::consts::PI;

/// The comparison of a relation `g op 0`, as `bgc_compiler::ode::CmpOp`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>=`
    Ge,
}

impl Op {
    /// The relation's truth for the guard value `g`.
    pub fn holds(self, g: f64) -> bool {
        match self {
            Op::Lt => g < 0.0,
            Op::Le => g <= 0.0,
            Op::Ge => g >= 0.0,
        }
    }

    /// The relation's truth just after its guard crossed zero.
    pub fn after_crossing(self, rising: bool) -> bool {
        match self {
            Op::Lt | Op::Le => !rising,
            Op::Ge => rising,
        }
    }
}

/// Vertical road velocity of a half-sine bump of height `h` and length `l` crossed at
/// speed `v` from `t0` (the derivative of h·sin(π v (t − t0)/l)), given whether the
/// wheel is on it (`t ≥ t0` and `t ≤ t0 + l/v`, as switched by events).
pub fn bump_velocity(on_bump: bool, t: f64, h: f64, l: f64, v: f64, t0: f64) -> f64 {
    if on_bump {
        PI * h * v / l * (PI * v / l * (t - t0)).cos()
    } else {
        0.0
    }
}
