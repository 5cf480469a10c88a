//! The Rust code generator: an `ode::System` to a self-contained Cargo crate whose
//! library holds a `Model: bgc_runtime::System` and whose binary runs it like
//! `bgc sim`.
//!
//! The generated code prints the interpreter's lowered form ([`crate::interp::lower`])
//! statement by statement, and its Newton iteration is the interpreter's own source
//! file, so both backends compute bit-identical results.

mod code;
mod crate_files;
mod emit;
mod format;
pub(crate) mod lazy;
mod looped;
pub mod mangle;
mod order;
mod repeat;
mod settings;

use std::path::PathBuf;

use crate::interp::lower::lower;
use crate::ode;

/// Where the generated crate finds `bgc-runtime`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RuntimeDep {
    /// A path dependency (this workspace's `crates/bgc-runtime`).
    Path(PathBuf),
    /// A registry version requirement.
    Version(String),
}

#[derive(Clone, Debug)]
pub struct Options {
    pub runtime: RuntimeDep,
    /// The Cargo package (and binary) name; made a valid package name if it is not.
    pub crate_name: String,
}

/// A generated crate: files relative to its root.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Crate {
    pub files: Vec<(PathBuf, String)>,
}

/// Generate the crate for `sys`. Rust sources are formatted with `rustfmt` when it is
/// on the PATH (silently left as printed otherwise).
pub fn emit(sys: &ode::System, opts: &Options) -> Crate {
    let lowered = lower(sys);
    let library = emit::library(sys, &lowered);
    let files = vec![
        (PathBuf::from("Cargo.toml"), crate_files::cargo_toml(opts)),
        (PathBuf::from("src/lib.rs"), format::rustfmt(&library)),
        (
            PathBuf::from("src/newton.rs"),
            crate_files::NEWTON.to_string(),
        ),
        (PathBuf::from("src/main.rs"), crate_files::MAIN.to_string()),
    ];
    Crate { files }
}
