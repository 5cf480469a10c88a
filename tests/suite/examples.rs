//! Every bundled model, the README's example and every standard-library file compile
//! with no errors, and every model simulates its own experiment to the end.

use std::path::{Path, PathBuf};

use bgc_cli::args::{ModelArgs, SolverArgs};
use bgc_cli::pipeline::{Session, build_from};
use bgc_compiler::interp::Program;
use bgc_parser::{Diagnostic, has_errors};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

fn bg_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("folder exists")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "bg"))
        .collect();
    files.sort();
    files
}

fn model_args(file: &Path) -> ModelArgs {
    ModelArgs {
        file: file.to_path_buf(),
        model: None,
        libs: Vec::new(),
        stdlib: None,
    }
}

/// Compile a file to equations; panics with the rendered diagnostics on errors.
fn compile(file: &Path) -> (bgc_compiler::ode::System, Vec<Diagnostic>) {
    let mut session = Session::open(&model_args(file)).expect("file opens");
    let built = build_from(&mut session, None, |_| Ok(())).expect("no usage error");
    let rendered = bgc_cli::render::to_string(session.world.sources(), &session.diags);
    assert!(
        !has_errors(&session.diags),
        "{} does not compile:\n{rendered}",
        file.display()
    );
    let (_, system) = built.expect("a system when there are no errors");
    (system, session.diags)
}

#[test]
fn every_model_and_the_readme_example_compile_without_errors() {
    let mut files = bg_files(&root().join("models"));
    assert!(files.len() >= 10, "only {} models", files.len());
    files.push(root().join("tests/data/examples/readme_quarter_car.bg"));
    for file in &files {
        let (system, _) = compile(file);
        assert!(
            !system.states.is_empty(),
            "{} has no states",
            file.display()
        );
    }
}

#[test]
fn every_stdlib_file_checks_as_a_library_with_no_diagnostics() {
    let files = bg_files(&root().join("stdlib"));
    assert!(files.len() >= 6, "only {} stdlib files", files.len());
    for file in &files {
        let checked = bgc_tests::compile::check_file(file);
        assert!(
            checked.diags.is_empty(),
            "{}:\n{}",
            file.display(),
            checked.rendered
        );
    }
}

#[test]
fn every_model_simulates_its_experiment_to_the_end() {
    let files = bg_files(&root().join("models"));
    let failures: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = files
            .iter()
            .map(|file| {
                scope.spawn(move || {
                    let (system, _) = compile(file);
                    let mut program = Program::new(&system, &[]).expect("no overrides");
                    let options = bgc_cli::run::options(program.settings(), &no_flags())
                        .expect("the model's experiment is valid");
                    let trace = bgc_runtime::simulate(&mut program, &options, &mut |_| {});
                    match &trace.status {
                        Ok(()) if trace.t.last() == Some(&options.t_end) => None,
                        Ok(()) => {
                            Some(format!("{}: ended at {:?}", file.display(), trace.t.last()))
                        }
                        Err(e) => Some(format!("{}: {e}", file.display())),
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .filter_map(|h| h.join().expect("no panic"))
            .collect()
    });
    assert!(failures.is_empty(), "runs that failed: {failures:#?}");
}

fn no_flags() -> SolverArgs {
    SolverArgs {
        t_end: None,
        interval: None,
        solver: None,
        rtol: None,
        atol: None,
        max_step: None,
        max_steps: None,
        timeout: None,
    }
}
