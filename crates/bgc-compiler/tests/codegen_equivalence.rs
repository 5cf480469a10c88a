//! The acceptance test of the code generator: generated crates for several systems
//! (one with hostile names and every operation) build in release, run, and give the
//! interpreter's results with the same solver settings: the same CSV text (so the same
//! bits), the same step and event counts.
//!
//! Skipped, with a message, when `cargo` is not on the PATH.

mod interp_support;

use std::path::{Path, PathBuf};
use std::process::Command;

use bgc_compiler::codegen::{self, RuntimeDep};
use bgc_compiler::interp::Program;
use bgc_compiler::ode::Node;
use bgc_compiler::ode::{self, BinOp, CmpOp, Func, NodeId, UnOp};
use bgc_runtime::{Options, SolverKind, Trace, simulate, write_csv};
use interp_support::{Builder, cubic_loop, linear_loop, oscillator, switched};

/// Names that break naive code generation, and every operation the lowering knows.
fn hostile() -> ode::System {
    let mut b = Builder::new("Hostile */ \"model\"\n#");
    let p_self = b.param_c("self", 0.7);
    let p_big = b.param_c("Self", 1.3);
    let two = b.c(2.0);
    let doubled = b.mul(p_self, two);
    let derived = b.param("r#type.k", doubled, false);
    let (one, zero) = (b.c(1.0), b.c(0.0));
    let x = b.state("fn", one);
    let y = b.state("r#type", zero);
    let t = b.time();
    let (ab, ab_n) = b.var("a.b");
    let sx = b.call1(Func::Sin, x);
    let sx_big = b.mul(sx, p_big);
    let ct = b.call1(Func::Cos, t);
    let v_ab = b.add(sx_big, ct);
    b.assign(ab, v_ab);
    let (a_b, a_b_n) = b.var("a__b");
    let xx = b.mul(x, x);
    let v_a_b = b.sub(y, xx);
    b.assign(a_b, v_a_b);
    let half = b.c(0.5);
    let above = b.relation(CmpOp::Gt, x, half, None);
    let x_self = b.mul(x, p_self);
    let nx = b.neg(x_self);
    let tenth = b.c(0.1);
    let st = b.call1(Func::Sin, t);
    let kick = b.mul(tenth, st);
    let dx = b.add(nx, kick);
    b.derivative(dx);
    let y_big = b.mul(y, p_big);
    let dy0 = b.sub(x, y_big);
    let mode_kick = b.mul(tenth, above);
    let dy1 = b.add(dy0, mode_kick);
    let dy = b.sub(dy1, a_b_n);
    let small = b.mul(derived, tenth);
    let dy = b.mul(dy, small);
    b.derivative(dy);
    b.output("*/ evil", ab_n);
    b.output("\"quote\\", a_b_n);
    let th = b.call1(Func::Tanh, x);
    for f in [
        Func::Tan,
        Func::Asin,
        Func::Acos,
        Func::Atan,
        Func::Sinh,
        Func::Cosh,
        Func::Exp,
        Func::Sqrt,
    ] {
        let v = b.call1(f, th);
        b.output(f.name(), v);
    }
    let sq = b.add(xx, one);
    for f in [
        Func::Log,
        Func::Log10,
        Func::Abs,
        Func::Sign,
        Func::Floor,
        Func::Ceil,
    ] {
        let arg = if matches!(f, Func::Log | Func::Log10) {
            sq
        } else {
            a_b_n
        };
        let v = b.call1(f, arg);
        b.output(f.name(), v);
    }
    for f in [Func::Atan2, Func::Min, Func::Max, Func::Hypot] {
        let v = b.call2(f, x, y);
        b.output(f.name(), v);
    }
    let pw = b.bin(BinOp::Pow, sq, half);
    let sqr = b.bin(BinOp::Pow, a_b_n, two);
    let gt = b.bin(BinOp::Gt, x, y);
    let le = b.bin(BinOp::Le, x, half);
    let and = b.bin(BinOp::And, gt, le);
    let or = b.bin(BinOp::Or, gt, le);
    let not = b.node(Node::Unary(UnOp::Not, and));
    let sel = b.if_(or, x, y);
    let div = b.div(y, sq);
    let ms = b.mul(x, y);
    let mul_sub = b.sub(ms, half);
    for (name, v) in [
        ("pow", pw),
        ("sq", sqr),
        ("not", not),
        ("if", sel),
        ("div", div),
        ("mulsub", mul_sub),
    ] {
        b.output(name, v);
    }
    b.sys.relations[0].origin = "guard \"# */\n{}".to_string();
    b.finish()
}

/// Solver flags given to both backends explicitly.
struct Run {
    solver: &'static str,
    t_end: f64,
    interval: Option<f64>,
    rtol: f64,
    atol: f64,
    params: Vec<(String, f64)>,
}

