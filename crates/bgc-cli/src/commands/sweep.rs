//! `bgc sweep FILE --param NAME=V1,V2,… …`: one independent run per point of the
//! Cartesian parameter grid, in parallel (rayon), reported in grid order.
//!
//! The grid's first `--param` varies slowest. Each CSV row holds the point's parameter
//! values, then for each output `<name>_amplitude` — half the peak-to-peak over the
//! last 20% of the run's time span, a steady-state amplitude for periodic responses —
//! and `<name>_max_abs`, the largest |value| over the whole run (both NaN for a run
//! that stopped before its first row). Runs that fail are still reported from the
//! rows they computed, and listed in trailing `# run <i> (…): <reason> at t = …`
//! comment lines; the exit code is then 3. Runs in which dopri5 found the problem
//! stiff are counted in one warning line on stderr.

use std::fmt::Write as _;

use bgc_compiler::interp::Program;
use bgc_compiler::ode;
use bgc_runtime::{Options, Trace};
use rayon::prelude::*;

use crate::args::{SolverArgs, SweepArgs};
use crate::commands::{sim::plot_target, write_text};
use crate::error::CliError;
use crate::output::fmt_number;
use crate::pipeline;
use crate::plot::{self, Panel};
use crate::progress::cancel_flag;
use crate::run::{self, output_names};

/// The fraction of the run, at its end, over which the amplitude is measured.
const STEADY_FRACTION: f64 = 0.2;

/// One run's summary.
#[derive(Clone, Debug, PartialEq)]
pub struct Measures {
    /// Per output: (steady-state amplitude, max |value|).
    pub per_output: Vec<(f64, f64)>,
    /// The failure, described, and its time.
    pub failure: Option<(String, f64)>,
    /// When dopri5's stiffness test fired (`Stats::stiff_at`).
    pub stiff_at: Option<f64>,
}

pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    refuse_repeated_axes(&args.params)?;
    super::refuse_json_output("sweep", args.out.as_deref())?;
    let (_session, _graph, system) = pipeline::build(&args.model)?;
    let grid = grid(&args.params);
    let plot_to = plot_target(&args.plot, args.out.as_deref(), &args.model.file)?;
    // Every point's overrides and settings are checked before any run starts, so a
    // typo (or a swept `T` that makes `stop = T` negative) fails fast.
    let mut options = grid_options(&system, &grid, &args.solver)?;
    let cancel = cancel_flag();
    for opts in &mut options {
        opts.cancel = Some(cancel.clone());
    }
    let results = run_grid(&system, &options, &grid, Parallel::Yes);

    let names = {
        let probe = Program::new(&system, &grid[0]).map_err(|e| CliError::usage(e.to_string()))?;
        output_names(&system, bgc_runtime::System::n_outputs(&probe))
    };
    let text = csv(&args.params, &names, &grid, &results);
    write_text(args.out.as_deref(), &text)?;
    if let Some(path) = plot_to {
        plot::plot(
            &path,
            &format!("{}: sweep", system.name),
            &panels(&args.params, &names, &grid, &results),
        )
        .map_err(|e| CliError::plot(&path, e))?;
        crate::note!("plot written to {}", path.display());
    }
    let failed = results.iter().filter(|m| m.failure.is_some()).count();
    crate::note!("{} runs, {failed} failed", results.len());
    if let Some(line) = stiffness_warning(&grid, &results) {
        crate::note!("{line}");
    }
    if failed > 0 {
        return Err(CliError::sim(format!(
            "{failed} of {} runs did not complete (see the CSV comments)",
            results.len()
        )));
    }
    Ok(())
}

/// One line for all the runs found stiff: how many, and the first of them in grid order.
fn stiffness_warning(grid: &[Vec<(String, f64)>], results: &[Measures]) -> Option<String> {
    let mut stiff = (grid.iter().zip(results).enumerate())
        .filter_map(|(i, (point, m))| Some((i, point, m.stiff_at?)));
    let (i, point, t) = stiff.next()?;
    let count = 1 + stiff.count();
    Some(format!(
        "warning: {count} of {} runs look stiff (run {i} ({}) from t = {t}): {}",
        results.len(),
        point_text(point),
        run::STIFF_HINT
    ))
}

/// `--param k=1,2 --param k=3` names one parameter on two axes: each grid point would
/// set it twice and the CSV would have two `k` columns that disagree.
fn refuse_repeated_axes(axes: &[(String, Vec<f64>)]) -> Result<(), CliError> {
    for (i, (name, _)) in axes.iter().enumerate() {
        if axes[..i].iter().any(|(earlier, _)| earlier == name) {
            return Err(CliError::usage(format!(
                "`--param {name}=…` is given twice; list all its values in one: `--param {name}=V1,V2,…`"
            )));
        }
    }
    Ok(())
}

