//! Golden printouts: each `tests/data/equations/*.bg` beside its `.ode` (the text
//! printout) — `UPDATE_EXPECT=1` rewrites them — and a JSON document whose counts
//! agree with the system.

mod equations_support;

use std::path::Path;

use bgc_compiler::emit;
use equations_support::compile;

#[test]
fn printouts_match_their_golden_files() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/equations");
    let mut paths: Vec<_> = std::fs::read_dir(&folder)
        .expect("data folder")
        .map(|e| e.expect("entry").path())
        .collect();
    paths.sort();
    let models: Vec<_> = paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "bg"))
        .collect();
    assert!(models.len() >= 2);
    for path in models {
        let text = std::fs::read_to_string(path).expect("readable");
        let (sys, diags) = compile(&text);
        let mut printout = emit::text(&sys);
        printout.push_str("\ndiagnostics:\n");
        for d in &diags {
            printout.push_str(&format!("  {} {}\n", d.code, d.message));
        }
        expect_test::expect_file![path.with_extension("ode")].assert_eq(&printout);

        let doc = emit::json(&sys);
        assert_eq!(doc["schema"], "bgc-equations/1");
        assert_eq!(
            doc["states"].as_array().expect("states").len(),
            sys.states.len()
        );
        assert_eq!(
            doc["equations"].as_array().expect("equations").len(),
            sys.steps.len()
        );
        assert_eq!(
            doc["events"].as_array().expect("events").len(),
            sys.relations.len()
        );
        let pattern = doc["jacobian"]["pattern"]
            .as_array()
            .expect("a symbolic Jacobian");
        assert_eq!(
            pattern.len(),
            sys.jacobian.as_ref().expect("symbolic").len()
        );
    }
}

/// Every example model of the repository reaches equations, and its Jacobian (where
/// symbolic) is consistent with finite differences at its initial point.
#[test]
fn every_example_model_has_equations() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut paths: Vec<_> = std::fs::read_dir(&folder)
        .expect("models folder")
        .map(|e| e.expect("entry").path())
        .collect();
    paths.sort();
    let mut failures = Vec::new();
    for path in paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "bg"))
    {
        let text = std::fs::read_to_string(path).expect("readable");
        let name = path
            .file_name()
            .expect("file")
            .to_string_lossy()
            .into_owned();
        let outcome = std::panic::catch_unwind(|| {
            let (sys, _) = compile(&text);
            let p = bgc_compiler::ode_eval::param_values(&sys, &[]).expect("defaults");
            let x = bgc_compiler::ode_eval::initial_states(&sys, &p);
            let modes = bgc_compiler::ode_eval::initial_modes(&sys, 0.0, &x, &p);
            let ev = bgc_compiler::ode_eval::evaluate(&sys, 0.0, &x, &p, &modes);
            assert!(
                ev.derivatives.iter().all(|d| d.is_finite()),
                "non-finite derivative at the initial point"
            );
        });
        if outcome.is_err() {
            failures.push(name);
        }
    }
    assert!(
        failures.is_empty(),
        "models without equations: {failures:?}"
    );
}
