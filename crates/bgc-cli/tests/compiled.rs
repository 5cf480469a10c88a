//! The compiled backend against the interpreter: `bgc sim --backend compiled` gives
//! the interpreter's CSV byte for byte; every `models/*.bg`, generated into one Cargo
//! workspace and built with one `cargo build --release`, reproduces the in-process
//! interpreter's CSV and step, rejection, evaluation and event counts; and so do
//! seeded random bond graphs (tests/src/generator.rs, issue #7), passive and driven,
//! with capsules, under every solver, set by flags or by an experiment block.
//!
//! The tests print a skip message and pass when `cargo` is not on the PATH. Their
//! builds share one cache folder (and so one target folder) inside cargo's target
//! directory, so `bgc-runtime` is compiled in release once for all of them.

use std::path::{Path, PathBuf};
use std::process::Command;

// bgc-tests depends on bgc-cli, so the generator is included as a file, as the fuzz
// target does, rather than through a dependency that would close a cycle.
#[path = "../../../tests/src/generator.rs"]
#[allow(dead_code)]
mod generator;

use bgc_cli::args::ModelArgs;
use bgc_cli::pipeline;
use bgc_compiler::codegen::{self, RuntimeDep};
use bgc_compiler::interp::Program;
use bgc_compiler::{MemoryWorld, causality, equations, frontend, ode};
use bgc_parser::has_errors;
use bgc_runtime::{Options, SolverKind, Trace, simulate, write_csv};
use generator::{Draw, Shape};

/// Longest simulated time per model in the all-models test: every model still starts,
/// crosses its first events and road inputs, but the run stays short in CI.
const T_END_CAP: f64 = 1.0;

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn cargo_available() -> bool {
    Command::new("cargo")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The cache both tests build in; its `target` folder is the shared target folder.
fn cache_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("bgc-compiled-cache")
}

fn bgc_sim(model: &Path, backend: &str, out: &Path) -> String {
    let result = Command::new(env!("CARGO_BIN_EXE_bgc"))
        .arg("sim")
        .arg(model)
        .args(["--backend", backend, "-o"])
        .arg(out)
        .env("BGC_CACHE_DIR", cache_dir())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
    assert!(
        result.status.success(),
        "bgc sim --backend {backend}: {stderr}"
    );
    stderr
}

#[test]
fn bgc_sim_compiled_writes_the_interpreters_csv() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so the compiled backend cannot build");
        return;
    }
    let model = workspace_root().join("models/mass_spring_damper.bg");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bgc-sim-compiled");
    std::fs::create_dir_all(&dir).unwrap();
    let (out_i, out_c) = (dir.join("interp.csv"), dir.join("compiled.csv"));
    let summary_i = bgc_sim(&model, "interp", &out_i);
    let summary_c = bgc_sim(&model, "compiled", &out_c);
    let (csv_i, csv_c) = (
        std::fs::read_to_string(&out_i).unwrap(),
        std::fs::read_to_string(&out_c).unwrap(),
    );
    // stop = 3 s, interval = 1 ms: a header and 3001 rows from both.
    assert_eq!(
        csv_i.lines().count(),
        3002,
        "{}",
        &csv_i[..200.min(csv_i.len())]
    );
    assert!(
        csv_i == csv_c,
        "the compiled backend's CSV differs from the interpreter's"
    );
    assert_eq!(
        counts(&summary_i),
        counts(&summary_c),
        "{summary_i}\n{summary_c}"
    );
}

/// "N steps (M rejected), K RHS and J Jacobian evaluations, E events, …" as numbers
/// (the wall time, the only number with a decimal point, is left out).
fn counts(summary: &str) -> Vec<u64> {
    let line = summary
        .lines()
        .find(|l| l.contains(" steps ("))
        .unwrap_or_else(|| panic!("no summary line in {summary}"));
    line.split(|c: char| !c.is_ascii_digit() && c != '.')
        .filter(|w| !w.is_empty() && !w.contains('.'))
        .take(5)
        .map(|w| w.parse().unwrap())
        .collect()
}

