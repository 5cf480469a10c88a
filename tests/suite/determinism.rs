//! Determinism: the same inputs give byte-identical CSV across runs, and across
//! `--backend interp|compiled` with the same solver.
//!
//! The compiled backend builds a Rust crate with cargo (minutes on a cold cache), so
//! its comparison runs only with `BGC_SLOW_TESTS=1`.

use std::path::{Path, PathBuf};

use bgc_cli::args::{Backend, ModelArgs, SimArgs, SolverArgs};
use bgc_cli::commands::sim;
use bgc_compiler::interp::Program;
use bgc_runtime::{Options, SolverKind, simulate};
use bgc_tests::compile::compile_text;
use bgc_tests::generator::{Draw, Shape, model};

/// `bgc sim FILE -o OUT` through the library; the CSV text.
fn sim_csv(file: &Path, out: &Path, backend: Backend, solver: &str) -> String {
    let args = SimArgs {
        model: ModelArgs {
            file: file.to_path_buf(),
            model: None,
            libs: Vec::new(),
            stdlib: None,
        },
        solver: SolverArgs {
            solver: Some(solver.to_string()),
            ..SolverArgs::default()
        },
        params: vec![("r".to_string(), 12.0)],
        out: Some(out.to_path_buf()),
        plot: None,
        backend,
    };
    if let Err(err) = sim::run(&args) {
        panic!("sim failed with exit {}: {:?}", err.code, err.message);
    }
    std::fs::read_to_string(out).unwrap()
}

fn rlc() -> PathBuf {
    Path::new("../models/rlc.bg").to_path_buf()
}

#[test]
fn the_same_model_twice_gives_byte_identical_csv() {
    let dir = tempfile::tempdir().unwrap();
    for solver in ["dopri5", "radau5", "rosenbrock23"] {
        let first = sim_csv(&rlc(), &dir.path().join("a.csv"), Backend::Interp, solver);
        let second = sim_csv(&rlc(), &dir.path().join("b.csv"), Backend::Interp, solver);
        assert!(
            first.lines().count() > 1000,
            "{solver}: {} lines",
            first.lines().count()
        );
        assert!(first == second, "{solver}: two runs differ");
        // The run is right, not only repeatable: the final capacitor voltage of the
        // 1 V step through R = 12 Ω (overridden), L = 0.1 H, C = 1 mF after 0.2 s is
        // 1 − e^{−60·0.2}(cos ωd t + 60/ωd sin ωd t), ωd = sqrt(1e4 − 3600) = 80.
        let last: Vec<f64> = first
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|c| c.parse().unwrap())
            .collect();
        let (a, wd, t) = (60.0_f64, 80.0_f64, 0.2_f64);
        let v_c = 1.0 - (-a * t).exp() * ((wd * t).cos() + a / wd * (wd * t).sin());
        assert_eq!(last[0], 0.2);
        assert!(
            (last[1] - v_c).abs() < 1e-6,
            "{solver}: v_C(0.2) = {} vs {v_c}",
            last[1]
        );
    }
}

/// Generated models, interpreted twice in one process: bit-identical traces, step
/// counts and event lists (nothing depends on hash order or addresses).
#[test]
fn generated_models_repeat_bit_for_bit() {
    let mut compared = 0;
    for seed in 0..20 {
        let generated = model(
            &mut Draw::from_seed(seed),
            Shape {
                passive: seed % 2 == 0,
                max_junctions: 6,
                capsules: true,
            },
        );
        let options = Options {
            t_end: 0.5,
            solver: if seed % 3 == 0 {
                SolverKind::Radau5
            } else {
                SolverKind::Dopri5
            },
            ..Options::default()
        };
        let runs: Vec<_> = (0..2)
            .filter_map(|_| {
                let system = compile_text(&generated.text).system?;
                let mut program = Program::new(&system, &[]).unwrap();
                Some(simulate(&mut program, &options, &mut |_| {}))
            })
            .collect();
        if let [a, b] = runs.as_slice() {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a.t), bits(&b.t), "seed {seed}: times");
            assert_eq!(bits(&a.y), bits(&b.y), "seed {seed}: values");
            assert_eq!(
                (a.stats.steps, a.stats.rhs_evals),
                (b.stats.steps, b.stats.rhs_evals)
            );
            assert_eq!(a.events, b.events);
            compared += 1;
        }
    }
    assert!(compared >= 8, "only {compared} generated models compiled");
}

#[test]
fn interp_and_compiled_backends_give_byte_identical_csv() {
    if std::env::var_os("BGC_SLOW_TESTS").is_none() {
        println!("skipped: set BGC_SLOW_TESTS=1 to build the compiled backend's crate");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for solver in ["dopri5", "radau5"] {
        let interp = sim_csv(&rlc(), &dir.path().join("i.csv"), Backend::Interp, solver);
        let compiled = sim_csv(&rlc(), &dir.path().join("c.csv"), Backend::Compiled, solver);
        assert!(interp.lines().count() > 1000);
        assert!(
            interp == compiled,
            "{solver}: interp and compiled CSV differ"
        );
    }
}
