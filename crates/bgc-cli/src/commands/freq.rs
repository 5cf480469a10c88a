//! `bgc freq FILE --input SOURCE --output NAME …`: the linearized frequency response
//! from the value a source element imposes to an output, around the initial state.
//!
//! The input is a hidden parameter: before causality the CLI adds `__bgc_freq_input`
//! (value 0) to the source's law (`e = φ` becomes `e = φ + __bgc_freq_input`), so any
//! source law works, constant or not; `--input` may also name an overridable
//! parameter. The linearization is exact (symbolic Jacobian and dual numbers, see
//! `crate::freq::exact`), around the initial state at the experiment's start time.

use std::fmt::Write as _;

use bgc_compiler::graph::{BinOp, BondGraph, ElementKind, Expr, Param, ParamId, Var};
use bgc_compiler::interp::Program;
use bgc_compiler::ode;

use crate::args::FreqArgs;
use crate::commands::{sim::plot_target, write_text};
use crate::error::CliError;
use crate::freq::{Linear, Operating, Pole, Response, linearize_exact, log_grid};
use crate::output::fmt_number;
use crate::pipeline::{Session, build_from};
use crate::plot::{self, Panel};
use crate::run::output_names;

/// The hidden parameter added to the source's law.
const HOOK: &str = "__bgc_freq_input";

pub fn run(args: &FreqArgs) -> Result<(), CliError> {
    // One frequency may be asked as --from W --to W --points 1.
    let single = args.points == 1 && args.to == args.from;
    if !(args.from > 0.0
        && (args.to > args.from || single)
        && args.from.is_finite()
        && args.to.is_finite())
    {
        return Err(CliError::usage(format!(
            "need 0 < --from < --to (or --from = --to with --points 1), got --from {} --to {}",
            args.from, args.to
        )));
    }
    if args.points == 0 {
        return Err(CliError::usage("--points must be at least 1"));
    }
    super::refuse_json_output("freq", args.out.as_deref())?;
    let plot_to = plot_target(&args.plot, args.out.as_deref(), &args.model.file)?;
    let (system, linear) = linearized(args)?;
    let grid = log_grid(args.from, args.to, args.points);
    let response = linear.response(&grid);
    // Ignored on failure, as `note!` does: a closed stderr must not fail the command.
    let _ = std::io::Write::write_all(
        &mut std::io::stderr(),
        describe_poles(&linear.poles()).as_bytes(),
    );
    write_text(args.out.as_deref(), &csv(&response))?;
    if let Some(path) = plot_to {
        let title = format!("{}: {} → {}", system.name, args.input, args.output);
        plot::plot(&path, &title, &bode_panels(&response)).map_err(|e| CliError::plot(&path, e))?;
        crate::note!("plot written to {}", path.display());
    }
    Ok(())
}

/// Compile the model with the input hook and linearize it exactly at the initial
/// state: what `bgc freq` computes before it evaluates the response.
pub fn linearized(args: &FreqArgs) -> Result<(ode::System, Linear), CliError> {
    let mut session = Session::open(&args.model)?;
    let mut input_param = HOOK.to_string();
    let built = build_from(&mut session, args.model.model.as_deref(), |graph| {
        if let Some(param) = add_hook(graph, &args.input)? {
            input_param = param;
        }
        Ok(())
    });
    session.report()?;
    let (_graph, system) = built?.ok_or_else(CliError::reported)?;
    let linear = linearize_system(&system, args, &input_param)?;
    Ok((system, linear))
}

/// Add the hidden input to the law of the source named `input`. `Ok(Some(name))`
/// when `input` is instead an overridable parameter to perturb directly.
fn add_hook(graph: &mut BondGraph, input: &str) -> Result<Option<String>, CliError> {
    let Some(index) = graph.elements.iter().position(|e| *e.name == *input) else {
        if graph
            .params
            .iter()
            .any(|p| p.name == input && p.overridable)
        {
            return Ok(Some(input.to_string()));
        }
        let sources: Vec<&str> = graph
            .elements
            .iter()
            .filter(|e| source_var(e.kind).is_some())
            .map(|e| &*e.name)
            .collect();
        return Err(CliError::usage(format!(
            "`{input}` is neither a source element nor a parameter of the model (sources: {})",
            if sources.is_empty() {
                "none".to_string()
            } else {
                sources.join(", ")
            }
        )));
    };
    let element = &graph.elements[index];
    let Some(var) = source_var(element.kind) else {
        return Err(CliError::usage(format!(
            "`{input}` is an element of kind {}; --input needs a source (Se, Sf, MSe, MSf)",
            element.kind.noun()
        )));
    };
    let span = element.span;
    let id = ParamId(u32::try_from(graph.params.len()).expect("fewer than 2^32 parameters"));
    graph.params.push(Param {
        name: HOOK.to_string(),
        value: Expr::Const(0.0),
        overridable: true,
        doc: None,
        span,
        instance: None,
    });
    let element = &mut graph.elements[index];
    let law = element.laws.iter_mut().find(|law| law.lhs == var);
    match law {
        Some(law) => {
            let old = std::mem::replace(&mut law.rhs, Expr::Const(0.0));
            law.rhs = Expr::Binary(BinOp::Add, Box::new(old), Box::new(Expr::Param(id)));
            Ok(None)
        }
        None => Err(CliError::usage(format!(
            "source `{input}` has no law for its imposed value"
        ))),
    }
}

