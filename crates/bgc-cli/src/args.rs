//! The command line (LANGUAGE.md §8), as clap derive types.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

#[derive(Debug, Parser)]
#[command(
    name = "bgc",
    version,
    about = "Compile and simulate .bg bond-graph models"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// `-o -` means standard output (the Unix convention), the same as no `-o`; without
    /// this a file named `-` would appear.
    pub fn with_dash_as_stdout(mut self) -> Cli {
        let out = match &mut self.command {
            Command::Compile(args) => &mut args.out,
            Command::Sim(args) => &mut args.out,
            Command::Freq(args) => &mut args.out,
            Command::Sweep(args) => &mut args.out,
            Command::Check(_) | Command::Doc(_) | Command::Plot(_) => return self,
        };
        if out.as_deref() == Some(std::path::Path::new("-")) {
            *out = None;
        }
        self
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Parse, resolve, flatten and assign causality; print diagnostics only.
    Check(ModelArgs),
    /// Print the causal equations (default), JSON, a Rust crate, or a Graphviz graph.
    Compile(CompileArgs),
    /// Simulate a model and write its outputs.
    Sim(SimArgs),
    /// Linearized frequency response from a source element to an output.
    Freq(FreqArgs),
    /// Independent runs over a parameter grid, in parallel.
    Sweep(SweepArgs),
    /// List a library's items with their documentation.
    Doc(ModelArgs),
    /// Overlay columns of CSV files (runs, responses, sweeps) in one plot.
    Plot(crate::commands::plot::PlotArgs),
}

/// The model file and where its imports are found.
#[derive(Clone, Debug, Args)]
pub struct ModelArgs {
    /// The `.bg` file.
    pub file: PathBuf,
    /// The model to use when the file holds several.
    #[arg(long)]
    pub model: Option<String>,
    /// A folder searched for imports (repeatable; before `BGC_PATH`).
    #[arg(long = "lib", value_name = "DIR")]
    pub libs: Vec<PathBuf>,
    /// Use the standard library from this folder instead of the built-in one.
    #[arg(long, value_name = "DIR")]
    pub stdlib: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Emit {
    Equations,
    Json,
    Rust,
    Dot,
}

#[derive(Debug, Args)]
pub struct CompileArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[arg(long, value_enum, default_value = "equations")]
    pub emit: Emit,
    /// Output file (for `--emit rust`: the crate's folder). Default (or `-`): stdout.
    #[arg(short = 'o', long = "output", value_name = "PATH")]
    pub out: Option<PathBuf>,
}

/// Solver settings; each overrides the model's `experiment`.
// The numeric flags here and in `FreqArgs` take negative numbers (`--t-end -1`): a run
// may start before t = 0, and a negative tolerance is better refused by the check that
// names it than by clap as "unexpected argument '-1'".
#[derive(Clone, Debug, Default, Args)]
pub struct SolverArgs {
    /// End time [s].
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Output interval [s]; without one, every accepted step is recorded.
    #[arg(long, value_name = "DT", allow_negative_numbers = true)]
    pub interval: Option<f64>,
    /// dopri5, rosenbrock23, radau5 (also `bdf`), rk4, auto.
    #[arg(long, value_name = "S")]
    pub solver: Option<String>,
    #[arg(long, value_name = "R", allow_negative_numbers = true)]
    pub rtol: Option<f64>,
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub atol: Option<f64>,
    #[arg(long, value_name = "H", allow_negative_numbers = true)]
    pub max_step: Option<f64>,
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub max_steps: Option<u64>,
    /// Wall-clock limit per run [s].
    #[arg(long, value_name = "SECS", allow_negative_numbers = true)]
    pub timeout: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// In process: the plans compiled to machine code (Cranelift), or stepped where
    /// the host has no native back end.
    Interp,
    /// The step interpreter only (same results, no machine code).
    Steps,
    /// A generated Rust crate, built with cargo (cached).
    Compiled,
}

