//! `bgc sim --backend compiled`: hand the run to `compiled::run_compiled` and read its
//! CSV back into a [`Table`], so output files, plots and exit codes match the
//! interpreter's.
//!
//! Generated binaries are cached under `$BGC_CACHE_DIR`, else `$XDG_CACHE_HOME/bgc`,
//! else `~/.cache/bgc`, else the system temp folder. `--max-steps` and `--timeout` are
//! not passed on (the generated binary does not take them).

use std::path::{Path, PathBuf};

use bgc_compiler::ode;
use bgc_runtime::Options;

use crate::compiled::run_compiled;
use crate::error::{CliError, EXIT_SIM, EXIT_USAGE};
use crate::output::{Incomplete, Table, fmt_number};
use crate::run;

/// Run the compiled model; returns its table and its summary line.
pub fn run(
    system: &ode::System,
    options: &Options,
    params: &[(String, f64)],
) -> Result<(Table, String), CliError> {
    let runtime = Path::new(env!("CARGO_MANIFEST_DIR")).join("../bgc-runtime");
    let run = run_compiled(system, &sim_args(options, params), &cache_dir(), &runtime)
        .map_err(|e| CliError::usage(e.to_string()))?;
    if i32::from(EXIT_USAGE) == run.exit_code {
        return Err(CliError::usage(format!(
            "the compiled model rejected its arguments: {}",
            run.stderr.trim()
        )));
    }
    let mut table = parse_csv(&run.csv).ok_or_else(|| {
        CliError::sim(format!(
            "the compiled model wrote no readable CSV: {}",
            run.stderr.trim()
        ))
    })?;
    if run.exit_code != 0 && run.exit_code != i32::from(EXIT_SIM) {
        return Err(CliError::sim(format!(
            "the compiled model exited with {}: {}",
            run.exit_code,
            run.stderr.trim()
        )));
    }
    // The binary prints the stiffness warning as `bgc sim` does; its time goes into
    // the table, and `bgc sim` prints the line again from there.
    table.stiff_at = run::stiff_at_in(&run.stderr);
    Ok((table, run.summary))
}

/// The effective settings as the generated binary's flags.
fn sim_args(options: &Options, params: &[(String, f64)]) -> Vec<String> {
    let mut args = vec![
        "--t-end".to_string(),
        fmt_number(options.t_end),
        "--rtol".into(),
        fmt_number(options.rtol),
        "--atol".into(),
        fmt_number(options.atol),
        "--solver".into(),
        options.solver.name().into(),
    ];
    if let Some(dt) = options.interval {
        args.extend(["--interval".into(), fmt_number(dt)]);
    }
    if let Some(h) = options.max_step {
        args.extend(["--max-step".into(), fmt_number(h)]);
    }
    for (name, value) in params {
        args.extend(["--param".into(), format!("{name}={}", fmt_number(*value))]);
    }
    args
}

fn cache_dir() -> PathBuf {
    let var = |name| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    var("BGC_CACHE_DIR")
        .or_else(|| var("XDG_CACHE_HOME").map(|d| d.join("bgc")))
        .or_else(|| var("HOME").map(|d| d.join(".cache/bgc")))
        .unwrap_or_else(|| std::env::temp_dir().join("bgc-cache"))
}

/// A `t,<outputs…>` CSV with an optional `# incomplete: <reason> at t = <t>` line.
pub fn parse_csv(text: &str) -> Option<Table> {
    let mut lines = text.lines();
    let columns: Vec<String> = lines.next()?.split(',').map(str::to_string).collect();
    let mut rows = Vec::new();
    let mut incomplete = None;
    for line in lines {
        if let Some(comment) = line.strip_prefix('#') {
            if let Some(rest) = comment.trim().strip_prefix("incomplete:") {
                let (reason, t) = rest.rsplit_once(" at t = ").unwrap_or((rest, "nan"));
                incomplete = Some(Incomplete {
                    reason: reason.trim().to_string(),
                    t: t.trim().parse().unwrap_or(f64::NAN),
                });
            }
            continue;
        }
        let row: Vec<f64> = line
            .split(',')
            .map(|c| c.trim().parse())
            .collect::<Result<_, _>>()
            .ok()?;
        if row.len() != columns.len() {
            return None;
        }
        rows.push(row);
    }
    Some(Table {
        columns,
        rows,
        incomplete,
        stiff_at: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_back_rows_and_the_incomplete_marker() {
        let table =
            parse_csv("t,x\n0,1\n0.5,2.5e-7\n# incomplete: state `c.q` became NaN at t = 0.75\n")
                .unwrap();
        assert_eq!(table.columns, ["t", "x"]);
        assert_eq!(table.rows, vec![vec![0.0, 1.0], vec![0.5, 2.5e-7]]);
        assert_eq!(
            table.incomplete,
            Some(Incomplete {
                reason: "state `c.q` became NaN".into(),
                t: 0.75
            })
        );
        assert!(parse_csv("t,x\n0\n").is_none());
    }

    #[test]
    fn settings_become_flags() {
        let options = Options {
            t_end: 2.0,
            interval: Some(0.1),
            ..Options::default()
        };
        let args = sim_args(&options, &[("k".into(), 300.0)]);
        let joined = args.join(" ");
        assert!(
            joined.starts_with("--t-end 2 --rtol 1e-6 --atol 1e-9 --solver dopri5"),
            "{joined}"
        );
        assert!(joined.ends_with("--interval 0.1 --param k=300"), "{joined}");
    }
}