/// The variable a source imposes.
fn source_var(kind: ElementKind) -> Option<Var> {
    match kind {
        ElementKind::Se | ElementKind::MSe => Some(Var::E),
        ElementKind::Sf | ElementKind::MSf => Some(Var::F),
        _ => None,
    }
}

/// The `--param` names, checked as `Program::new` checks them but without the hidden
/// input, which its list of settable parameters would show and which is no parameter
/// of the user's model.
fn check_overrides(system: &ode::System, overrides: &[(String, f64)]) -> Result<(), CliError> {
    let settable: Vec<&str> = system
        .params
        .iter()
        .filter(|p| p.overridable && p.name != HOOK)
        .map(|p| p.name.as_str())
        .collect();
    for (name, _) in overrides {
        if settable.contains(&name.as_str()) {
            continue;
        }
        let derived = name != HOOK && system.params.iter().any(|p| p.name == *name);
        let what = if derived {
            format!("parameter `{name}` is computed inside the model and cannot be set")
        } else {
            format!("there is no parameter `{name}`")
        };
        let list = if settable.is_empty() {
            "none".to_string()
        } else {
            settable.join(", ")
        };
        return Err(CliError::usage(format!(
            "{what}; parameters that can be set: {list}"
        )));
    }
    Ok(())
}

fn linearize_system(
    system: &ode::System,
    args: &FreqArgs,
    input: &str,
) -> Result<Linear, CliError> {
    // The same check `sim` makes, so a mistyped --param is a usage error here too.
    check_overrides(system, &args.params)?;
    let program = Program::new(system, &args.params).map_err(|e| CliError::usage(e.to_string()))?;
    // `start = …` may read params, so it is the overridden run's start.
    let t = program.settings().start.unwrap_or(0.0);
    if !t.is_finite() {
        return Err(CliError::usage(format!(
            "the experiment's start time must be a finite number, got {t}"
        )));
    }
    let names = output_names(system, output_count(system));
    let Some(output) = names.iter().position(|n| *n == args.output) else {
        let listing = if names.is_empty() {
            "the model has neither outputs nor states".to_string()
        } else {
            format!("outputs: {}", names.join(", "))
        };
        return Err(CliError::usage(format!(
            "`{}` is not an output of the model ({listing})",
            args.output
        )));
    };
    linearize_exact(&Operating {
        system,
        overrides: &args.params,
        input,
        output,
        t,
        x: None,
    })
    .map_err(CliError::usage)
}

/// The recorded columns: the outputs, or every state when there are none.
fn output_count(system: &ode::System) -> usize {
    if system.outputs.is_empty() {
        system.states.len()
    } else {
        system.outputs.len()
    }
}

fn csv(response: &[Response]) -> String {
    let mut text = String::from("w,magnitude,phase_deg\n");
    for r in response {
        let _ = writeln!(
            text,
            "{},{},{}",
            fmt_number(r.w),
            fmt_number(r.magnitude),
            fmt_number(r.phase_deg)
        );
    }
    text
}

/// Eigenvalues, natural frequencies and damping ratios, one pole per line.
fn describe_poles(poles: &[Pole]) -> String {
    let mut text = format!("{} poles (eigenvalues of A):\n", poles.len());
    for p in poles {
        let _ = writeln!(
            text,
            "  {:+.6e} {:+.6e}i   wn = {:.6} rad/s ({:.6} Hz)   zeta = {:.6}",
            p.value.re,
            p.value.im,
            p.natural_frequency,
            p.natural_frequency / std::f64::consts::TAU,
            p.damping
        );
    }
    text
}

fn bode_panels(response: &[Response]) -> Vec<Panel> {
    let panel = |y_label: &str, value: fn(&Response) -> f64| Panel {
        x_label: "w [rad/s]".to_string(),
        y_label: y_label.to_string(),
        curves: vec![(
            y_label.to_string(),
            response.iter().map(|r| (r.w, value(r))).collect(),
        )],
        log_x: true,
    };
    vec![
        panel("magnitude [dB]", |r| 20.0 * r.magnitude.log10()),
        panel("phase [deg]", |r| r.phase_deg),
    ]
}