impl Run {
    fn new(solver: &'static str, t_end: f64, interval: Option<f64>) -> Run {
        Run {
            solver,
            t_end,
            interval,
            rtol: 1e-8,
            atol: 1e-10,
            params: Vec::new(),
        }
    }

    fn args(&self, out: &Path) -> Vec<String> {
        let mut args = vec![
            "--solver".into(),
            self.solver.into(),
            "--t-end".into(),
            self.t_end.to_string(),
        ];
        args.extend([
            "--rtol".into(),
            self.rtol.to_string(),
            "--atol".into(),
            self.atol.to_string(),
        ]);
        if let Some(dt) = self.interval {
            args.extend(["--interval".into(), dt.to_string()]);
        }
        for (name, value) in &self.params {
            args.extend(["--param".into(), format!("{name}={value}")]);
        }
        args.extend(["-o".into(), out.to_string_lossy().into_owned()]);
        args
    }

    fn options(&self) -> Options {
        Options {
            t_end: self.t_end,
            interval: self.interval,
            solver: SolverKind::parse(self.solver).unwrap(),
            rtol: self.rtol,
            atol: self.atol,
            ..Options::default()
        }
    }
}

fn interpreted(sys: &ode::System, run: &Run) -> (String, Trace) {
    let mut program = Program::new(sys, &run.params).unwrap();
    let trace = simulate(&mut program, &run.options(), &mut |_| {});
    let names: Vec<&str> = program.output_names().iter().map(String::as_str).collect();
    let mut csv = Vec::new();
    write_csv(&mut csv, &names, &trace).unwrap();
    (String::from_utf8(csv).unwrap(), trace)
}

