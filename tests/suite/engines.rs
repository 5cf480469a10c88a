//! The interpreter's two engines agree bit for bit: every bundled model, every test
//! model and seeded random bond graphs simulate to the same rows, events and solver
//! statistics on native code as on the step interpreter; and native code is what the
//! default engine runs on the hosts Cranelift supports.

use std::path::Path;

use bgc_cli::args::SolverArgs;
use bgc_cli::run;
use bgc_compiler::interp::{Engine, Program};
use bgc_compiler::ode;
use bgc_runtime::Trace;
use bgc_tests::compile::compile_text;
use bgc_tests::generator::{self, Draw, Shape};

use crate::closed_form::build_model;

/// Whether this host has a Cranelift back end (the platforms CI and users run on).
const NATIVE_HOST: bool = cfg!(any(target_arch = "x86_64", target_arch = "aarch64"));

fn run_on(system: &ode::System, engine: Engine) -> (Trace, Engine) {
    let mut program = Program::with_engine(system, &[], engine).expect("no overrides");
    let options =
        run::options(program.settings(), &SolverArgs::default()).expect("valid solver settings");
    let trace = bgc_runtime::simulate(&mut program, &options, &mut |_| {});
    (trace, program.engine())
}

/// Both engines' runs of `system`, which must be the same to the bit.
fn assert_same(what: &str, system: &ode::System) {
    let (native, engine) = run_on(system, Engine::Native);
    let (steps, stepped) = run_on(system, Engine::Steps);
    assert_eq!(stepped, Engine::Steps, "{what}");
    if NATIVE_HOST {
        assert_eq!(engine, Engine::Native, "{what}: no native code was built");
    }
    let counts = |t: &Trace| bgc_runtime::Stats {
        wall_time: Default::default(),
        ..t.stats.clone()
    };
    assert_eq!(counts(&native), counts(&steps), "{what}: solver statistics");
    assert_eq!(
        format!("{:?}", native.status),
        format!("{:?}", steps.status),
        "{what}"
    );
    assert_eq!(native.events.len(), steps.events.len(), "{what}: events");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&native.t), bits(&steps.t), "{what}: output times");
    assert_eq!(bits(&native.y), bits(&steps.y), "{what}: outputs");
    assert!(!native.t.is_empty(), "{what}: no rows");
}

fn bg_files(folder: &Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(folder)
        .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "bg"))
        .collect();
    files.sort();
    files
}

#[test]
fn bundled_and_test_models_agree_on_both_engines() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut count = 0;
    for folder in [
        "models",
        "tests/data/examples",
        "tests/data/switching",
        "tests/data/thesis",
    ] {
        for path in bg_files(&root.join(folder)) {
            let relative = format!("{folder}/{}", path.file_name().unwrap().to_string_lossy());
            assert_same(&relative, &build_model(&relative));
            count += 1;
        }
    }
    assert!(count >= 20, "only {count} models found");
}

#[test]
fn random_bond_graphs_agree_on_both_engines() {
    let mut compared = 0;
    for seed in 0..40 {
        let shape = Shape {
            passive: seed % 3 == 0,
            max_junctions: 2 + seed as usize % 7,
            capsules: seed % 2 == 1,
        };
        let text = generator::model(&mut Draw::from_seed(seed), shape).text;
        let Some(system) = compile_text(&text).system else {
            continue;
        };
        assert_same(&format!("seed {seed}"), &system);
        compared += 1;
    }
    assert!(
        compared >= 20,
        "only {compared} of 40 generated models compiled"
    );
}

