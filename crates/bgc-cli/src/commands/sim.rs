//! `bgc sim FILE …`: simulate with the interpreter (or the compiled backend) and write
//! the outputs as CSV or JSON, optionally plotted.
//!
//! A run that stops early (solver failure, `--timeout`, Ctrl-C) still writes every row
//! computed so far, marked incomplete, names the time and cause, and exits 3.

use std::path::{Path, PathBuf};

use bgc_compiler::interp::{Engine, Program};
use bgc_runtime::{Options, Stats, System, Trace};

use crate::args::{Backend, SimArgs};
use crate::error::CliError;
use crate::output::{Table, write_csv, write_table_file};
use crate::pipeline;
use crate::plot;
use crate::progress::{Progress, cancel_flag};
use crate::run;

pub fn run(args: &SimArgs) -> Result<(), CliError> {
    let (_session, _graph, system) = pipeline::build(&args.model)?;
    let plot_to = plot_target(&args.plot, args.out.as_deref(), &args.model.file)?;
    // The experiment's settings follow `--param` (`stop = T`), so each backend
    // evaluates them after the overrides.
    let (table, summary_line) = if args.backend == Backend::Compiled {
        let settings = bgc_compiler::settings::settings(&system, &args.params)
            .map_err(|e| CliError::usage(e.to_string()))?;
        let options = run::options(&settings, &args.solver)?;
        super::sim_compiled::run(&system, &options, &args.params)?
    } else {
        let engine = match args.backend {
            Backend::Steps => Engine::Steps,
            _ => Engine::Native,
        };
        let mut program = Program::with_engine(&system, &args.params, engine)
            .map_err(|e| CliError::usage(e.to_string()))?;
        let mut options = run::options(program.settings(), &args.solver)?;
        options.cancel = Some(cancel_flag());
        let mut trace = simulate(&mut program, &options);
        run::blame_model(&mut trace, program.last_error());
        let engine = match program.engine() {
            Engine::Native => "native code",
            Engine::Steps => "stepped",
        };
        let line = format!("{}, {engine}", summary(&trace.stats, &options));
        (run::table(&trace, &system), line)
    };
    write_results(args, &table)?;
    if let Some(path) = plot_to {
        plot::plot(
            &path,
            &system.name,
            &plot::time_panels(&table.columns, &table.rows),
        )
        .map_err(|e| CliError::plot(&path, e))?;
        crate::note!("plot written to {}", path.display());
    }
    crate::note!("{summary_line}");
    if let Some(t) = table.stiff_at {
        crate::note!("{}", run::stiffness_warning(t));
    }
    finish(&table, args.out.as_deref())
}

/// Run with a lazily shown progress bar.
pub fn simulate(program: &mut dyn System, options: &Options) -> Trace {
    let mut progress = Progress::new(options.t0, options.t_end);
    let trace = bgc_runtime::simulate(program, options, &mut |t| progress.update(t));
    progress.finish();
    trace
}

fn write_results(args: &SimArgs, table: &Table) -> Result<(), CliError> {
    match &args.out {
        Some(path) => write_table_file(path, table)
            .map_err(|e| CliError::io(&format!("`{}`", path.display()), e)),
        None => {
            let mut stdout = std::io::stdout().lock();
            write_csv(&mut stdout, table).map_err(|e| CliError::io("stdout", e))
        }
    }
}

/// `--plot PATH` as given; bare `--plot`: beside `-o` as `<stem>.png`, else
/// `<model-file-stem>.png` in the current folder.
/// Where `--plot` writes, if it was given, its format checked before any run: a
/// `--plot out.jpg` is refused up front, not after the run has written the CSV.
pub fn plot_target(
    plot: &Option<Option<PathBuf>>,
    out: Option<&Path>,
    model_file: &Path,
) -> Result<Option<PathBuf>, CliError> {
    let Some(explicit) = plot else {
        return Ok(None);
    };
    let path = plot_path(explicit.as_deref(), out, model_file);
    plot::format_of(&path).map_err(|e| CliError::plot(&path, e))?;
    Ok(Some(path))
}

pub fn plot_path(explicit: Option<&Path>, out: Option<&Path>, model_file: &Path) -> PathBuf {
    if let Some(path) = explicit {
        return path.to_path_buf();
    }
    match out {
        Some(out) => out.with_extension("png"),
        None => {
            let stem = model_file
                .file_stem()
                .map_or("plot".into(), |s| s.to_string_lossy().into_owned());
            PathBuf::from(format!("{stem}.png"))
        }
    }
}

pub fn summary(stats: &Stats, options: &Options) -> String {
    format!(
        "{} steps ({} rejected), {} RHS and {} Jacobian evaluations, {} events, {:.3} s wall time, solver {}",
        stats.steps,
        stats.rejected,
        stats.rhs_evals,
        stats.jacobian_evals,
        stats.events,
        stats.wall_time.as_secs_f64(),
        options.solver.name()
    )
}

/// Exit 3 with the cause when the run stopped early.
fn finish(table: &Table, out: Option<&Path>) -> Result<(), CliError> {
    let Some(stop) = &table.incomplete else {
        return Ok(());
    };
    let written = match out {
        Some(path) => format!(
            "; {} rows written to {}, marked incomplete",
            table.rows.len(),
            path.display()
        ),
        None => format!("; {} rows written, marked incomplete", table.rows.len()),
    };
    Err(CliError::sim(format!(
        "simulation stopped at t = {}: {}{written}",
        stop.t, stop.reason
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_plot_path() {
        let model = Path::new("models/rlc.bg");
        assert_eq!(plot_path(None, None, model), PathBuf::from("rlc.png"));
        assert_eq!(
            plot_path(None, Some(Path::new("out/run.csv")), model),
            PathBuf::from("out/run.png")
        );
        assert_eq!(
            plot_path(Some(Path::new("a.svg")), None, model),
            PathBuf::from("a.svg")
        );
    }
}
