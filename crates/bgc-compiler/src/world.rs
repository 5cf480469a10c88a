//! How the compiler reaches source files: through a `World` the caller implements.
//! The compiler does no IO of its own (the CLI's world reads disk and the embedded
//! standard library; tests use an in-memory world).

use bgc_parser::{FileId, Source};

/// Why an import could not be loaded.
#[derive(Clone, Debug, PartialEq)]
pub enum ImportError {
    /// No file for the module; `tried` lists the places looked at, for the message.
    NotFound { tried: Vec<String> },
    /// The file exists but could not be read (or is not UTF-8).
    Unreadable { path: String, reason: String },
}

pub trait World {
    /// The main file and every file `import` returned.
    fn source(&self, id: FileId) -> &Source;

    /// Find and load the module `module` (e.g. `["stdlib", "vehicle"]` for
    /// `use stdlib::vehicle::Strut`) imported by the file `from`, per LANGUAGE.md §1:
    /// `a/b.bg` relative to `from`'s folder, then each `--lib`/`BGC_PATH` folder, then
    /// the standard library. Loading the same file twice returns the same id.
    fn import(&mut self, from: FileId, module: &[String]) -> Result<FileId, ImportError>;
}
