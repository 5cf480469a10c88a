//! One simulation run as the commands need it: solver options from the model's
//! `experiment` and the command line, column names, and failures named in the
//! model's own terms (states, outputs, guards) rather than by index.

use std::time::Duration;

use bgc_compiler::ode;
use bgc_runtime::{Options, SimError, SolverKind, Trace};

use crate::args::SolverArgs;
use crate::error::CliError;
use crate::output::{Incomplete, Table};

/// Options: the runtime's defaults, then the model's `experiment` (evaluated for the
/// run's params: `Program::settings`, `bgc_compiler::settings`), then the flags.
pub fn options(experiment: &ode::Settings, args: &SolverArgs) -> Result<Options, CliError> {
    let mut opts = Options::default();
    opts.t0 = experiment.start.unwrap_or(opts.t0);
    opts.t_end = args.t_end.or(experiment.stop).unwrap_or(opts.t_end);
    opts.interval = args.interval.or(experiment.interval);
    opts.rtol = args.rtol.or(experiment.rtol).unwrap_or(opts.rtol);
    opts.atol = args.atol.or(experiment.atol).unwrap_or(opts.atol);
    opts.max_step = args.max_step.or(experiment.max_step);
    opts.max_steps = args.max_steps.unwrap_or(opts.max_steps);
    if let Some(name) = args.solver.as_deref().or(experiment.solver.as_deref()) {
        opts.solver = SolverKind::parse(name).ok_or_else(|| {
            CliError::usage(format!(
                "unknown solver `{name}` (use dopri5, rosenbrock23, radau5 or bdf, rk4, auto)"
            ))
        })?;
    }
    if let Some(secs) = args.timeout {
        if !(secs.is_finite() && secs > 0.0) {
            return Err(CliError::usage(format!(
                "--timeout must be a positive number of seconds, got {secs}"
            )));
        }
        opts.timeout = Some(Duration::from_secs_f64(secs));
    }
    validate(&opts)?;
    Ok(opts)
}

fn validate(opts: &Options) -> Result<(), CliError> {
    let positive = |name: &str, value: f64| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(CliError::usage(format!(
                "{name} must be positive, got {value}"
            )))
        }
    };
    if !(opts.t_end.is_finite() && opts.t_end > opts.t0) {
        return Err(CliError::usage(format!(
            "the end time ({}) must be after the start time ({})",
            opts.t_end, opts.t0
        )));
    }
    positive("the relative tolerance", opts.rtol)?;
    positive("the absolute tolerance", opts.atol)?;
    if let Some(dt) = opts.interval {
        positive("the output interval", dt)?;
    }
    if let Some(h) = opts.max_step {
        positive("the maximum step", h)?;
    }
    Ok(())
}

/// The recorded columns: the model's outputs, or every state when it has none.
pub fn output_names(system: &ode::System, n_outputs: usize) -> Vec<String> {
    if !system.outputs.is_empty() && system.outputs.len() == n_outputs {
        system.outputs.iter().map(|o| o.name.clone()).collect()
    } else if system.states.len() == n_outputs {
        system.states.iter().map(|s| s.name.clone()).collect()
    } else {
        (0..n_outputs).map(|i| format!("y{i}")).collect()
    }
}

fn name_of<'a>(names: &'a [String], index: usize, fallback: &'a str) -> &'a str {
    names.get(index).map_or(fallback, String::as_str)
}