/// One model, compiled to equations, with the settings both backends run: the
/// interpreter is given `options`, the generated binary `args`.
struct Case {
    name: String,
    system: ode::System,
    options: Options,
    args: Vec<String>,
}

fn example_models() -> Vec<Case> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(workspace_root().join("models"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bg"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 15,
        "expected the 15 example models, found {files:?}"
    );
    files.into_iter().map(|file| file_case(&file)).collect()
}

/// The model of `file`, run with its experiment settings (the end time capped).
fn file_case(file: &Path) -> Case {
    let name = file.file_stem().unwrap().to_string_lossy().into_owned();
    let args = ModelArgs {
        file: file.to_path_buf(),
        model: None,
        libs: Vec::new(),
        stdlib: None,
    };
    let (_, _, system) = pipeline::build(&args)
        .unwrap_or_else(|e| panic!("{}: does not compile: {e:?}", file.display()));
    let options = experiment_options(&system);
    Case {
        name,
        system,
        args: flags(&options),
        options,
    }
}

/// The model's experiment settings (as `bgc sim` reads them), with the end time capped.
fn experiment_options(system: &ode::System) -> Options {
    let experiment = bgc_compiler::settings::settings(system, &[]).expect("no overrides");
    let mut opts = Options::default();
    opts.t0 = experiment.start.unwrap_or(opts.t0);
    opts.t_end = experiment.stop.unwrap_or(opts.t_end).min(T_END_CAP);
    opts.interval = experiment.interval;
    opts.rtol = experiment.rtol.unwrap_or(opts.rtol);
    opts.atol = experiment.atol.unwrap_or(opts.atol);
    opts.max_step = experiment.max_step;
    if let Some(name) = &experiment.solver {
        opts.solver = SolverKind::parse(name).unwrap();
    }
    opts
}

/// The same settings as the generated binary's flags (Rust's `Display` of an `f64`
/// round-trips exactly).
fn flags(opts: &Options) -> Vec<String> {
    let mut args = vec![
        "--t-end".to_string(),
        opts.t_end.to_string(),
        "--rtol".into(),
        opts.rtol.to_string(),
        "--atol".into(),
        opts.atol.to_string(),
        "--solver".into(),
        opts.solver.name().into(),
    ];
    if let Some(dt) = opts.interval {
        args.extend(["--interval".into(), dt.to_string()]);
    }
    if let Some(h) = opts.max_step {
        args.extend(["--max-step".into(), h.to_string()]);
    }
    args
}

fn interpreted(case: &Case) -> (String, Trace) {
    let mut program = Program::new(&case.system, &[]).unwrap();
    let trace = simulate(&mut program, &case.options, &mut |_| {});
    let names: Vec<&str> = program.output_names().iter().map(String::as_str).collect();
    let mut csv = Vec::new();
    write_csv(&mut csv, &names, &trace).unwrap();
    (String::from_utf8(csv).unwrap(), trace)
}

fn package(case: &Case) -> String {
    format!("bgc-model-{}", case.name.replace('_', "-"))
}

/// Write every model's crate as a member of one workspace and build them all with one
/// release build. Dependencies resolve as `bgc sim --backend compiled` resolves them,
/// so both tests reuse the same compiled `bgc-runtime`.
fn build_workspace(cases: &[Case], root: &Path, target: &Path) {
    let runtime = std::fs::canonicalize(workspace_root().join("crates/bgc-runtime")).unwrap();
    let mut members = Vec::new();
    for case in cases {
        let opts = codegen::Options {
            runtime: RuntimeDep::Path(runtime.clone()),
            crate_name: package(case),
        };
        for (path, text) in &codegen::emit(&case.system, &opts).files {
            // Each generated crate declares itself a workspace root so it builds
            // anywhere; here it is a member of the shared workspace instead.
            let text = text.replace("\n[workspace]\n", "\n");
            let path = root.join(&case.name).join(path);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, text).unwrap();
        }
        members.push(format!("{:?}", case.name));
    }
    let manifest = format!(
        "[workspace]\nresolver = \"2\"\nmembers = [{}]\n",
        members.join(", ")
    );
    std::fs::write(root.join("Cargo.toml"), manifest).unwrap();
    let output = Command::new("cargo")
        .args([
            "build",
            "--release",
            "--quiet",
            "--workspace",
            "--manifest-path",
        ])
        .arg(root.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", target)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "the generated workspace does not build:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn every_example_model_compiled_matches_the_interpreter() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so generated crates cannot be built");
        return;
    }
    let cases = example_models();
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("compiled-models");
    let target = cache_dir().join("target");
    build_workspace(&cases, &root, &target);
    for case in &cases {
        let trace = compare_backends(case, &root, &target);
        let what = &case.name;
        assert!(trace.status.is_ok(), "{what}: {:?}", trace.status);
        assert!(trace.stats.steps > 0, "{what}: no steps taken");
    }
}

