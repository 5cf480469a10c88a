//! The compiler pipeline up to the equations, from text (embedded standard library,
//! no disk), and the benchmark cases built on it.

use bgc_compiler::interp::{Engine, Program};
use bgc_compiler::{MemoryWorld, causality, equations, frontend, ode};
use bgc_parser::{Diagnostic, Severity, has_errors};
use bgc_runtime::{Options, SolverKind};

use crate::random_state;

/// parse → resolve/flatten → causality → equations; `Err` lists the error messages.
pub fn compile(text: &str) -> Result<ode::System, String> {
    let mut world = MemoryWorld::new();
    let main = world.add_file("main.bg", text);
    let (graph, mut diags) = frontend::lower(&mut world, main, None);
    let graph = graph.ok_or_else(|| errors(&diags))?;
    let (assignment, more) = causality::assign(&graph);
    diags.extend(more);
    let assignment = assignment
        .filter(|_| !has_errors(&diags))
        .ok_or_else(|| errors(&diags))?;
    let (system, more) = equations::generate(&graph, &assignment);
    diags.extend(more);
    system
        .filter(|_| !has_errors(&diags))
        .ok_or_else(|| errors(&diags))
}

fn errors(diags: &[Diagnostic]) -> String {
    let lines: Vec<String> = diags
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .map(|d| format!("{}: {}", d.code, d.message))
        .collect();
    lines.join("\n")
}

/// The interpreter for `sys` with its default parameters, on its default engine
/// (native code where the host allows).
pub fn interpreter(sys: &ode::System) -> Program {
    interpreter_on(sys, Engine::Native)
}

/// The interpreter for `sys` on its step engine (no native code).
pub fn stepper(sys: &ode::System) -> Program {
    interpreter_on(sys, Engine::Steps)
}

fn interpreter_on(sys: &ode::System, engine: Engine) -> Program {
    match Program::with_engine(sys, &[], engine) {
        Ok(program) => program,
        // Without overrides there is nothing to reject.
        Err(err) => panic!("no overrides were given, yet: {err}"),
    }
}

/// Runtime options as `bgc sim FILE` chooses them without flags: the runtime's
/// defaults, then the model's `experiment` (at the params' defaults), with `solver`
/// replacing the model's choice when given.
pub fn options(sys: &ode::System, solver: Option<SolverKind>) -> Options {
    let experiment = bgc_compiler::settings::settings(sys, &[]).expect("no overrides");
    let mut opts = Options::default();
    opts.t0 = experiment.start.unwrap_or(opts.t0);
    opts.t_end = experiment.stop.unwrap_or(opts.t_end);
    opts.interval = experiment.interval;
    opts.rtol = experiment.rtol.unwrap_or(opts.rtol);
    opts.atol = experiment.atol.unwrap_or(opts.atol);
    opts.max_step = experiment.max_step;
    let named = experiment.solver.as_deref().and_then(SolverKind::parse);
    opts.solver = solver.or(named).unwrap_or(opts.solver);
    opts
}

/// A model compared across the three backends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Case {
    QuarterCar,
    Bicycle,
    HydraulicChambers,
    /// The N-cell chain.
    Chain(usize),
}

impl Case {
    /// The cases of the backend comparison (the 1000- and 10 000-cell chains only
    /// when their generated code was built, `BGC_BENCH_BIG_CHAINS=1`).
    pub fn all() -> Vec<Case> {
        let mut cases = vec![
            Case::QuarterCar,
            Case::Bicycle,
            Case::HydraulicChambers,
            Case::Chain(10),
            Case::Chain(100),
        ];
        if cfg!(big_chains) {
            cases.extend([Case::Chain(1_000), Case::Chain(10_000)]);
        }
        cases
    }

    pub fn name(self) -> String {
        match self {
            Case::QuarterCar => "quarter_car".to_string(),
            Case::Bicycle => "bicycle".to_string(),
            Case::HydraulicChambers => "hydraulic_chambers".to_string(),
            Case::Chain(n) => format!("chain_{n}"),
        }
    }

    /// The model's `.bg` text.
    pub fn source(self) -> String {
        match self {
            Case::Chain(n) => crate::chain_model(n),
            other => match crate::model_source(&other.name()) {
                Some(text) => text.to_string(),
                None => panic!("{} is not a bundled model", other.name()),
            },
        }
    }

    /// The case's equations (the bundled models and the chain always compile).
    pub fn system(self) -> ode::System {
        compile(&self.source()).unwrap_or_else(|err| panic!("{}: {err}", self.name()))
    }

    /// A reproducible random state, each entry scaled to the size it reaches in a run,
    /// and a time at which the road bumps (if any) are under the wheels.
    pub fn sample(self, seed: u64) -> (f64, Vec<f64>) {
        match self {
            // [tyre.q, wheel.p, spring.q, body.p]: centimetres, momenta of ~1 m/s.
            Case::QuarterCar => (1.1, random_state(4, seed, |i| [0.01, 20.0, 0.05, 100.0][i])),
            Case::Bicycle => {
                let scale = [200.0, 0.05, 20.0, 0.05, 0.01, 20.0, 0.05, 0.01, 20.0, 0.05];
                (5.1, random_state(10, seed, |i| scale[i]))
            }
            // Volumes giving pressures of ~10 MPa (β/V = 1.5e13 and 1.5e12 Pa/m³).
            Case::HydraulicChambers => (0.5, random_state(2, seed, |i| [1e-6, 1e-5][i])),
            Case::Chain(n) => (0.3, random_state(2 * n, seed, |_| 0.1)),
        }
    }
}
