//! The bgc command-line tool as a library: worlds, rendering, output.
//!
//! This is the only crate that touches the file system, renders diagnostics, or writes
//! CSV, JSON and plots; the compiler and the runtime reach the outside through it.

/// `eprintln!` that ignores a failed write. `eprintln!` panics when stderr is closed
/// (`bgc check m.bg 2>&1 | head -1`), which would turn a finished command's exit code
/// into 101; a message nobody can read is better dropped.
#[macro_export]
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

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
