//! How a command ends badly: an exit code (LANGUAGE.md §8) and what to tell the user.

/// Exit code for model errors (diagnostics on stderr).
pub const EXIT_MODEL: u8 = 1;
/// Exit code for usage errors (bad flags, missing files, unknown parameters).
pub const EXIT_USAGE: u8 = 2;
/// Exit code for a simulation that did not reach its end time (also Ctrl-C).
pub const EXIT_SIM: u8 = 3;

#[derive(Debug)]
pub struct CliError {
    pub code: u8,
    /// Printed as `error: <message>`; `None` when diagnostics already said it all.
    pub message: Option<String>,
}

impl CliError {
    pub fn usage(message: impl Into<String>) -> CliError {
        CliError {
            code: EXIT_USAGE,
            message: Some(message.into()),
        }
    }

    pub fn model(message: impl Into<String>) -> CliError {
        CliError {
            code: EXIT_MODEL,
            message: Some(message.into()),
        }
    }

    /// Model errors whose diagnostics have been printed already.
    pub fn reported() -> CliError {
        CliError {
            code: EXIT_MODEL,
            message: None,
        }
    }

    /// A usage error already printed (a `--model` mistake, with the diagnostics).
    pub fn usage_reported() -> CliError {
        CliError {
            code: EXIT_USAGE,
            message: None,
        }
    }

    pub fn sim(message: impl Into<String>) -> CliError {
        CliError {
            code: EXIT_SIM,
            message: Some(message.into()),
        }
    }

    /// An output file or stream could not be written: the run's result is lost, which
    /// the user must fix (a path, permissions), so it is a usage error.
    pub fn io(what: &str, err: impl std::fmt::Display) -> CliError {
        CliError::usage(format!("cannot write {what}: {err}"))
    }

    /// The plot at `path` could not be written (or has no plot format).
    pub fn plot(path: &std::path::Path, err: impl std::fmt::Display) -> CliError {
        CliError::io(&format!("the plot `{}`", path.display()), err)
    }
}
