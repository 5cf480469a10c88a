//! Ctrl-C during `bgc sim` (issue #7, LANGUAGE.md §8): the run stops, every row
//! computed so far is written with the `# incomplete:` marker, and bgc exits 3.
//!
//! The suite has no path to the `bgc` binary (`CARGO_BIN_EXE_bgc` exists only in
//! bgc-cli's own tests, and building this crate does not build it), so the child
//! process is this test binary run again on `child_runs_bgc_sim` alone: that test
//! becomes `bgc sim` (`commands::sim::run`, the function the binary's `main` calls,
//! with its Ctrl-C handler) and exits with its exit code. SIGINT is sent with `kill`,
//! so the test runs on unix only.

use std::path::{Path, PathBuf};

use bgc_cli::args::{Backend, ModelArgs, SimArgs, SolverArgs};
use bgc_cli::commands::sim;

/// Set in the child's environment: the folder holding `long.bg`, for `out.csv`.
const CHILD_DIR: &str = "BGC_TEST_INTERRUPT_CHILD_DIR";

/// A pushed mass with a cubic damper: the damper's law is inverted numerically, and
/// the compiler's warning about it on stderr tells the parent the model is built. Steps of at most 1 ms
/// over 1e9 s cannot finish; the `--timeout` only keeps a lost child from hanging.
const LONG_RUN: &str = "model Long {\n    Se push (e = 1);\n    1 j;\n    I mass (m = 1);\n    R damper { f = e*e*e + e };\n    push -> j; j -> mass; j -> damper;\n    output v = mass.f;\n    experiment { interval = 0.5; }\n}\n";

fn sim_args(dir: &Path) -> SimArgs {
    SimArgs {
        model: ModelArgs {
            file: dir.join("long.bg"),
            model: None,
            libs: Vec::new(),
            stdlib: None,
        },
        solver: SolverArgs {
            t_end: Some(1e9),
            max_step: Some(1e-3),
            max_steps: Some(u64::MAX),
            timeout: Some(120.0),
            ..SolverArgs::default()
        },
        params: Vec::new(),
        out: Some(dir.join("out.csv")),
        plot: None,
        backend: Backend::Interp,
    }
}

/// Only in the child: `bgc sim long.bg -o out.csv …`, then exit with its code.
#[test]
fn child_runs_bgc_sim() {
    let Some(dir) = std::env::var_os(CHILD_DIR) else {
        return;
    };
    let code = match sim::run(&sim_args(&PathBuf::from(dir))) {
        Ok(()) => 0,
        Err(err) => {
            if let Some(message) = err.message {
                eprintln!("error: {message}");
            }
            err.code
        }
    };
    std::process::exit(code.into());
}

#[cfg(unix)]
#[test]
fn ctrl_c_writes_the_rows_so_far_marked_incomplete_and_exits_3() {
    use std::io::{BufRead, BufReader, Read};
    use std::process::{Command, Stdio};
    use std::time::Duration;

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("long.bg"), LONG_RUN).unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "interrupt::child_runs_bgc_sim",
            "--exact",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CHILD_DIR, dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    // The first line on stderr is the compiler's diagnostic on the damper's law: the
    // model is built, and the Ctrl-C handler is installed right after, microseconds
    // before the run starts.
    let mut first = String::new();
    stderr.read_line(&mut first).unwrap();
    assert!(first.contains("`damper`"), "unexpected first line: {first}");
    std::thread::sleep(Duration::from_secs(1));
    let pid = child.id().to_string();
    let killed = Command::new("kill").args(["-INT", &pid]).status().unwrap();
    assert!(killed.success(), "kill -INT {pid} failed");
    let mut rest = String::new();
    stderr.read_to_string(&mut rest).unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(3), "stderr: {first}{rest}");
    assert!(
        rest.contains("simulation stopped at t = ") && rest.contains("interrupted"),
        "stderr: {rest}"
    );

    let csv = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "t,v");
    let marker = lines.last().unwrap();
    assert!(
        marker.starts_with("# incomplete: interrupted at t = "),
        "last line: {marker}"
    );
    let t_stop: f64 = marker.rsplit(' ').next().unwrap().parse().unwrap();
    let rows: Vec<Vec<f64>> = lines[1..lines.len() - 1]
        .iter()
        .map(|row| row.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    // A second of 1 ms steps covers far more than one 0.5 s output interval.
    assert!(rows.len() >= 2, "{} rows", rows.len());
    assert_eq!(rows[0], [0.0, 0.0]);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[0], 0.5 * k as f64, "rows on the 0.5 s grid");
        assert!(row[0] <= t_stop);
    }
    // The damper's effort e solves e³ + e = v, and v̇ = 1 − e from rest. With
    // dv = (3e² + 1) de: t = ∫₀ᵉ (3s² + 1)/(1 − s) ds = −1.5e² − 3e − 4 ln(1 − e).
    let elapsed = |e: f64| -1.5 * e * e - 3.0 * e - 4.0 * (1.0 - e).ln();
    let (mut lo, mut hi) = (0.0, 1.0 - 1e-12);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if elapsed(mid) < 0.5 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let v_half = lo * lo * lo + lo;
    assert!(
        (rows[1][1] - v_half).abs() < 1e-5,
        "v(0.5) = {} vs {v_half}",
        rows[1][1]
    );
}
