//! The bgc compiler: `.bg` ASTs to a flat bond graph, causality, equations, and from
//! there an interpreted program or Rust source.
//!
//! Pipeline (each stage is data, each pass a function):
//! `parse` → `frontend` (resolve, flatten, check: a [`graph::BondGraph`]) →
//! `causality::assign` → `equations::generate` (an [`ode::System`]) →
//! `interp::Program` (a `bgc_runtime::System`) or `codegen::emit` (Rust text).

pub mod causality;
pub mod codegen;
pub mod dot;
pub mod emit;
pub mod equations;
pub mod frontend;
pub mod graph;
pub mod interp;
mod memory_world;
pub mod ode;
pub mod ode_eval;
pub mod settings;
pub mod stdlib;
mod world;

pub use memory_world::MemoryWorld;
pub use world::{ImportError, World};