/// `floor` and `ceil` of values that change, held between the events where their
/// argument reaches an integer (`ode::Held`): the generated code refreshes them
/// as the interpreter does, so the staircase, the discharge and the relay (which
/// slides) of tests/data/switching give the same CSV and counts from both, under an
/// explicit and an implicit solver, over the whole run.
#[test]
fn held_floor_and_ceil_compiled_match_the_interpreter() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so generated crates cannot be built");
        return;
    }
    let mut cases = Vec::new();
    for model in ["floor_staircase", "ceil_discharge", "floor_relay"] {
        let file = workspace_root().join(format!("tests/data/switching/{model}.bg"));
        for solver in [SolverKind::Dopri5, SolverKind::Radau5] {
            let mut case = file_case(&file);
            assert_eq!(
                case.system.helds.len(),
                1 + usize::from(model == "ceil_discharge")
            );
            let stop = bgc_compiler::settings::settings(&case.system, &[])
                .unwrap()
                .stop;
            case.options.t_end = stop.expect("an experiment stop");
            case.options.solver = solver;
            case.args = flags(&case.options);
            case.name = format!("{model}_{}", solver.name());
            cases.push(case);
        }
    }
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("compiled-held");
    let target = cache_dir().join("target");
    build_workspace(&cases, &root, &target);
    for case in &cases {
        let trace = compare_backends(case, &root, &target);
        assert!(trace.status.is_ok(), "{}: {:?}", case.name, trace.status);
        if case.name.starts_with("floor_relay") {
            // Chatters into a slide on q = 1 from t = 0.5 to the end.
            assert!(
                trace.stats.sliding_time > 1.4,
                "{}: {:?}",
                case.name,
                trace.stats
            );
        } else {
            assert_eq!(trace.events.len(), 4, "{}: {:?}", case.name, trace.events);
        }
    }
}

/// Run `case`'s generated binary and the interpreter: the same exit (0, or 3 when the
/// run stops early), the same CSV and the same counts. Returns the interpreter's trace.
fn compare_backends(case: &Case, root: &Path, target: &Path) -> Trace {
    let what = &case.name;
    let out = root.join(format!("{what}.csv"));
    let binary = target.join("release").join(package(case));
    let result = Command::new(&binary)
        .args(&case.args)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    let (csv_i, trace) = interpreted(case);
    let expected_code = if trace.status.is_ok() { 0 } else { 3 };
    assert_eq!(
        result.status.code(),
        Some(expected_code),
        "{what}: interpreter {:?}, binary: {stderr}",
        trace.status
    );
    let csv_c = std::fs::read_to_string(&out).unwrap();
    compare(&csv_i, &csv_c, what);
    let s = &trace.stats;
    let expected = [s.steps, s.rejected, s.rhs_evals, s.jacobian_evals, s.events];
    assert_eq!(counts(&stderr), expected, "{what}: {stderr}");
    // The same stiffness warning (or none), at the same time to the bit.
    assert_eq!(
        bgc_cli::run::stiff_at_in(&stderr).map(f64::to_bits),
        s.costly_stiffness().map(f64::to_bits),
        "{what}: {stderr}"
    );
    trace
}