/// NaN through every comparison, logic operator, select and min/max: the native
/// code must take Rust's meaning (only `!=` holds for NaN, a NaN condition selects
/// the `then` arm, `min`/`max` ignore a NaN), as the step interpreter does.
#[test]
fn nan_takes_the_same_branches_on_both_engines() {
    // `sqrt(-1 - t)` is NaN at run time (a value of `t`, so nothing folds it away).
    let text = "model Nan {
        C c (k = 1);
        Se s (e = 1);
        R r (r = 1);
        1 j;
        s -> j; j -> c; j -> r;
        output lt = if sqrt(-1 - t) < 1 then 1 else 2;
        output ge = if sqrt(-1 - t) >= 1 then 1 else 2;
        output ne = if sqrt(-1 - t) == sqrt(-1 - t) then 1 else 2;
        output cond = if sqrt(-1 - t) then 1 else 2;
        output both = if sqrt(-1 - t) and 1 then 1 else 2;
        output either = if sqrt(-1 - t) or 0 then 1 else 2;
        output negated = if not sqrt(-1 - t) then 1 else 2;
        output low = min(sqrt(-1 - t), 3) + max(sqrt(-1 - t), -3);
        output q = c.q;
        experiment { stop = 0.5; interval = 0.25; }
    }";
    let compiled = compile_text(text);
    let system = compiled
        .system
        .unwrap_or_else(|| panic!("{:?}", compiled.diags));
    assert_same("nan model", &system);
    let (trace, _) = run_on(&system, Engine::Native);
    // By Rust's rules, derived by hand: NaN < 1 and NaN >= 1 are false, NaN == NaN
    // is false, NaN as a condition is true (nonzero), NaN and 1 is true, NaN or 0 is
    // true, not NaN is false; min(NaN, 3) + max(NaN, -3) = 3 - 3 = 0.
    assert_eq!(&trace.y[..8], &[2.0, 2.0, 2.0, 1.0, 1.0, 1.0, 2.0, 0.0]);
}

/// Chains long enough for range loops (more than 16 cells: loops of four pairs, with
/// odd elements left over) and for the states and results to be copied outside the
/// compiled code (more than 64).
#[test]
fn chains_agree_on_both_engines() {
    for n in [17, 21, 40, 101] {
        let compiled = compile_text(&bgc_tests::chain_model(n));
        let system = compiled
            .system
            .unwrap_or_else(|| panic!("{:?}", compiled.diags));
        assert_same(&format!("chain of {n}"), &system);
    }
}

/// A program copied with other overrides (a sweep's grid points) runs as one built
/// with them from the start, to the bit, and keeps its native code; settings that
/// follow a param (`stop`) follow it in the copy too.
#[test]
fn a_program_with_other_overrides_is_a_program_built_with_them() {
    let text = "model M {
        param k = 4; param stop_at = 1;
        I m (m = 1); C s (k = k); R d (r = 0.1); Se f (e = 1);
        1 v; f -> v; v -> m; v -> s; v -> d;
        output x = s.q;
        experiment { stop = stop_at; interval = 0.125; }
    }";
    let compiled = compile_text(text);
    let system = compiled
        .system
        .unwrap_or_else(|| panic!("{:?}", compiled.diags));
    let base = Program::new(&system, &[]).expect("no overrides");
    let point = [("k".to_string(), 9.0), ("stop_at".to_string(), 2.0)];
    let copied = base
        .with_overrides(&system, &point)
        .expect("valid overrides");
    let fresh = Program::new(&system, &point).expect("valid overrides");
    assert_eq!(copied.engine(), base.engine());
    assert_eq!(copied.settings(), fresh.settings());
    let run = |mut p: Program| {
        let options = run::options(p.settings(), &SolverArgs::default()).expect("valid");
        bgc_runtime::simulate(&mut p, &options, &mut |_| {})
    };
    let (a, b) = (run(copied), run(fresh));
    assert_eq!(a.t, b.t);
    assert_eq!(a.y, b.y);
    // k = 9 and stop = 2: 17 rows. m x'' + r x' + k x = e from rest, by hand:
    // x(t) = (e/k)(1 - exp(-ζωt)(cos ω_d t + ζω/ω_d sin ω_d t)), ω = 3, ζ = r/(2√(km))
    // = 1/60, ω_d = ω√(1 - ζ²); x(2) = 0.0150710460.
    assert_eq!(a.t.len(), 17);
    assert!((a.y[16] - 0.015_071_046).abs() < 1e-6, "{}", a.y[16]);
    // An unknown name is refused by the copy as by a fresh build.
    let wrong = [("nope".to_string(), 1.0)];
    assert_eq!(
        base.with_overrides(&system, &wrong).err(),
        Program::new(&system, &wrong).err()
    );
}