fn cargo_available() -> bool {
    Command::new("cargo")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Write, build (release, shared target directory) and return the binary's path.
fn build(dir: &Path, target: &Path, name: &str, sys: &ode::System) -> PathBuf {
    build_with(dir, target, name, sys, "release")
}

/// Write and build with cargo's `profile` (`release` or `dev`); the binary's path.
fn build_with(dir: &Path, target: &Path, name: &str, sys: &ode::System, profile: &str) -> PathBuf {
    let runtime = Path::new(env!("CARGO_MANIFEST_DIR")).join("../bgc-runtime");
    let opts = codegen::Options {
        runtime: RuntimeDep::Path(runtime),
        crate_name: name.to_string(),
    };
    let krate = codegen::emit(sys, &opts);
    let root = dir.join(name);
    for (path, text) in &krate.files {
        let path = root.join(path);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
    }
    let status = Command::new("cargo")
        .args(["build", "--quiet", "--profile", profile, "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", target)
        .status()
        .unwrap();
    assert!(
        status.success(),
        "the generated crate {name} does not build ({profile})"
    );
    let folder = if profile == "dev" { "debug" } else { profile };
    target.join(folder).join(name)
}

/// Runs the generated `binary` as `run` says (CSV into `out`) and checks it against
/// the interpreter: the same CSV (`compare`) and the same solver statistics.
fn run_and_compare(binary: &Path, sys: &ode::System, run: &Run, out: &Path, what: &str) {
    let result = Command::new(binary).args(run.args(out)).output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(result.status.success(), "{what}: {stderr}");
    let (csv_i, trace) = interpreted(sys, run);
    assert!(trace.status.is_ok(), "{what}: {:?}", trace.status);
    let csv_c = std::fs::read_to_string(out).unwrap();
    compare(&csv_i, &csv_c, what);
    let s = &trace.stats;
    let expected = [s.steps, s.rejected, s.rhs_evals, s.jacobian_evals, s.events];
    assert_eq!(
        counts(stderr.lines().next().unwrap()),
        expected,
        "{what}: {stderr}"
    );
}

/// "N steps (M rejected), K RHS and J Jacobian evaluations, E events, …" as numbers.
fn counts(summary: &str) -> Vec<u64> {
    summary
        .split(|c: char| !c.is_ascii_digit() && c != '.')
        .filter(|w| !w.is_empty() && !w.contains('.'))
        .take(5)
        .map(|w| w.parse().unwrap())
        .collect()
}

fn compare(csv_i: &str, csv_c: &str, what: &str) {
    let (rows_i, rows_c): (Vec<&str>, Vec<&str>) =
        (csv_i.lines().collect(), csv_c.lines().collect());
    assert_eq!(rows_i[0], rows_c[0], "{what}: headers differ");
    assert_eq!(rows_i.len(), rows_c.len(), "{what}: row counts differ");
    let mut first_difference = None;
    for (row, (ri, rc)) in rows_i.iter().zip(&rows_c).enumerate().skip(1) {
        for (col, (a, b)) in ri.split(',').zip(rc.split(',')).enumerate() {
            let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
            let close = (a - b).abs() <= 1e-12 * a.abs().max(b.abs());
            assert!(
                a.to_bits() == b.to_bits() || close,
                "{what}: row {row} column {col}: {a} vs {b}"
            );
            if a.to_bits() != b.to_bits() {
                first_difference.get_or_insert((row, col, a, b));
            }
        }
    }
    assert_eq!(
        first_difference, None,
        "{what}: values agree to 1e-12 but not bit for bit"
    );
}

/// A 10-cell mass–spring–damper chain (20 states, so the generated code splits its
/// stores, prints in demand order and pairs its divisions) whose last mass is driven
/// by `a cos(w t)` from `t_on` on (a select whose arm holds the `cos`), with its exact
/// Jacobian (66 entries, also split). Cell i: v_i = p_i/m, F_i = k q_i + c (v_{i-1} −
/// v_i); ṗ_i = F_i − F_{i+1} (the last: F_n + drive), q̇_i = v_{i-1} − v_i.
fn driven_chain() -> ode::System {
    driven_chain_of(10)
}

/// [`driven_chain`] with `n` cells.
fn driven_chain_of(n: usize) -> ode::System {
    let mut b = Builder::new("DrivenChain");
    let m = b.param_c("m", 1.5);
    let k = b.param_c("k", 40.0);
    let c = b.param_c("c", 0.7);
    let a = b.param_c("a", 2.0);
    let w = b.param_c("w", 9.0);
    let t_on = b.param_c("t_on", 0.3);
    let zero = b.c(0.0);
    let states: Vec<(NodeId, NodeId)> = (1..=n)
        .map(|i| {
            let q0 = b.c(0.01 * i as f64);
            (
                b.state(&format!("m{i}.p"), zero),
                b.state(&format!("k{i}.q"), q0),
            )
        })
        .collect();
    let t = b.time();
    let on = b.relation(CmpOp::Ge, t, t_on, Some(t_on));
    let wt = b.mul(w, t);
    let wave = b.call1(Func::Cos, wt);
    let wave = b.mul(a, wave);
    let drive = b.if_(on, wave, zero);
    let mut v_prev = zero;
    let mut forces = Vec::new();
    let mut rels = Vec::new();
    for &(p, q) in &states {
        let v = b.div(p, m);
        let rel = b.sub(v_prev, v);
        let spring = b.mul(k, q);
        let damper = b.mul(c, rel);
        forces.push(b.add(spring, damper));
        rels.push(rel);
        v_prev = v;
    }
    for i in 0..n {
        let dp = if i + 1 < n {
            b.sub(forces[i], forces[i + 1])
        } else {
            b.add(forces[i], drive)
        };
        b.derivative(dp);
        b.derivative(rels[i]);
    }
    let cm = b.div(c, m);
    let ncm = b.neg(cm);
    let one = b.c(1.0);
    let im = b.div(one, m);
    let nim = b.neg(im);
    let nk = b.neg(k);
    let two = b.c(2.0);
    let cm2 = b.mul(two, cm);
    let ncm2 = b.neg(cm2);
    let p = |i: usize| 2 * i as u32;
    let q = |i: usize| 2 * i as u32 + 1;
    for i in 0..n {
        let (pi, qi) = (p(i), q(i));
        // ṗ_i = F_i − F_{i+1}: F_i reads p_{i-1}, p_i, q_i; F_{i+1} reads p_i, p_{i+1}, q_{i+1}.
        if i > 0 {
            b.jacobian_entry(pi, p(i - 1), cm);
        }
        let own = if i + 1 < n { ncm2 } else { ncm };
        b.jacobian_entry(pi, pi, own);
        b.jacobian_entry(pi, qi, k);
        if i + 1 < n {
            b.jacobian_entry(pi, p(i + 1), cm);
            b.jacobian_entry(pi, q(i + 1), nk);
        }
        if i > 0 {
            b.jacobian_entry(qi, p(i - 1), im);
        }
        b.jacobian_entry(qi, pi, nim);
    }
    b.output("x_end", states[n - 1].1);
    b.output("v_end", v_prev);
    b.finish()
}

/// The lines of the generated library's `fn name(` method, up to its closing brace.
fn method_text(library: &str, name: &str) -> String {
    let start = library
        .find(&format!("fn {name}("))
        .unwrap_or_else(|| panic!("no fn {name}"));
    let end = library[start..].find("\n    }\n").unwrap() + start;
    library[start..end].to_string()
}

/// The 200-cell chain's RHS and Jacobian are each one loop over its repeated cells
/// (the equivalence test below runs it against the interpreter), and the 10-cell
/// chain, with too few repeats, stays straight-line code.
#[test]
fn a_repeated_chain_is_generated_as_a_loop() {
    let opts = codegen::Options {
        runtime: RuntimeDep::Version("0.1".to_string()),
        crate_name: "chain".to_string(),
    };
    let library = |sys: &ode::System| {
        let krate = codegen::emit(sys, &opts);
        let lib = krate.files.iter().find(|(p, _)| p.ends_with("lib.rs"));
        lib.unwrap().1.clone()
    };
    let big = library(&driven_chain_of(200));
    for name in ["rhs", "jacobian"] {
        let text = method_text(&big, name);
        assert_eq!(text.matches("for lj in 0..").count(), 1, "{name}:\n{text}");
        assert!(text.lines().count() < 120, "{name}:\n{text}");
    }
    let rhs = method_text(&big, "rhs");
    // One cell an iteration (7 lines, divisions unpaired), so LLVM's loop vectorizer
    // runs two cells at a time; its stores skip the odd view, which would need a
    // run-time overlap check: only the straight-line cell before and after it use it.
    assert!(rhs.contains("blocks of 7 lines"), "{rhs}");
    assert_eq!(rhs.matches("dx_odd[").count(), 2, "{rhs}");
    let small = library(&driven_chain());
    assert!(!small.contains("for lj in"), "{small}");
}

#[test]
fn generated_crates_match_the_interpreter() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so generated crates cannot be built");
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("codegen_equivalence");
    let target = dir.join("target");
    let mut cases = vec![
        (
            "oscillator",
            oscillator(),
            vec![
                Run::new("dopri5", 3.0, Some(0.1)),
                Run::new("rosenbrock23", 3.0, None),
            ],
        ),
        (
            "cubic_loop",
            cubic_loop(),
            vec![
                Run::new("dopri5", 1.0, None),
                Run::new("radau5", 1.0, Some(0.25)),
            ],
        ),
        (
            "linear_loop",
            linear_loop(),
            vec![Run::new("rk4", 0.5, Some(0.01))],
        ),
        ("switched", switched(), vec![Run::new("dopri5", 1.0, None)]),
        (
            "hostile",
            hostile(),
            vec![
                Run::new("dopri5", 2.0, Some(0.05)),
                Run::new("rosenbrock23", 2.0, None),
            ],
        ),
        (
            "driven_chain",
            driven_chain(),
            vec![
                Run::new("dopri5", 1.0, Some(0.05)),
                Run::new("radau5", 1.0, None),
            ],
        ),
        (
            "driven_chain_200",
            driven_chain_of(200),
            vec![
                Run::new("dopri5", 1.0, Some(0.05)),
                Run::new("radau5", 1.0, None),
            ],
        ),
    ];
    let mut overridden = Run::new("dopri5", 3.0, Some(0.5));
    overridden.params = vec![("zeta".to_string(), 0.5), ("q0".to_string(), 0.25)];
    cases[0].2.push(overridden);
    let mut hostile_override = Run::new("dopri5", 1.0, None);
    hostile_override.params = vec![("self".to_string(), 0.3)];
    cases[4].2.push(hostile_override);
    for (name, sys, runs) in &cases {
        let binary = build(&dir, &target, name, sys);
        for (i, run) in runs.iter().enumerate() {
            let what = format!("{name} run {i} ({})", run.solver);
            let out = dir.join(format!("{name}-{i}.csv"));
            run_and_compare(&binary, sys, run, &out, &what);
        }
        if *name == "oscillator" {
            rejects_bad_params_like_bgc_sim(&binary);
        }
    }
}

fn rejects_bad_params_like_bgc_sim(binary: &Path) {
    let result = Command::new(binary)
        .args(["--param", "c=1"])
        .output()
        .unwrap();
    assert_eq!(result.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&result.stderr);
    let expected = "`c` is computed inside the model";
    assert!(
        stderr.contains(expected) && stderr.contains("m, k, zeta, q0"),
        "{stderr}"
    );
}

/// A 1000-cell chain's crate (once about 7,000 `let`s in one function, now loops over
/// the cells with the ends' few hundred around them) builds with cargo's `dev` profile — with debug information there, LLVM's DWARF writer recursed once per
/// nested `let` scope and rustc died of a stack overflow — and its debug binary gives
/// the interpreter's results over a short run.
#[test]
fn a_large_generated_crate_builds_in_debug_mode() {
    if !cargo_available() {
        println!("skipped: `cargo` is not on the PATH, so generated crates cannot be built");
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("codegen_debug_build");
    let target = dir.join("target");
    let sys = driven_chain_of(1000);
    let binary = build_with(&dir, &target, "chain_1000", &sys, "dev");
    let run = Run::new("dopri5", 0.01, Some(0.005));
    let out = dir.join("chain_1000.csv");
    run_and_compare(&binary, &sys, &run, &out, "chain_1000 (debug)");
}