/// Equal headers and row counts, and every value equal to 1e-12 relative; then, since
/// both backends evaluate the same operations in the same order, equal bits.
fn compare(csv_i: &str, csv_c: &str, what: &str) {
    let (rows_i, rows_c): (Vec<&str>, Vec<&str>) =
        (csv_i.lines().collect(), csv_c.lines().collect());
    assert_eq!(rows_i[0], rows_c[0], "{what}: headers differ");
    assert_eq!(rows_i.len(), rows_c.len(), "{what}: row counts differ");
    for (row, (ri, rc)) in rows_i.iter().zip(&rows_c).enumerate().skip(1) {
        for (col, (a, b)) in ri.split(',').zip(rc.split(',')).enumerate() {
            let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
            let close = (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
            assert!(
                a.to_bits() == b.to_bits() || close,
                "{what}: row {row} column {col}: {a} vs {b}"
            );
        }
    }
    assert!(
        csv_i == csv_c,
        "{what}: values agree to 1e-12 but not byte for byte"
    );
}

/// Random models drawn for the random-model property: with the example models they
/// share one release build; 24 keep this test near a minute on a loaded 2-core machine.
const RANDOM_MODELS: u64 = 24;

/// Of the random models, at least this many must compile (here 2/3 of them), so the
/// property cannot pass by testing nothing.
const RANDOM_MUST_COMPILE: usize = 16;

const SOLVERS: [SolverKind; 5] = [
    SolverKind::Dopri5,
    SolverKind::Rosenbrock23,
    SolverKind::Radau5,
    SolverKind::Rk4,
    SolverKind::Auto,
];

/// parse → resolve/flatten → causality → equations on a generated text; `None` when a
/// stage reports an error (a legitimate rejection, e.g. two flow sources on a
/// 1-junction).
fn compile_text(text: &str) -> Option<ode::System> {
    let mut world = MemoryWorld::new();
    let main = world.add_file("random.bg", text);
    let (graph, diags) = frontend::lower(&mut world, main, None);
    let graph = graph.filter(|_| !has_errors(&diags))?;
    let (assignment, diags) = causality::assign(&graph);
    let assignment = assignment.filter(|_| !has_errors(&diags))?;
    let (system, diags) = equations::generate(&graph, &assignment);
    system.filter(|_| !has_errors(&diags))
}

/// Settings for random model `i`, cycling so that every solver meets passive and
/// driven models, output on a grid and at every step, and two tolerances.
fn random_options(i: u64) -> Options {
    let solver = SOLVERS[(i % 5) as usize];
    let loose = (i / 5).is_multiple_of(2);
    Options {
        t_end: 1.0,
        interval: (!i.is_multiple_of(3)).then_some(0.01),
        rtol: if loose { 1e-6 } else { 1e-8 },
        atol: if loose { 1e-9 } else { 1e-11 },
        // RK4 steps at `max_step`; the others are merely capped by it.
        max_step: (solver == SolverKind::Rk4 || i % 4 == 1).then_some(0.005),
        solver,
        ..Options::default()
    }
}

/// `opts` as the model's own `experiment { … }` block, so the binary runs with no
/// flags and both backends read the settings from the compiled model.
fn experiment_block(opts: &Options) -> String {
    let mut block = format!(
        "experiment {{ stop = {} [s]; solver = \"{}\"; tolerance = {}; atol = {};",
        opts.t_end,
        opts.solver.name(),
        opts.rtol,
        opts.atol
    );
    if let Some(dt) = opts.interval {
        block.push_str(&format!(" interval = {dt} [s];"));
    }
    if let Some(h) = opts.max_step {
        block.push_str(&format!(" max_step = {h} [s];"));
    }
    block + " }"
}

/// The generated text of random model `i`, its settings in an experiment block for
/// every other model, and the case when it compiles.
fn random_case(i: u64, root: &Path) -> Option<Case> {
    let shape = Shape {
        passive: i.is_multiple_of(2),
        max_junctions: 2 + (i % 5) as usize,
        capsules: i % 6 != 5,
    };
    let mut text = generator::model(&mut Draw::from_seed(i), shape).text;
    let mut options = random_options(i);
    let in_block = (i / 2).is_multiple_of(2);
    if in_block {
        let end = text.trim_end().strip_suffix('}').unwrap().len();
        text.insert_str(end, &format!("    {}\n", experiment_block(&options)));
    }
    let name = format!("random_{i:02}");
    std::fs::create_dir_all(root).unwrap();
    std::fs::write(root.join(format!("{name}.bg")), &text).unwrap();
    let system = compile_text(&text)?;
    let args = if in_block {
        // What `bgc sim` would run: the block, read back from the compiled model.
        options = experiment_options(&system);
        assert_eq!(options.solver, random_options(i).solver, "{name}:\n{text}");
        Vec::new()
    } else {
        flags(&options)
    };
    Some(Case {
        name,
        system,
        options,
        args,
    })
}

#[test]
fn random_models_compiled_match_the_interpreter() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so generated crates cannot be built");
        return;
    }
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("compiled-random");
    let cases: Vec<Case> = (0..RANDOM_MODELS)
        .filter_map(|i| random_case(i, &root))
        .collect();
    assert!(
        cases.len() >= RANDOM_MUST_COMPILE,
        "only {} of {RANDOM_MODELS} random models compile",
        cases.len()
    );
    let with_capsules = cases
        .iter()
        .filter(|c| {
            let text = std::fs::read_to_string(root.join(format!("{}.bg", c.name))).unwrap();
            text.contains("\ncapsule ")
        })
        .count();
    let with_states = cases.iter().filter(|c| !c.system.states.is_empty()).count();
    assert!(
        with_capsules >= 4 && with_states * 3 >= cases.len() * 2,
        "{with_capsules} compiled models use a capsule, {with_states} have states"
    );
    let target = cache_dir().join("target");
    build_workspace(&cases, &root, &target);
    let mut finished = 0;
    for case in &cases {
        let trace = compare_backends(case, &root, &target);
        finished += usize::from(trace.status.is_ok());
    }
    println!(
        "{} of {RANDOM_MODELS} random models compiled ({with_capsules} with capsules, \
         {with_states} with states), {finished} ran to the end; both backends agree on all",
        cases.len()
    );
    assert!(
        finished * 3 >= cases.len() * 2,
        "only {finished} of {} random runs reach the end",
        cases.len()
    );
}

