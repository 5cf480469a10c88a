//! Causality assignment (SCAP) on the flat bond graph, and causal-conflict diagnostics.

mod assignment;

pub use assignment::{Assignment, Side};
