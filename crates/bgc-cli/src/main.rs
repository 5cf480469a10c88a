//! The `bgc` binary: parse the command line, run the subcommand, map the outcome to
//! LANGUAGE.md §8's exit codes (0 success, 1 model errors, 2 usage, 3 simulation).

use std::process::ExitCode;

use bgc_cli::args::{Cli, Command};
use bgc_cli::commands;
use bgc_cli::error::CliError;
use clap::Parser;

/// mimalloc rather than the system allocator: the front end allocates many small
/// objects per element (see the workspace Cargo.toml for the measurement).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    // clap prints its own usage errors and exits with code 2.
    let cli = Cli::parse().with_dash_as_stdout();
    let outcome = match &cli.command {
        Command::Check(args) => commands::check::run(args),
        Command::Compile(args) => commands::compile::run(args),
        Command::Sim(args) => commands::sim::run(args),
        Command::Freq(args) => commands::freq::run(args),
        Command::Sweep(args) => commands::sweep::run(args),
        Command::Doc(args) => commands::doc::run(args),
        Command::Plot(args) => commands::plot::run(args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError { code, message }) => {
            if let Some(message) = message {
                bgc_cli::note!("error: {message}");
            }
            ExitCode::from(code)
        }
    }
}
