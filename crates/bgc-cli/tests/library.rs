//! `bgc check` on capsule libraries and on capsules no model uses, through the binary:
//! exit codes, what is printed, and that the other commands still need a model.

use std::path::Path;
use std::process::{Command, Output};

const LEVER: &str =
    "capsule Lever { port a, b; param n = 2; TF lever (n = n); a -> lever -> b; }\n";
const BROKEN: &str = "capsule Broken { port a; R r (r = undefined_name); a -> r; }\n";

fn bgc(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .current_dir(dir)
        .env_remove("BGC_PATH")
        .output()
        .expect("the bgc binary runs")
}

fn write(dir: &Path, rel: &str, text: &str) {
    let path = dir.join(rel);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn check_reports_a_broken_capsule_of_a_library_at_its_span() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "lib/parts.bg", &format!("{LEVER}{BROKEN}"));
    let out = bgc(tmp.path(), &["check", "lib/parts.bg"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    // Line 2, column 35: the `u` of `undefined_name`, counted by hand from BROKEN.
    assert!(
        err.contains("error[R008]: unknown name `undefined_name`"),
        "{err}"
    );
    assert!(err.contains("lib/parts.bg:2:35"), "{err}");
    assert!(!err.contains("R006"), "{err}");
    assert!(
        err.contains("error: could not compile `lib/parts.bg` (1 error)"),
        "{err}"
    );
}

#[test]
fn check_of_a_clean_library_exits_0_and_prints_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "lib/parts.bg", LEVER);
    let out = bgc(tmp.path(), &["check", "lib/parts.bg"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert!(out.stderr.is_empty(), "{}", stderr(&out));
}

#[test]
fn the_commands_that_run_a_model_still_need_one() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "lib/parts.bg", LEVER);
    for args in [
        &["sim", "lib/parts.bg", "-o", "out.csv"][..],
        &["compile", "lib/parts.bg"],
    ] {
        let out = bgc(tmp.path(), args);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        let err = stderr(&out);
        assert!(
            err.contains("error[R006]: `lib/parts.bg` has no model to flatten"),
            "{err}"
        );
        assert!(
            err.contains("a library is checked with `bgc check`"),
            "{err}"
        );
    }
    assert!(!tmp.path().join("out.csv").exists());
}

/// Se e = 2 straight into R r = 4: the flow is e / r = 0.5 at every instant.
const MODEL_WITH_AN_UNUSED_BROKEN_CAPSULE: &str = "\
model M {
    Se s (e = 2);
    R r (r = 4);
    s -> r;
    output flow = r.f;
    experiment { stop = 1; interval = 0.5; }
}
capsule Broken { port a; R r (r = undefined_name); a -> r; }
";

#[test]
fn check_reports_an_unused_capsule_and_sim_still_runs_the_model() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "m.bg", MODEL_WITH_AN_UNUSED_BROKEN_CAPSULE);
    let check = bgc(tmp.path(), &["check", "m.bg"]);
    assert_eq!(check.status.code(), Some(1), "{}", stderr(&check));
    assert!(stderr(&check).contains("m.bg:8:35"), "{}", stderr(&check));
    let sim = bgc(tmp.path(), &["sim", "m.bg", "-o", "out.csv"]);
    assert_eq!(sim.status.code(), Some(0), "{}", stderr(&sim));
    let csv = std::fs::read_to_string(tmp.path().join("out.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,flow"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3, "{csv}");
    for row in &rows {
        assert_eq!(row[1], 0.5, "{csv}");
    }
}

#[test]
fn check_reports_a_broken_function_that_nothing_calls() {
    let tmp = tempfile::tempdir().unwrap();
    // Column 20: the `n` of `nowhere` in "fn unused(x) = x * nowhere;", by hand.
    write(
        tmp.path(),
        "lib/fns.bg",
        &format!("{LEVER}fn unused(x) = x * nowhere;\n"),
    );
    let out = bgc(tmp.path(), &["check", "lib/fns.bg"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("error[R008]: unknown name `nowhere` in function `unused`"),
        "{err}"
    );
    assert!(err.contains("lib/fns.bg:2:20"), "{err}");
    assert!(
        err.contains("error: could not compile `lib/fns.bg` (1 error)"),
        "{err}"
    );
}

/// An imported file is named relative to the current folder, as the main file is
/// (it was named by its absolute path, found from the importing file's folder).
#[test]
fn a_mistake_in_an_imported_file_is_shown_at_its_path_from_here() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "models/parts/broken.bg", BROKEN);
    write(
        tmp.path(),
        "models/main.bg",
        "use parts::broken::Broken;\nmodel M { Se s (e = 1); Broken b; s -> b; }\n",
    );
    let out = bgc(tmp.path(), &["check", "models/main.bg"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    // BROKEN's `undefined_name` at line 1, column 35, counted by hand.
    assert!(err.contains("┌─ models/parts/broken.bg:1:35"), "{err}");
    assert!(err.contains("┌─ models/main.bg:2:"), "{err}");
    let absolute = tmp.path().canonicalize().unwrap();
    assert!(!err.contains(&absolute.display().to_string()), "{err}");
}
