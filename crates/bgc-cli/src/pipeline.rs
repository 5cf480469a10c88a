//! The compiler stages chained for the commands: load → lower → assign → generate.
//! Diagnostics are collected as they come and printed once, with a summary line.

use std::borrow::Cow;

use bgc_compiler::causality::{self, Assignment};
use bgc_compiler::graph::{BondGraph, BondId};
use bgc_compiler::{equations, frontend, ode};
use bgc_parser::{Diagnostic, FileId, has_errors};

use crate::args::ModelArgs;
use crate::error::CliError;
use crate::render;
use crate::world::{DiskWorld, MainFileError, bgc_path_dirs};

/// One model file being compiled, and everything said about it so far.
#[derive(Debug)]
pub struct Session {
    pub world: DiskWorld,
    pub main: FileId,
    /// The file as the user named it, for the summary line.
    pub file: String,
    pub diags: Vec<Diagnostic>,
}

/// The result of causality assignment, with the conflicting bonds for the dot view.
#[derive(Debug)]
pub struct Causal {
    pub assignment: Option<Assignment>,
    pub conflicts: Vec<BondId>,
}

impl Session {
    /// Load the main file; import folders are `--lib`s then `BGC_PATH`.
    pub fn open(args: &ModelArgs) -> Result<Session, CliError> {
        for lib in &args.libs {
            check_folder("--lib", lib)?;
        }
        if let Some(stdlib) = &args.stdlib {
            check_folder("--stdlib", stdlib)?;
        }
        let mut libs = args.libs.clone();
        libs.extend(bgc_path_dirs(std::env::var("BGC_PATH").ok().as_deref()));
        let mut world = DiskWorld::new(libs, args.stdlib.clone());
        let main = world.load_main(&args.file).map_err(|err| match err {
            MainFileError::NotFound { .. } => CliError::usage(err.to_string()),
            MainFileError::Unreadable { .. } => CliError::model(err.to_string()),
        })?;
        Ok(Session {
            world,
            main,
            file: args.file.display().to_string(),
            diags: Vec::new(),
        })
    }

    /// Parse, resolve and flatten: the flat graph, unless there were errors.
    pub fn lower(&mut self, model: Option<&str>) -> Option<BondGraph> {
        let (graph, diags) = frontend::lower(&mut self.world, self.main, model);
        self.keep(graph, diags)
    }

    pub fn assign(&mut self, graph: &BondGraph) -> Causal {
        let outcome = causality::assign_with_report(graph);
        self.diags.extend(outcome.diagnostics);
        let assignment = outcome.assignment.filter(|_| !has_errors(&self.diags));
        Causal {
            assignment,
            conflicts: outcome.report.conflicts,
        }
    }

    pub fn generate(&mut self, graph: &BondGraph, assignment: &Assignment) -> Option<ode::System> {
        let (system, diags) = equations::generate(graph, assignment);
        self.keep(system, diags)
    }

    fn keep<T>(&mut self, value: Option<T>, diags: Vec<Diagnostic>) -> Option<T> {
        self.diags.extend(diags);
        value.filter(|_| !has_errors(&self.diags))
    }

    /// Print every diagnostic so far and the summary line; `Err` if any is an error.
    /// A `--model` mistake is told in plain words (it has no place in the file to
    /// point at) and is a usage error (exit 2), unless the file has errors too (two
    /// models of one name: the duplicate is the thing to fix).
    pub fn report(&self) -> Result<(), CliError> {
        let (diags, mistake) = split_flag_mistake(&self.diags);
        render::emit_stderr(self.world.sources(), &diags);
        if let Some(mistake) = &mistake {
            crate::note!("error: {mistake}");
        }
        if let Some(line) = render::summary(&self.file, &diags) {
            crate::note!("{line}");
        }
        if has_errors(&diags) {
            Err(CliError::reported())
        } else if mistake.is_some() {
            Err(CliError::usage_reported())
        } else {
            Ok(())
        }
    }
}

/// The diagnostics to render, and the `--model` mistake among them as one plain line
/// (see [`frontend::is_model_flag_mistake`]), if there is one.
pub fn split_flag_mistake(diags: &[Diagnostic]) -> (Cow<'_, [Diagnostic]>, Option<String>) {
    let Some(mistake) = diags.iter().find(|d| frontend::is_model_flag_mistake(d)) else {
        return (Cow::Borrowed(diags), None);
    };
    let rest = diags
        .iter()
        .filter(|d| !frontend::is_model_flag_mistake(d))
        .cloned()
        .collect();
    (Cow::Owned(rest), Some(plain(mistake)))
}

/// A folder named on the command line must be one: a mistyped `--lib` or `--stdlib`
/// would otherwise surface only as an import that cannot be found, or not at all.
/// (`BGC_PATH` entries are not checked: like `PATH`, it may list folders that are
/// absent on this machine.)
fn check_folder(flag: &str, dir: &std::path::Path) -> Result<(), CliError> {
    if dir.is_dir() {
        return Ok(());
    }
    let reason = if dir.exists() {
        "not a folder"
    } else {
        "no such folder"
    };
    Err(CliError::usage(format!(
        "{flag} `{}`: {reason}",
        dir.display()
    )))
}

/// A diagnostic without a place in the file, as one line: the message, its notes,
/// then its hint.
fn plain(diag: &Diagnostic) -> String {
    let mut text = diag.message.clone();
    for note in &diag.notes {
        text.push_str("; ");
        text.push_str(note);
    }
    if let Some(hint) = &diag.hint {
        text.push_str("; ");
        text.push_str(hint);
    }
    text
}

/// Every stage up to the equations; diagnostics are printed before returning.
pub fn build(args: &ModelArgs) -> Result<(Session, BondGraph, ode::System), CliError> {
    let mut session = Session::open(args)?;
    let built = build_from(&mut session, args.model.as_deref(), |_| Ok(()));
    session.report()?;
    let (graph, system) = built?.ok_or_else(CliError::reported)?;
    Ok((session, graph, system))
}

/// `bgc check`'s stages after loading: the model, if the file has one, through to
/// its equations as [`build_from`] takes it; then the file's capsules that the model
/// does not reach, each flattened on its own (front end only: an open capsule is no
/// closed system to assign causality to).
pub fn check_from(session: &mut Session, model: Option<&str>) {
    let checked = frontend::check(&mut session.world, session.main, model);
    if let Some(graph) = session.keep(checked.graph, checked.diags)
        && let Some(assignment) = session.assign(&graph).assignment
    {
        session.generate(&graph, &assignment);
    }
    session.diags.extend(checked.capsules);
}

/// The stages after loading, with a hook that may edit the flat graph before
/// causality (used by `freq` to add its input perturbation). `Ok(None)`: errors were
/// recorded in the session.
pub fn build_from(
    session: &mut Session,
    model: Option<&str>,
    edit: impl FnOnce(&mut BondGraph) -> Result<(), CliError>,
) -> Result<Option<(BondGraph, ode::System)>, CliError> {
    let Some(mut graph) = session.lower(model) else {
        return Ok(None);
    };
    edit(&mut graph)?;
    let Some(assignment) = session.assign(&graph).assignment else {
        return Ok(None);
    };
    let system = session.generate(&graph, &assignment);
    Ok(system.map(|system| (graph, system)))
}
