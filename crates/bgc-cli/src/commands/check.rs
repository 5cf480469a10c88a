//! `bgc check FILE`: every stage up to the equations, diagnostics only.
//!
//! Besides parse, resolve, flatten and causality (LANGUAGE.md §8), check also runs
//! equation generation, so a model that checks clean also compiles.

use crate::args::ModelArgs;
use crate::error::CliError;
use crate::pipeline;

pub fn run(args: &ModelArgs) -> Result<(), CliError> {
    pipeline::build(args).map(|_| ())
}
