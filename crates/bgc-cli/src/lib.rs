//! The bgc command-line tool as a library: worlds, rendering, output.
//!
//! This is the only crate that touches the file system, renders diagnostics, or writes
//! CSV, JSON and plots; the compiler and the runtime reach the outside through it.

pub mod args;
pub mod commands;
pub mod compiled;
pub mod error;
pub mod freq;
pub mod output;
pub mod pipeline;
pub mod plot;
pub mod progress;
pub mod render;
pub mod run;
pub mod world;