#[derive(Debug, Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Override a parameter: `--param ms=300` (repeatable).
    #[arg(long = "param", value_name = "N=V", value_parser = parse_override)]
    pub params: Vec<(String, f64)>,
    /// Output file, CSV or (`.json`) JSON. Default (or `-`): CSV on stdout.
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub out: Option<PathBuf>,
    /// Plot the outputs (PNG or SVG by extension; default `<stem>.png`).
    #[arg(long, value_name = "OUT", num_args = 0..=1)]
    pub plot: Option<Option<PathBuf>>,
    #[arg(long, value_enum, default_value = "interp")]
    pub backend: Backend,
}

#[derive(Debug, Args)]
pub struct FreqArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The source element (or parameter) whose imposed value is the input.
    #[arg(long, value_name = "SOURCE")]
    pub input: String,
    /// The output (or state) whose response is measured.
    #[arg(long, value_name = "NAME")]
    pub output: String,
    /// Lowest frequency [rad/s].
    #[arg(
        long,
        value_name = "W0",
        default_value_t = 0.1,
        allow_negative_numbers = true
    )]
    pub from: f64,
    /// Highest frequency [rad/s].
    #[arg(
        long,
        value_name = "W1",
        default_value_t = 1000.0,
        allow_negative_numbers = true
    )]
    pub to: f64,
    /// Number of log-spaced frequencies.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 200,
        allow_negative_numbers = true
    )]
    pub points: usize,
    #[arg(long = "param", value_name = "N=V", value_parser = parse_override)]
    pub params: Vec<(String, f64)>,
    /// Output CSV `w,magnitude,phase_deg`. Default (or `-`): stdout. (Only `-o`: `--output`
    /// names the response here.)
    #[arg(short = 'o', value_name = "OUT")]
    pub out: Option<PathBuf>,
    #[arg(long, value_name = "OUT", num_args = 0..=1)]
    pub plot: Option<Option<PathBuf>>,
}

#[derive(Debug, Args)]
pub struct SweepArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub solver: SolverArgs,
    /// A grid axis: `--param k=1e4,2e4,4e4` (repeatable; the grid is their product).
    #[arg(long = "param", value_name = "N=V1,V2,…", value_parser = parse_axis, required = true)]
    pub params: Vec<(String, Vec<f64>)>,
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub out: Option<PathBuf>,
    #[arg(long, value_name = "OUT", num_args = 0..=1)]
    pub plot: Option<Option<PathBuf>>,
}

fn parse_number(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("`{text}` is not a finite number"))
    }
}

/// `name=value` → `(name, value)`.
pub fn parse_override(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=VALUE, got `{text}`"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("missing parameter name in `{text}`"));
    }
    Ok((name.to_string(), parse_number(value)?))
}

/// `name=v1,v2,…` → `(name, [v1, v2, …])`.
pub fn parse_axis(text: &str) -> Result<(String, Vec<f64>), String> {
    let (name, values) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=V1,V2,…, got `{text}`"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("missing parameter name in `{text}`"));
    }
    let values = values
        .split(',')
        .map(parse_number)
        .collect::<Result<Vec<_>, _>>()?;
    Ok((name.to_string(), values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_and_axes_parse() {
        assert_eq!(parse_override("ms=300"), Ok(("ms".to_string(), 300.0)));
        assert!(parse_override("ms").is_err());
        assert!(parse_override("=3").is_err());
        assert!(parse_override("k=abc").is_err());
        assert_eq!(
            parse_axis("k=1e4, 2e4,4e4"),
            Ok(("k".to_string(), vec![1e4, 2e4, 4e4]))
        );
        assert!(parse_axis("k=1,,2").is_err());
    }

    #[test]
    fn plot_flag_takes_an_optional_path() {
        let cli = Cli::try_parse_from(["bgc", "sim", "m.bg", "--plot"]).unwrap();
        let Command::Sim(sim) = cli.command else {
            panic!()
        };
        assert_eq!(sim.plot, Some(None));
        let cli = Cli::try_parse_from(["bgc", "sim", "m.bg", "--plot", "x.svg", "--param", "a=2"])
            .unwrap();
        let Command::Sim(sim) = cli.command else {
            panic!()
        };
        assert_eq!(sim.plot, Some(Some(PathBuf::from("x.svg"))));
        assert_eq!(sim.params, vec![("a".to_string(), 2.0)]);
    }

    #[test]
    fn clap_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
