//! The model's `experiment { … }` block, checked and converted to `graph::Experiment`.
//! Numeric settings stay expressions of constants and params.

use std::collections::HashMap;

use bgc_parser::ast::{Setting, SettingValue};
use bgc_parser::{Diagnostic, Span};
use bgc_runtime::SolverKind;

use super::codes;
use super::exprs::{Ctx, Limit};
use super::flatten::Flattener;
use super::names::did_you_mean;
use super::params::{eval_const, param_values};

const NUMERIC: &[&str] = &[
    "start",
    "stop",
    "interval",
    "tolerance",
    "rtol",
    "atol",
    "max_step",
];

impl<'a> Flattener<'a> {
    /// Read the experiment settings (after params are ordered, so defaults evaluate).
    pub fn lower_experiment(&mut self, model_scope: usize) {
        let Some(settings) = self.experiment else {
            return;
        };
        let values = param_values(&self.graph);
        let mut seen: HashMap<&str, &Setting> = HashMap::new();
        let mut times = Times::default();
        for setting in settings {
            let name = setting.name.name.as_str();
            // `tolerance` is another spelling of `rtol`.
            let key = if name == "tolerance" { "rtol" } else { name };
            if name != "solver" && !NUMERIC.contains(&name) {
                let mut diag = Diagnostic::warning(
                    codes::UNKNOWN_SETTING,
                    setting.name.span,
                    format!("unknown experiment setting `{name}` (ignored)"),
                );
                let known = NUMERIC.iter().copied().chain(["solver"]);
                if let Some(hint) = did_you_mean(name, known) {
                    diag = diag.with_hint(hint);
                }
                self.diags.push(diag);
                continue;
            }
            if let Some(first) = seen.get(key) {
                self.diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_EXPERIMENT,
                        setting.name.span,
                        format!("`{name}` is set twice"),
                    )
                    .with_secondary(first.name.span, "first set here"),
                );
                continue;
            }
            seen.insert(key, setting);
            match (&setting.value, name) {
                (SettingValue::Str { value, span }, "solver") => {
                    // Checked here, not only when a run starts: a misspelt solver is a
                    // mistake in the model, so `bgc check` reports it with its span.
                    if SolverKind::parse(value).is_none() {
                        self.diags.push(
                            Diagnostic::error(
                                codes::INVALID_SETTING,
                                *span,
                                format!("unknown solver `{value}`"),
                            )
                            .with_hint(
                                "use \"dopri5\", \"rosenbrock23\", \"radau5\" (or \"bdf\"), \"rk4\" or \"auto\"",
                            ),
                        );
                    }
                    self.graph.experiment.solver = Some(value.clone())
                }
                (SettingValue::Expr(_), "solver") => self.diags.push(
                    Diagnostic::error(
                        codes::INVALID_SETTING,
                        setting.span,
                        "`solver` is a name in quotes",
                    )
                    .with_hint("e.g. `solver = \"bdf\";`"),
                ),
                (SettingValue::Str { span, .. }, _) => self.diags.push(
                    Diagnostic::error(
                        codes::INVALID_SETTING,
                        *span,
                        format!("`{name}` is a number, not text"),
                    )
                    .with_hint(format!("e.g. `{name} = 1 [s];`")),
                ),
                (SettingValue::Expr(expr), _) => {
                    let what = format!("the experiment setting `{name}`");
                    let mut ctx = Ctx::new(
                        model_scope,
                        None,
                        Limit::Constant {
                            code: codes::INVALID_SETTING,
                            what,
                        },
                    );
                    let lowered = self.lower_expr(expr, &mut ctx);
                    // Kept as an expression: it is evaluated only after `--param`
                    // overrides, as derived params are. One that reads anything but
                    // constants and params has been reported above.
                    let value = eval_const(&lowered, &values).map(|_| lowered);
                    if let Some(lowered) = &value {
                        self.check_constant_setting(key, expr.span, lowered, &mut times);
                    }
                    let slot = match key {
                        "start" => &mut self.graph.experiment.start,
                        "stop" => &mut self.graph.experiment.stop,
                        "interval" => &mut self.graph.experiment.interval,
                        "rtol" => &mut self.graph.experiment.rtol,
                        "atol" => &mut self.graph.experiment.atol,
                        _ => &mut self.graph.experiment.max_step,
                    };
                    *slot = value;
                }
            }
        }
        // The runtime starts at 0 when no start is given.
        if let (Some((stop, span)), Some(start)) = (times.stop, times.start.unwrap_or(Some(0.0)))
            && (stop.is_nan() || stop <= start)
        {
            self.diags.push(
                Diagnostic::error(
                    codes::INVALID_SETTING,
                    span,
                    format!("the stop time ({stop}) must be after the start time ({start})"),
                )
                .with_hint("e.g. `stop = 10 [s];`"),
            );
        }
    }

    /// A setting that reads no param has the same value in every run, so a value no
    /// run can use (a zero interval, a negative tolerance) is reported here, with its
    /// span, rather than as a usage error when `bgc sim` starts. One that reads params
    /// is checked per run, after the `--param` overrides.
    fn check_constant_setting(
        &mut self,
        key: &str,
        span: Span,
        lowered: &crate::graph::Expr,
        times: &mut Times,
    ) {
        // With no param values, only an expression that reads none evaluates.
        let constant = eval_const(lowered, &[]);
        if key == "start" {
            // A start that reads params is unknown here: the stop is not compared.
            times.start = Some(constant);
            return;
        }
        let Some(v) = constant else {
            return;
        };
        let what = match key {
            "stop" => {
                times.stop = Some((v, span));
                return;
            }
            "interval" => "the output interval",
            "rtol" => "the relative tolerance",
            "atol" => "the absolute tolerance",
            _ => "the maximum step",
        };
        if !(v.is_finite() && v > 0.0) {
            self.diags.push(Diagnostic::error(
                codes::INVALID_SETTING,
                span,
                format!("{what} must be positive, got {v}"),
            ));
        }
    }
}

/// The start and stop times as far as they read no params: `start` is `None` when not
/// given, `Some(None)` when it reads a param; the stop comes with its span.
#[derive(Default)]
struct Times {
    start: Option<Option<f64>>,
    stop: Option<(f64, Span)>,
}
