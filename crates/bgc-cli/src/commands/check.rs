//! `bgc check FILE`: every stage up to the equations, diagnostics only.
//!
//! Besides parse, resolve, flatten and causality (LANGUAGE.md §8), check also runs
//! equation generation, so a model that checks clean also compiles. The file's
//! capsules that its model does not use (all of them, in a library without a model)
//! are flattened on their own, and each of its functions is lowered on its own, so a
//! mistake in one is found before a model uses it.

use crate::args::ModelArgs;
use crate::error::CliError;
use crate::pipeline::{self, Session};

pub fn run(args: &ModelArgs) -> Result<(), CliError> {
    let mut session = Session::open(args)?;
    pipeline::check_from(&mut session, args.model.as_deref());
    session.report()
}