/// `bgc sim --backend compiled` names a Newton failure as the interpreter does (issue
/// #7): the flow 0.5 + t is imposed on a damper whose law f = exp(−(e − 1)²) never
/// exceeds 1, so the loop in `damper.e` has a root until t = 0.5 and none after. Both
/// backends exit 3 naming the loop, not the NaN it leaves, at the same time, and write
/// the same CSV, marker line included.
#[test]
fn a_newton_failure_in_the_compiled_backend_names_its_loop() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so the compiled backend cannot build");
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bgc-sim-compiled-newton");
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("no_root.bg");
    let text = "model NoRoot {\n    MSf drive (f = 0.5 + t);\n    1 j;\n    R damper { f = exp(-(e - 1)*(e - 1)) };\n    C spring (k = 1);\n    drive -> j; j -> damper; j -> spring;\n    output force = damper.e;\n    experiment { stop = 1 [s]; interval = 0.01; }\n}\n";
    std::fs::write(&model, text).unwrap();
    let run = |backend: &str| {
        let out = dir.join(format!("{backend}.csv"));
        let result = Command::new(env!("CARGO_BIN_EXE_bgc"))
            .arg("sim")
            .arg(&model)
            .args(["--backend", backend, "-o"])
            .arg(&out)
            .env("BGC_CACHE_DIR", cache_dir())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
        (
            result.status.code(),
            stderr,
            std::fs::read_to_string(&out).unwrap(),
        )
    };
    let (code_i, stderr_i, csv_i) = run("interp");
    let (code_c, stderr_c, csv_c) = run("compiled");
    assert_eq!(code_i, Some(3), "interpreter: {stderr_i}");
    assert_eq!(code_c, Some(3), "compiled: {stderr_c}");
    let stop = |stderr: &str| -> f64 {
        let rest = stderr
            .split("stopped at t = ")
            .nth(1)
            .unwrap_or_else(|| panic!("no stop time in {stderr}"));
        rest.split(':').next().unwrap().trim().parse().unwrap()
    };
    let t = stop(&stderr_c);
    assert!((0.49..=0.51).contains(&t), "stopped at {t}: {stderr_c}");
    assert_eq!(
        t.to_bits(),
        stop(&stderr_i).to_bits(),
        "{stderr_i}\n{stderr_c}"
    );
    for (what, stderr) in [("interpreter", &stderr_i), ("compiled", &stderr_c)] {
        assert!(
            stderr.contains("the algebraic loop in `damper.e`") && !stderr.contains("NaN"),
            "{what}: {stderr}"
        );
    }
    let marker = csv_c.lines().last().unwrap();
    assert!(
        marker.starts_with("# incomplete: the algebraic loop in `damper.e`")
            && marker.ends_with(&format!(" at t = {t}")),
        "{marker}"
    );
    // 0, 0.01, …, 0.49 at least: the run got to the root's end before stopping.
    assert!(csv_c.lines().count() >= 52, "{csv_c}");
    assert!(csv_i == csv_c, "the CSVs differ:\n{csv_i}\n---\n{csv_c}");
}