/// Every combination of the axes; the first axis varies slowest.
pub fn grid(axes: &[(String, Vec<f64>)]) -> Vec<Vec<(String, f64)>> {
    let mut points: Vec<Vec<(String, f64)>> = vec![Vec::new()];
    for (name, values) in axes {
        points = points
            .into_iter()
            .flat_map(|point| {
                values.iter().map(move |&v| {
                    let mut next = point.clone();
                    next.push((name.clone(), v));
                    next
                })
            })
            .collect();
    }
    points
}

/// Each grid point's solver options: the experiment's settings evaluated with that
/// point's overrides (a setting may read a swept param: `stop = T`), then the flags.
pub fn grid_options(
    system: &ode::System,
    grid: &[Vec<(String, f64)>],
    solver: &SolverArgs,
) -> Result<Vec<Options>, CliError> {
    grid.iter()
        .map(|point| {
            let settings = bgc_compiler::settings::settings(system, point)
                .map_err(|e| CliError::usage(e.to_string()))?;
            run::options(&settings, solver).map_err(|e| CliError {
                message: e.message.map(|m| format!("at {}: {m}", point_text(point))),
                ..e
            })
        })
        .collect()
}

/// `T=1, k=2`: a grid point as its overrides.
fn point_text(point: &[(String, f64)]) -> String {
    let values: Vec<String> = point
        .iter()
        .map(|(n, v)| format!("{n}={}", fmt_number(*v)))
        .collect();
    values.join(", ")
}

/// Whether [`run_grid`] spreads its runs over rayon's threads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parallel {
    Yes,
    No,
}

/// One run per grid point with its options (`options[i]` for `grid[i]`, from
/// [`grid_options`]), reported in grid order either way. Each run owns its
/// interpreter and shares nothing mutable, so the results do not depend on `parallel`.
pub fn run_grid(
    system: &ode::System,
    options: &[Options],
    grid: &[Vec<(String, f64)>],
    parallel: Parallel,
) -> Vec<Measures> {
    assert_eq!(
        options.len(),
        grid.len(),
        "one set of options per grid point"
    );
    // One build for the whole grid: each point copies it with its own overrides and
    // shares its native code (building a program is mostly compiling it).
    let base = Program::new(system, &[]);
    let point = |(point, options): (&Vec<(String, f64)>, &Options)| {
        run_point(system, base.as_ref().ok(), options, point)
    };
    match parallel {
        Parallel::Yes => (grid.par_iter().zip(options)).map(point).collect(),
        Parallel::No => (grid.iter().zip(options)).map(point).collect(),
    }
}

/// Simulate one grid point (parameter overrides) and measure its outputs; `base`, a
/// program of `system` to copy, when there is one.
pub fn run_point(
    system: &ode::System,
    base: Option<&Program>,
    options: &Options,
    point: &[(String, f64)],
) -> Measures {
    let program = match base {
        Some(base) => base.with_overrides(system, point),
        None => Program::new(system, point),
    };
    let mut program = match program {
        Ok(program) => program,
        Err(e) => {
            return Measures {
                per_output: Vec::new(),
                failure: Some((e.to_string(), options.t0)),
                stiff_at: None,
            };
        }
    };
    let trace = bgc_runtime::simulate(&mut program, options, &mut |_| {});
    let names = output_names(system, trace.n_outputs);
    let mut measures = measure(&trace, options.t0, options.t_end);
    measures.failure = trace
        .status
        .as_ref()
        .err()
        .map(|e| (run::describe(e, system, &names), e.time()));
    measures.stiff_at = trace.stats.stiff_at;
    measures
}

/// Amplitude over the last 20% of `[t0, t_end]` and max |value| of each output.
pub fn measure(trace: &Trace, t0: f64, t_end: f64) -> Measures {
    let window_start = t_end - STEADY_FRACTION * (t_end - t0);
    let per_output = (0..trace.n_outputs)
        .map(|j| {
            let column = trace.column(j);
            // A run that stopped before its first row has no maximum: NaN, as its
            // amplitude, rather than a 0 that reads as a measured value.
            let max_abs = if column.is_empty() {
                f64::NAN
            } else {
                column.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
            };
            let (lo, hi) = trace
                .t
                .iter()
                .zip(&column)
                .filter(|(t, _)| **t >= window_start)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (_, &v)| {
                    (lo.min(v), hi.max(v))
                });
            let amplitude = if lo.is_finite() {
                (hi - lo) / 2.0
            } else {
                f64::NAN
            };
            (amplitude, max_abs)
        })
        .collect();
    Measures {
        per_output,
        failure: None,
        stiff_at: None,
    }
}

