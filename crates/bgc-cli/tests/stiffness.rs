//! The stiffness warning of `bgc sim` and `bgc sweep`: a stiff model run with dopri5
//! warns (exit 0) and says when in the JSON; a non-stiff one does not.
//!
//! models/hydraulic_chambers.bg, linearised at the steady orifice drop Δp = 1.215e5 Pa:
//! the orifice's conductance is G = Q/(2Δp) = 4.1e-11 m³/(Pa·s), so the fast mode is
//! λ = G(β/V_A + β/V_B) = 4.1e-11 · 1.65e13 ≈ 680 s⁻¹ and dopri5's stability limit is
//! h ≈ 3.3/λ ≈ 4.9 ms, against ~0.2 s that the slow mode (τ = 0.733 s) would allow.
//! At the default atol (1e-9 m³, 15 kPa of pressure in chamber A) dopri5 does not track
//! the fast mode: its step hunts between 2.6 and 5.4 ms and Hairer's estimate stays
//! mostly below 3.25, so the test runs at atol = 1e-12, where dopri5 follows it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const WARNING: &str = "warning: the problem looks stiff from t = ";

fn model(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../models/{name}.bg"))
}

fn bgc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .env_remove("BGC_PATH")
        .output()
        .expect("the bgc binary runs")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The time of the single warning line, if there is one.
fn warned_at(stderr: &str) -> Option<f64> {
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("warning"))
        .collect();
    assert!(lines.len() <= 1, "more than one warning: {stderr}");
    let rest = lines.first()?.strip_prefix(WARNING)?;
    Some(rest.split(':').next()?.parse().unwrap())
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn dopri5_on_the_stiff_hydraulics_warns_when_it_turns_stiff() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("h.json");
    let model = model("hydraulic_chambers");
    let args = [
        "sim",
        model.to_str().unwrap(),
        "--solver",
        "dopri5",
        "--atol",
        "1e-12",
        "-o",
        out.to_str().unwrap(),
    ];
    let run = bgc(&args);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let t = warned_at(&stderr(&run)).unwrap_or_else(|| panic!("no warning: {}", stderr(&run)));
    assert!(
        stderr(&run).contains("try --solver radau5"),
        "{}",
        stderr(&run)
    );
    // Earliest: chamber A's pressure rises at ≥ (Q − c·√1e4)·β/V_A ≈ 1e8 Pa/s, so the
    // drop passes 1e4 Pa within 0.1 ms; from there G ≤ c/(2√1e4) = 1.4e-10 and
    // ‖J‖ ≤ G·√2·√((β/V_A)² + (β/V_B)²) ≈ 3.1e3 s⁻¹, so a step counted by the test
    // (h‖J‖ ≥ h·estimate ≥ 3.25) is ≥ 1.06 ms, and 14 of them end after 15 ms.
    // Latest: the drop settles within a few ms (5/λ ≈ 7 ms); then steps sit at the
    // stability limit, ≤ 4.9 ms, and at most 15 + 14·5 of them (fewer than 6 uncounted
    // in a row keep the count) end by 7 ms + 85 · 4.9 ms ≈ 0.42 s.
    assert!((0.015..0.45).contains(&t), "warned at t = {t}");
    // serde_json's default parser may miss the last bit of the shortest form written.
    let in_json = json(&out)["stiff_at"].as_f64().expect("a number");
    assert!(
        (in_json - t).abs() <= 1e-15 * t,
        "JSON {in_json}, stderr {t}"
    );
    assert_eq!(json(&out)["complete"], true);
}

#[test]
fn the_experiments_stiff_solver_and_a_non_stiff_model_do_not_warn() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run.json");
    let out = out.to_str().unwrap();
    let hydraulics = model("hydraulic_chambers");
    let msd = model("mass_spring_damper");
    let runs: [&[&str]; 2] = [
        // Its experiment's bdf (radau5) has no stiffness to report.
        &[
            "sim",
            hydraulics.to_str().unwrap(),
            "--t-end",
            "1",
            "-o",
            out,
        ],
        // Its experiment's dopri5; poles at −ζω ± iω√(1−ζ²) of the size of the
        // accuracy step: h|λ| stays well under 3.25.
        &["sim", msd.to_str().unwrap(), "-o", out],
    ];
    for args in runs {
        let run = bgc(args);
        assert_eq!(run.status.code(), Some(0), "{args:?}: {}", stderr(&run));
        assert_eq!(warned_at(&stderr(&run)), None, "{args:?}: {}", stderr(&run));
        assert!(json(Path::new(out))["stiff_at"].is_null(), "{args:?}");
    }
}

#[test]
fn a_sweep_counts_its_stiff_runs_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sweep.csv");
    let model = model("hydraulic_chambers");
    let run = bgc(&[
        "sweep",
        model.to_str().unwrap(),
        "--param",
        "r_leak=1e12,2e12",
        "--solver",
        "dopri5",
        "--atol",
        "1e-12",
        "--t-end",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    let text = stderr(&run);
    assert_eq!(run.status.code(), Some(0), "{text}");
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("warning")).collect();
    assert_eq!(lines.len(), 1, "{text}");
    assert!(
        lines[0]
            .starts_with("warning: 2 of 2 runs look stiff (run 0 (r_leak=1000000000000) from t = "),
        "{text}"
    );
}
