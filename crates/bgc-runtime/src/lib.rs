//! bgc's runtime: ODE solvers (Dormand–Prince 5(4), Rosenbrock 2(3), Radau IIA 5, RK4)
//! with located zero-crossing events and sliding modes, producing a [`Trace`].
//!
//! Generated Rust depends on this crate alone. Nothing here knows of bond graphs,
//! names or source spans: errors name states and guards by index.
//!
//! # Behaviour in brief
//! - Methods: `Dopri5` (Hairer's DOPRI5: FSAL, PI control, `contd5` dense output),
//!   `Rosenbrock23` (ode23s, Jacobian from the system or forward differences),
//!   `Radau5` (Radau IIA order 5, simplified Newton on the real 3n×3n system, Hairer's
//!   error estimate, collocation dense output), `Rk4` (fixed step = `max_step`, else
//!   `interval`, else span/1000; cubic Hermite dense output), and `Auto`: Dopri5 until
//!   Hairer's stiffness test fires (h·|λ| ≥ 3.25 on 15 steps) or more than half of at
//!   least 100 attempts are rejected, then Radau5 for the rest of the run. A `Dopri5`
//!   run runs the same test and reports when it fired ([`Stats::stiff_at`]).
//! - Events: every guard is sampled at 8 points per accepted step on the dense output,
//!   lazily: the step's end and midpoint first, the other six only when a guard's
//!   signs there, or the parabola through its start, midpoint and end values, say it
//!   may cross (or the guards' resolution limits set the step; see `events.rs`);
//!   a sign change is located by Illinois regula falsi to 1e-12·max(1, |t|) and the
//!   post-crossing end is handed to [`System::apply_event`]. The stretch before a
//!   located crossing is sampled again (8 points), and an earlier sign change found
//!   there is located instead, until none is seen: a guard oscillating faster than the
//!   step gives its first crossing, not an arbitrary one. Guards crossing within that
//!   width are passed together. A guard value with
//!   `|g| ≤ ZERO_BAND · max(largest |g| seen, SCALE_FLOOR)` has no sign, so round-off
//!   hovering fires nothing and a guard that is zero at a restart takes its next sign.
//! - Time events land exactly (steps are clamped to them, whatever `max_step`).
//! - Chattering: 50 events of one guard within 1e-6·(t_end − t0), or events of one
//!   guard accumulating at a finite time (at least 10 in a row, each interval at most
//!   0.9 of the one before, the predicted time left under 1% of the time they took),
//!   switch to Filippov sliding when both sides' fields point at the surface, and end
//!   the run with [`SimError::Chattering`] or [`SimError::Accumulation`] otherwise.
//!   Sliding ends when α leaves [0, 1].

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