/// The failure in words, without the time (callers add "at t = …").
pub fn describe(err: &SimError, system: &ode::System, outputs: &[String]) -> String {
    let states: Vec<String> = system.states.iter().map(|s| s.name.clone()).collect();
    let guards: Vec<String> = system.relations.iter().map(|r| r.origin.clone()).collect();
    match err {
        SimError::NonFiniteState { state, value, .. } => {
            format!("state `{}` became {value}", name_of(&states, *state, "?"))
        }
        SimError::NonFiniteDerivative { state, value, .. } => {
            format!(
                "the derivative of state `{}` became {value}",
                name_of(&states, *state, "?")
            )
        }
        SimError::NonFiniteOutput { output, value, .. } => {
            format!("output `{}` became {value}", name_of(outputs, *output, "?"))
        }
        SimError::StepSizeUnderflow {
            h, state: Some(i), ..
        } if *i < states.len() => {
            format!(
                "step size underflow (h = {h:e}); state `{}` changes fastest there",
                states[*i]
            )
        }
        SimError::StepSizeUnderflow { h, .. } => format!("step size underflow (h = {h:e})"),
        SimError::Chattering {
            root,
            count,
            window,
            ..
        } => format!(
            "event `{}` chatters ({count} events in {window:e} s) and no sliding motion exists",
            name_of(&guards, *root, "?")
        ),
        SimError::Accumulation {
            root, count, at, ..
        } => format!(
            "event `{}` chatters: {count} events with shrinking intervals accumulate at \
             t = {at} and no sliding motion exists",
            name_of(&guards, *root, "?")
        ),
        // The implicit solver's own iteration (radau5): it said "an algebraic loop" in
        // models that have none. A loop's Newton failure arrives as `Model`, named.
        SimError::NewtonFailure { .. } => {
            "the stiff solver's Newton iteration failed to converge, however small the step".into()
        }
        SimError::SingularMatrix { .. } => "the stiff solver's iteration matrix is singular".into(),
        SimError::MaxSteps { max_steps, .. } => {
            format!("maximum number of steps ({max_steps}) reached")
        }
        SimError::Timeout { .. } => "time limit reached".into(),
        SimError::Cancelled { .. } => "interrupted".into(),
        SimError::Model { message, .. } => message.clone(),
    }
}

/// Name the model's own failure instead of the NaN it caused. A failed Newton block
/// makes its loop's variables NaN on purpose and says why in `last_error` ("the
/// algebraic loop in `v` … at t = T", from `Program::last_error` or the generated
/// `Model::last_error`); the runtime only sees a state, derivative or output become
/// NaN. When that note is from the very time the run stopped, it is the cause. An
/// older note (a trial step whose Newton failed, then recovered) is not.
pub fn blame_model(trace: &mut Trace, last_error: Option<&str>) {
    let Some(note) = last_error else { return };
    let Err(err) = &trace.status else { return };
    let from_nan = matches!(
        err,
        SimError::NonFiniteState { .. }
            | SimError::NonFiniteDerivative { .. }
            | SimError::NonFiniteOutput { .. }
    );
    let Some((message, when)) = note.rsplit_once(" at t = ") else {
        return;
    };
    let t = err.time();
    if from_nan && when.trim().parse::<f64>() == Ok(t) {
        trace.status = Err(SimError::Model {
            t,
            message: message.to_string(),
        });
    }
}

/// What the stiffness warning says after the time; the generated binary's template
/// (`bgc-compiler/src/codegen/main_template.rs`) prints the same line.
pub const STIFF_HINT: &str = "dopri5's step is limited by stability, not accuracy; \
    try --solver radau5 (a stiff method) or auto (switches to radau5 when this happens)";

const STIFF_PREFIX: &str = "warning: the problem looks stiff from t = ";

/// The line printed after a dopri5 run whose stiffness test fired at `t` (the run
/// itself succeeded, so it is a warning).
pub fn stiffness_warning(t: f64) -> String {
    format!("{STIFF_PREFIX}{t}: {STIFF_HINT}")
}

/// The time in a [`stiffness_warning`] line of `stderr` (the generated binary's).
pub fn stiff_at_in(stderr: &str) -> Option<f64> {
    stderr.lines().find_map(|line| {
        let rest = line.strip_prefix(STIFF_PREFIX)?;
        rest.split(':').next()?.trim().parse().ok()
    })
}

