//! The compiled backend on the real example models: `bgc sim --backend compiled`
//! gives the interpreter's CSV byte for byte, and every `models/*.bg`, generated into
//! one Cargo workspace and built with one `cargo build --release`, reproduces the
//! in-process interpreter's CSV and step, rejection, evaluation and event counts.
//!
//! Both tests print a skip message and pass when `cargo` is not on the PATH. Their
//! builds share one cache folder (and so one target folder) inside cargo's target
//! directory, so `bgc-runtime` is compiled in release once for both.

use std::path::{Path, PathBuf};
use std::process::Command;

use bgc_cli::args::ModelArgs;
use bgc_cli::pipeline;
use bgc_compiler::codegen::{self, RuntimeDep};
use bgc_compiler::interp::Program;
use bgc_compiler::ode;
use bgc_runtime::{Options, SolverKind, Trace, simulate, write_csv};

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

/// One example model, compiled to equations, with the settings both backends run.
struct Case {
    name: String,
    system: ode::System,
    options: Options,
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
    files
        .into_iter()
        .map(|file| {
            let name = file.file_stem().unwrap().to_string_lossy().into_owned();
            let args = ModelArgs {
                file: file.clone(),
                model: None,
                libs: Vec::new(),
                stdlib: None,
            };
            let (_, _, system) = pipeline::build(&args)
                .unwrap_or_else(|e| panic!("{}: does not compile: {e:?}", file.display()));
            let options = experiment_options(&system.experiment);
            Case {
                name,
                system,
                options,
            }
        })
        .collect()
}

/// The model's experiment settings (as `bgc sim` reads them), with the end time capped.
fn experiment_options(experiment: &ode::Experiment) -> Options {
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
        let what = &case.name;
        let out = root.join(format!("{what}.csv"));
        let binary = target.join("release").join(package(case));
        let result = Command::new(&binary)
            .args(flags(&case.options))
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(result.status.success(), "{what}: {stderr}");
        let (csv_i, trace) = interpreted(case);
        assert!(trace.status.is_ok(), "{what}: {:?}", trace.status);
        let csv_c = std::fs::read_to_string(&out).unwrap();
        compare(&csv_i, &csv_c, what);
        let s = &trace.stats;
        let expected = [s.steps, s.rejected, s.rhs_evals, s.jacobian_evals, s.events];
        assert_eq!(counts(&stderr), expected, "{what}: {stderr}");
        assert!(s.steps > 0, "{what}: no steps taken");
    }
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
