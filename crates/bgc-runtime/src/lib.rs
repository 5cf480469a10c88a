//! bgc's runtime: ODE solvers (Dormand–Prince 5(4), Rosenbrock 2(3), Radau IIA 5, RK4)
//! with located zero-crossing events and sliding modes, producing a [`Trace`].
//!
//! Generated Rust depends on this crate alone. Nothing here knows of bond graphs,
//! names or source spans: errors name states and guards by index.

mod chatter;
mod csv;
mod error;
mod events;
mod field;
mod options;
mod output;
mod simulate;
mod sliding;
mod solver;
mod system;
mod trace;

pub use csv::write_csv;
pub use error::SimError;
pub use events::{SCALE_FLOOR, ZERO_BAND};
pub use options::{Options, SolverKind};
pub use simulate::simulate;
pub use system::{Crossing, System};
pub use trace::{EventRecord, Stats, Trace};