fn csv(
    axes: &[(String, Vec<f64>)],
    names: &[String],
    grid: &[Vec<(String, f64)>],
    results: &[Measures],
) -> String {
    let mut header: Vec<String> = axes.iter().map(|(n, _)| n.clone()).collect();
    for name in names {
        header.push(format!("{name}_amplitude"));
        header.push(format!("{name}_max_abs"));
    }
    let mut text = header.join(",") + "\n";
    for (point, m) in grid.iter().zip(results) {
        let mut cells: Vec<String> = point.iter().map(|(_, v)| fmt_number(*v)).collect();
        for j in 0..names.len() {
            let (amp, max) = m.per_output.get(j).copied().unwrap_or((f64::NAN, f64::NAN));
            cells.push(fmt_number(amp));
            cells.push(fmt_number(max));
        }
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    for (i, (point, m)) in grid.iter().zip(results).enumerate() {
        if let Some((reason, t)) = &m.failure {
            let _ = writeln!(
                text,
                "# run {i} ({}): {reason} at t = {}",
                point_text(point),
                fmt_number(*t)
            );
        }
    }
    text
}

/// Per output, amplitude against the first swept parameter; one curve per value of
/// the other parameters.
fn panels(
    axes: &[(String, Vec<f64>)],
    names: &[String],
    grid: &[Vec<(String, f64)>],
    results: &[Measures],
) -> Vec<Panel> {
    let x_name = &axes[0].0;
    names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
            for (point, m) in grid.iter().zip(results) {
                let rest: Vec<String> = point[1..]
                    .iter()
                    .map(|(n, v)| format!("{n}={}", fmt_number(*v)))
                    .collect();
                let label = if rest.is_empty() {
                    name.clone()
                } else {
                    rest.join(", ")
                };
                let y = m.per_output.get(j).map_or(f64::NAN, |p| p.0);
                match curves.iter_mut().find(|(l, _)| *l == label) {
                    Some((_, points)) => points.push((point[0].1, y)),
                    None => curves.push((label, vec![(point[0].1, y)])),
                }
            }
            Panel {
                x_label: x_name.clone(),
                y_label: format!("{name} amplitude"),
                curves,
                log_x: false,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_the_cartesian_product_first_axis_slowest() {
        let axes = vec![
            ("a".to_string(), vec![1.0, 2.0]),
            ("b".to_string(), vec![10.0, 20.0, 30.0]),
        ];
        let points = grid(&axes);
        assert_eq!(points.len(), 6);
        let flat: Vec<(f64, f64)> = points.iter().map(|p| (p[0].1, p[1].1)).collect();
        assert_eq!(
            flat,
            vec![
                (1.0, 10.0),
                (1.0, 20.0),
                (1.0, 30.0),
                (2.0, 10.0),
                (2.0, 20.0),
                (2.0, 30.0)
            ]
        );
    }

    #[test]
    fn amplitude_is_half_peak_to_peak_over_the_last_fifth() {
        // y = 3 sin(2π t) on [0, 10] plus a decaying transient 5 e^{-t}: over [8, 10]
        // the transient is below 5e^{-8} ≈ 1.7e-3, so the amplitude is 3 ± 2e-3, while
        // max |y| includes the transient's start: y(0) = 5, and near t=0.25 it is ≈ 6.9.
        let mut trace = Trace::new(1);
        for i in 0..=10_000 {
            let t = f64::from(i) * 1e-3;
            trace.push(
                t,
                &[3.0 * (std::f64::consts::TAU * t).sin() + 5.0 * (-t).exp()],
            );
        }
        let m = measure(&trace, 0.0, 10.0);
        let (amp, max_abs) = m.per_output[0];
        assert!((amp - 3.0).abs() < 2e-3, "{amp}");
        let exact_max = (0..=10_000)
            .map(|i| f64::from(i) * 1e-3)
            .map(|t| 3.0 * (std::f64::consts::TAU * t).sin() + 5.0 * (-t).exp())
            .fold(0.0_f64, f64::max);
        assert!(exact_max > 6.5 && (max_abs - exact_max).abs() < 1e-12);
    }
}