/// The trace as a table with a `t` column, marked incomplete if the run stopped early.
pub fn table(trace: &Trace, system: &ode::System) -> Table {
    let names = output_names(system, trace.n_outputs);
    let incomplete = trace.status.as_ref().err().map(|err| Incomplete {
        reason: describe(err, system, &names),
        t: err.time(),
    });
    let mut columns = vec!["t".to_string()];
    columns.extend(names);
    let rows = (0..trace.len())
        .map(|i| {
            let mut row = vec![trace.t[i]];
            row.extend_from_slice(trace.row(i));
            row
        })
        .collect();
    Table {
        columns,
        rows,
        incomplete,
        stiff_at: trace.stats.costly_stiffness(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stopped(err: SimError) -> Trace {
        let mut trace = Trace::new(1);
        trace.status = Err(err);
        trace
    }

    #[test]
    fn a_newton_failure_at_the_stop_is_named_as_such() {
        let note = "the algebraic loop in `damper.e` has no solution at t = 0.5000001";
        let mut trace = stopped(SimError::NonFiniteOutput {
            output: 0,
            value: f64::NAN,
            t: 0.5000001,
        });
        blame_model(&mut trace, Some(note));
        assert_eq!(
            trace.status,
            Err(SimError::Model {
                t: 0.5000001,
                message: "the algebraic loop in `damper.e` has no solution".into()
            })
        );
    }

    #[test]
    fn an_older_newton_note_or_another_fault_is_left_alone() {
        let note = "the algebraic loop in `w` has no solution at t = 0.25";
        // Infinite rather than NaN, so that the comparison below can hold.
        let overflow = SimError::NonFiniteDerivative {
            state: 0,
            value: f64::INFINITY,
            t: 0.5,
        };
        let mut trace = stopped(overflow.clone());
        blame_model(&mut trace, Some(note));
        assert_eq!(trace.status, Err(overflow));
        let timeout = SimError::Timeout { t: 0.25 };
        let mut trace = stopped(timeout.clone());
        blame_model(&mut trace, Some(note));
        assert_eq!(trace.status, Err(timeout));
    }

    #[test]
    fn the_stiffness_warning_gives_its_time_back() {
        let line = stiffness_warning(1.0413446630826078e-4);
        assert!(
            line.starts_with("warning: the problem looks stiff from t = 0.00010413446630826078: "),
            "{line}"
        );
        let stderr = format!("12 steps (0 rejected), …, solver dopri5\n{line}\n");
        assert_eq!(stiff_at_in(&stderr), Some(1.0413446630826078e-4));
        assert_eq!(stiff_at_in("12 steps (0 rejected)\n"), None);
    }

    #[test]
    fn flags_override_the_experiment() {
        let experiment = ode::Settings {
            stop: Some(5.0),
            interval: Some(0.01),
            solver: Some("bdf".into()),
            rtol: Some(1e-8),
            ..ode::Settings::default()
        };
        let opts = options(&experiment, &SolverArgs::default()).unwrap();
        assert_eq!(
            (opts.t_end, opts.interval, opts.rtol),
            (5.0, Some(0.01), 1e-8)
        );
        assert_eq!(opts.solver, SolverKind::Radau5);
        let args = SolverArgs {
            t_end: Some(2.0),
            solver: Some("rk4".into()),
            ..SolverArgs::default()
        };
        let opts = options(&experiment, &args).unwrap();
        assert_eq!((opts.t_end, opts.solver), (2.0, SolverKind::Rk4));
    }

    #[test]
    fn bad_settings_are_usage_errors() {
        let exp = ode::Settings::default();
        let bad = |args: SolverArgs| options(&exp, &args).unwrap_err().code;
        assert_eq!(
            bad(SolverArgs {
                t_end: Some(-1.0),
                ..SolverArgs::default()
            }),
            2
        );
        assert_eq!(
            bad(SolverArgs {
                solver: Some("euler".into()),
                ..SolverArgs::default()
            }),
            2
        );
        assert_eq!(
            bad(SolverArgs {
                interval: Some(0.0),
                ..SolverArgs::default()
            }),
            2
        );
        assert_eq!(
            bad(SolverArgs {
                timeout: Some(-3.0),
                ..SolverArgs::default()
            }),
            2
        );
    }
}
