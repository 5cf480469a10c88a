//! bgc's runtime: ODE solvers (Dormand–Prince 5(4), Rosenbrock, RK4, …) with located
//! zero-crossing events and sliding modes, producing a [`Trace`].
//!
//! Generated Rust depends on this crate alone. Nothing here knows of bond graphs,
//! names or source spans: errors name states and guards by index.

mod system;

pub use system::{Crossing, System};
