//! One module per subcommand; each is a short walk through `pipeline`.

pub mod check;
pub mod compile;
pub mod doc;
pub mod freq;
pub mod plot;
pub mod sim;
mod sim_compiled;
pub mod sweep;

use std::io::Write;
use std::path::Path;

use crate::error::CliError;
use crate::output::write_atomically;

/// Refuse `-o OUT.json` for a command that writes CSV only (`freq`, `sweep`): it wrote
/// CSV under the `.json` name, where `bgc sim` writes JSON.
pub fn refuse_json_output(command: &str, out: Option<&Path>) -> Result<(), CliError> {
    match out {
        Some(path)
            if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json")) =>
        {
            Err(CliError::usage(format!(
                "`bgc {command}` writes CSV only; give `-o {}`",
                path.with_extension("csv").display()
            )))
        }
        _ => Ok(()),
    }
}

/// Text to `-o PATH` (atomically) or to stdout.
pub fn write_text(out: Option<&Path>, text: &str) -> Result<(), CliError> {
    match out {
        Some(path) => write_atomically(path, |w| w.write_all(text.as_bytes()))
            .map_err(|e| CliError::io(&format!("`{}`", path.display()), e)),
        None => {
            let mut stdout = std::io::stdout().lock();
            stdout
                .write_all(text.as_bytes())
                .and_then(|()| stdout.flush())
                .map_err(|e| CliError::io("stdout", e))
        }
    }
}