#[test]
fn compiled_experiment_settings_follow_param_overrides() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so the compiled backend cannot build");
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bgc-compiled-settings");
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("ramp.bg");
    // q(t) = t; `stop = T2 = 2·T`, `interval = T/100`.
    let text = "model Ramp {\n    param T = 2;\n    param T2 = 2*T;\n    Sf src (f = 1);\n    C tank (c = 1);\n    src -> tank;\n    output q = tank.q;\n    experiment { stop = T2; interval = T/100; tolerance = 1e-10; }\n}\n";
    std::fs::write(&model, text).unwrap();
    let times = |csv: &str| -> Vec<f64> {
        (csv.lines().skip(1))
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect()
    };
    // With T = 3: to t = 6 every 0.03, so 201 rows; the same from both backends.
    let mut csvs = Vec::new();
    for backend in ["interp", "compiled"] {
        let out = dir.join(format!("{backend}.csv"));
        let result = Command::new(env!("CARGO_BIN_EXE_bgc"))
            .arg("sim")
            .arg(&model)
            .args(["--param", "T=3", "--backend", backend, "-o"])
            .arg(&out)
            .env("BGC_CACHE_DIR", cache_dir())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(0), "{backend}: {stderr}");
        let csv = std::fs::read_to_string(&out).unwrap();
        let t = times(&csv);
        assert_eq!(t.len(), 201, "{backend}: {csv}");
        assert_eq!(t[200], 6.0, "{backend}");
        assert!((t[1] - 0.03).abs() < 1e-15, "{backend}: {}", t[1]);
        csvs.push(csv);
    }
    assert!(csvs[0] == csvs[1], "the backends' CSVs differ");
    // The generated binary on its own, given only `--param`: it evaluates the block
    // after the override itself (T = 0.5: to t = T2 = 1 every 0.005, 201 rows).
    let system = compile_text(text).expect("the ramp compiles");
    let runtime = workspace_root().join("crates/bgc-runtime");
    let args = ["--param", "T=0.5"].map(String::from);
    let run = bgc_cli::compiled::run_compiled(&system, &args, &cache_dir(), &runtime).unwrap();
    assert_eq!(run.exit_code, 0, "{}", run.stderr);
    let t = times(&run.csv);
    assert_eq!((t.len(), t[200]), (201, 1.0), "{}", run.csv);
    // A stop made non-positive by the override is the binary's usage error.
    let args = ["--param", "T=-1"].map(String::from);
    let run = bgc_cli::compiled::run_compiled(&system, &args, &cache_dir(), &runtime).unwrap();
    assert_eq!(run.exit_code, 2, "{}", run.stderr);
    assert!(
        run.stderr
            .contains("the end time (-2) must be after the start time (0)"),
        "{}",
        run.stderr
    );
}
