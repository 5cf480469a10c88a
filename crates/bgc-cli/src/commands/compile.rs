//! `bgc compile FILE [--emit equations|json|rust|dot] [-o PATH]`.

use std::path::{Path, PathBuf};

use bgc_compiler::{codegen, dot, emit};

use crate::args::{CompileArgs, Emit};
use crate::commands::write_text;
use crate::error::CliError;
use crate::output::write_atomically;
use crate::pipeline::{self, Session};

pub fn run(args: &CompileArgs) -> Result<(), CliError> {
    match args.emit {
        Emit::Dot => run_dot(args),
        Emit::Equations => {
            let (_, _, system) = pipeline::build(&args.model)?;
            write_text(args.out.as_deref(), &emit::text(&system))
        }
        Emit::Json => {
            let (_, _, system) = pipeline::build(&args.model)?;
            let json = serde_json::to_string_pretty(&emit::json(&system))
                .expect("JSON values always serialize");
            write_text(args.out.as_deref(), &format!("{json}\n"))
        }
        Emit::Rust => {
            let (_, _, system) = pipeline::build(&args.model)?;
            let out = args.out.as_deref().ok_or_else(|| {
                CliError::usage("`--emit rust` writes a crate: give its folder with `-o DIR`")
            })?;
            write_crate(out, &codegen::emit(&system, &codegen_options(&system.name)))
        }
    }
}

/// The graph with causal strokes; when causality fails the graph is still printed,
/// conflicting bonds highlighted, and the exit code is 1.
fn run_dot(args: &CompileArgs) -> Result<(), CliError> {
    let mut session = Session::open(&args.model)?;
    let Some(graph) = session.lower(args.model.model.as_deref()) else {
        return session.report();
    };
    let causal = session.assign(&graph);
    let text = dot::emit(&graph, causal.assignment.as_ref(), &causal.conflicts);
    write_text(args.out.as_deref(), &text)?;
    session.report()
}

/// Where generated crates find the runtime: this workspace's copy when bgc runs from
/// a checkout (the common case while developing), else the published version.
pub fn runtime_dependency() -> codegen::RuntimeDep {
    let local = Path::new(env!("CARGO_MANIFEST_DIR")).join("../bgc-runtime");
    match local.canonicalize() {
        Ok(path) if path.join("Cargo.toml").is_file() => codegen::RuntimeDep::Path(path),
        _ => codegen::RuntimeDep::Version(env!("CARGO_PKG_VERSION").to_string()),
    }
}

fn codegen_options(model: &str) -> codegen::Options {
    codegen::Options {
        crate_name: crate_name(model),
        runtime: runtime_dependency(),
    }
}

/// `QuarterCar` → `quarter_car`, a valid Cargo package name.
fn crate_name(model: &str) -> String {
    let mut name = String::new();
    for (i, c) in model.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 && !name.ends_with('_') {
            name.push('_');
        }
        name.push(if c.is_ascii_alphanumeric() {
            c.to_ascii_lowercase()
        } else {
            '_'
        });
    }
    if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
        name.insert_str(0, "model_");
    }
    name
}

fn write_crate(dir: &Path, krate: &codegen::Crate) -> Result<(), CliError> {
    for (rel, text) in &krate.files {
        let path: PathBuf = dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(|e| CliError::io(&format!("`{}`", parent.display()), e))?;
        }
        write_atomically(&path, |w| w.write_all(text.as_bytes()))
            .map_err(|e| CliError::io(&format!("`{}`", path.display()), e))?;
    }
    crate::note!("wrote {} files to {}", krate.files.len(), dir.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn crate_names_are_snake_case() {
        assert_eq!(super::crate_name("QuarterCar"), "quarter_car");
        assert_eq!(super::crate_name("rlc"), "rlc");
        assert_eq!(super::crate_name("2dof"), "model_2dof");
    }
}
