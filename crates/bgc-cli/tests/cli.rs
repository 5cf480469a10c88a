//! End-to-end tests of the `bgc` binary: small models in a temp folder, checked
//! against exit codes, file formats and closed-form solutions.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// RC discharge: C (c) with charge q0 through R (r) on a 0-junction, so
/// q(t) = q0 e^{−t/(r c)}.
const RC: &str = "\
/// RC discharge.
model Rc {
    param r = 1;
    param c = 0.5;
    param q0 = 2;
    0 j;
    C cap (c = c, q0 = q0);
    R res (r = r);
    j -> cap;
    j -> res;
    output q = cap.q;
    experiment { stop = 1 [s]; interval = 0.1 [s]; tolerance = 1e-10; }
}
";

/// Series R-C driven by a voltage source: Q(s)/E(s) = 1 / (r s + 1/c).
const DRIVEN_RC: &str = "\
model DrivenRc {
    param r = 1;
    param c = 2;
    Se src (e = 0);
    1 loop;
    R res (r = r);
    C cap (c = c);
    src -> loop;
    loop -> res;
    loop -> cap;
    output q = cap.q;
}
";

fn bgc(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bgc"))
        .args(args)
        .current_dir(dir)
        .env_remove("BGC_PATH")
        .output()
        .expect("the bgc binary runs")
}

fn write(dir: &Path, rel: &str, text: &str) -> PathBuf {
    let path = dir.join(rel);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8(out.stdout.clone()).expect("stdout is UTF-8")
}

/// Data rows of a CSV (comment lines skipped), parsed.
fn rows(csv: &str) -> Vec<Vec<f64>> {
    csv.lines()
        .skip(1)
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect()
}

#[test]
fn sim_writes_csv_matching_the_closed_form() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(tmp.path(), &["sim", "rc.bg"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = stdout(&out);
    assert_eq!(csv.lines().next(), Some("t,q"));
    let data = rows(&csv);
    assert_eq!(data.len(), 11, "{csv}");
    for row in &data {
        let exact = 2.0 * (-row[0] / 0.5).exp();
        assert!(
            (row[1] - exact).abs() < 1e-6,
            "t = {}: {} vs {exact}",
            row[0],
            row[1]
        );
    }
    assert!((data[10][0] - 1.0).abs() < 1e-12);
    // The summary goes to stderr, not into the CSV.
    assert!(stderr(&out).contains("steps"), "{}", stderr(&out));
}

#[test]
fn both_interpreter_engines_write_the_same_csv_and_say_which_ran() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let native = bgc(tmp.path(), &["sim", "rc.bg"]);
    let stepped = bgc(tmp.path(), &["sim", "rc.bg", "--backend", "steps"]);
    for out in [&native, &stepped] {
        assert_eq!(out.status.code(), Some(0), "{}", stderr(out));
    }
    assert_eq!(stdout(&native), stdout(&stepped));
    // q(1) = 2 e^{-2} by the closed form, on either engine.
    let last = rows(&stdout(&stepped)).pop().unwrap();
    assert!((last[1] - 2.0 * (-2.0f64).exp()).abs() < 1e-6, "{last:?}");
    assert!(
        stderr(&stepped).contains(", stepped"),
        "{}",
        stderr(&stepped)
    );
    if cfg!(any(target_arch = "x86_64", target_arch = "aarch64")) {
        assert!(
            stderr(&native).contains(", native code"),
            "{}",
            stderr(&native)
        );
    }
}

#[test]
fn dash_as_output_means_stdout_for_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let sim = bgc(tmp.path(), &["sim", "rc.bg", "-o", "-"]);
    assert_eq!(sim.status.code(), Some(0), "{}", stderr(&sim));
    let data = rows(&stdout(&sim));
    assert_eq!(data.len(), 11);
    assert!(
        (data[10][1] - 2.0 * (-2.0f64).exp()).abs() < 1e-6,
        "{:?}",
        data[10]
    );
    let compile = bgc(tmp.path(), &["compile", "rc.bg", "-o", "-"]);
    assert_eq!(compile.status.code(), Some(0), "{}", stderr(&compile));
    assert!(stdout(&compile).contains("cap.q"), "{}", stdout(&compile));
    let sweep = bgc(
        tmp.path(),
        &["sweep", "rc.bg", "--param", "r=1,2", "-o", "-"],
    );
    assert_eq!(sweep.status.code(), Some(0), "{}", stderr(&sweep));
    assert!(stdout(&sweep).starts_with("r,"), "{}", stdout(&sweep));
    assert!(!tmp.path().join("-").exists(), "no file named -");
}

#[test]
fn sim_param_override_and_json_output() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(
        tmp.path(),
        &[
            "sim", "rc.bg", "--param", "c=0.25", "--t-end", "0.5", "-o", "out.json",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("out.json")).unwrap())
            .unwrap();
    assert_eq!(json["columns"], serde_json::json!(["t", "q"]));
    assert_eq!(json["complete"], true);
    let last = json["rows"].as_array().unwrap().last().unwrap();
    let (t, q) = (last[0].as_f64().unwrap(), last[1].as_f64().unwrap());
    assert!((t - 0.5).abs() < 1e-12);
    // τ = r c = 0.25: q(0.5) = 2 e^{−2}.
    assert!((q - 2.0 * (-2.0_f64).exp()).abs() < 1e-6, "{q}");
}

#[test]
fn failed_run_writes_rows_marked_incomplete_and_exits_3() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(
        tmp.path(),
        &["sim", "rc.bg", "--max-steps", "3", "-o", "out.csv"],
    );
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let csv = std::fs::read_to_string(tmp.path().join("out.csv")).unwrap();
    let last = csv.lines().last().unwrap();
    assert!(
        last.starts_with("# incomplete: maximum number of steps (3) reached at t = "),
        "{csv}"
    );
    assert!(stderr(&out).contains("t = "), "{}", stderr(&out));
    // Every row written is a valid row of the true solution.
    for row in rows(&csv) {
        assert!((row[1] - 2.0 * (-row[0] / 0.5).exp()).abs() < 1e-6);
    }
    // Nothing but the model and the output: no temporary file left behind.
    let mut names: Vec<String> = std::fs::read_dir(tmp.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["out.csv", "rc.bg"]);
}

#[test]
fn json_output_of_a_failed_run_is_marked_incomplete() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(
        tmp.path(),
        &["sim", "rc.bg", "--max-steps", "3", "-o", "out.json"],
    );
    assert_eq!(out.status.code(), Some(3));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("out.json")).unwrap())
            .unwrap();
    assert_eq!(json["complete"], false);
    assert!(
        json["error"]["message"]
            .as_str()
            .unwrap()
            .contains("maximum number of steps")
    );
}

#[test]
fn model_errors_leave_no_output_file_and_exit_1() {
    let tmp = tempfile::tempdir().unwrap();
    let text = RC.replace("output q = cap.q;", "output q = nothing_here.q;");
    write(tmp.path(), "bad.bg", &text);
    let out = bgc(tmp.path(), &["sim", "bad.bg", "-o", "out.csv"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(!tmp.path().join("out.csv").exists());
    let err = stderr(&out);
    // The location is rendered as file:line:col of the unknown name.
    let offset = text.find("nothing_here").unwrap();
    let line = text[..offset].matches('\n').count() + 1;
    let col = offset - text[..offset].rfind('\n').unwrap();
    assert!(err.contains(&format!("bad.bg:{line}:{col}")), "{err}");
    assert!(
        err.contains("error: could not compile `bad.bg` (1 error"),
        "{err}"
    );
    // Colour is off when stderr is not a terminal.
    assert!(!err.contains('\u{1b}'));
}

#[test]
fn usage_errors_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let missing = bgc(tmp.path(), &["check", "missing.bg"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(stderr(&missing).contains("missing.bg"));
    let bad_param = bgc(tmp.path(), &["sim", "rc.bg", "--param", "nope=1"]);
    assert_eq!(bad_param.status.code(), Some(2), "{}", stderr(&bad_param));
    let bad_flag = bgc(tmp.path(), &["sim", "rc.bg", "--solver", "euler"]);
    assert_eq!(bad_flag.status.code(), Some(2));
    let bad_backend = bgc(tmp.path(), &["sim", "rc.bg", "--backend", "jit"]);
    assert_eq!(bad_backend.status.code(), Some(2));
    let bad_end = bgc(tmp.path(), &["sim", "rc.bg", "--t-end", "-1"]);
    assert_eq!(bad_end.status.code(), Some(2));
}

/// A model and a capsule in one file, for the `--model` mistakes.
const RC_AND_CAPSULE: &str = "\
capsule Lever { port a, b; TF lever (n = 2); a -> lever -> b; }
model Rc { 0 j; C cap (c = 1, q0 = 1); R res (r = 1); j -> cap; j -> res; }
";

/// Each command that takes `--model`, with what else it needs to get that far.
const MODEL_COMMANDS: &[&[&str]] = &[
    &["check"],
    &["compile"],
    &["compile", "--emit", "dot"],
    &["sim"],
    &["sim", "--backend", "compiled"],
    &["freq", "--input", "cap", "--output", "q"],
    &["sweep", "--param", "r=1,2"],
];

fn run_with(dir: &Path, command: &[&str], file: &str, extra: &[&str]) -> Output {
    let mut args = vec![command[0], file];
    args.extend_from_slice(&command[1..]);
    args.extend_from_slice(extra);
    bgc(dir, &args)
}

#[test]
fn model_flag_mistakes_are_usage_errors_for_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "one.bg", RC_AND_CAPSULE);
    write(
        tmp.path(),
        "two.bg",
        &format!("{RC}{}", RC.replace("model Rc", "model Rc2")),
    );
    for command in MODEL_COMMANDS {
        let unknown = run_with(tmp.path(), command, "one.bg", &["--model", "Nope"]);
        let err = stderr(&unknown);
        assert_eq!(unknown.status.code(), Some(2), "{command:?}: {err}");
        // A plain line naming the file's models, not a diagnostic pointing at 1:1.
        assert!(
            err.contains("error: `one.bg` has no model `Nope`; its models: Rc\n"),
            "{command:?}: {err}"
        );
        assert!(
            !err.contains("R006") && !err.contains("one.bg:1:1"),
            "{err}"
        );
        assert!(!err.contains("could not compile"), "{command:?}: {err}");

        let capsule = run_with(tmp.path(), command, "one.bg", &["--model", "Lever"]);
        assert_eq!(
            capsule.status.code(),
            Some(2),
            "{command:?}: {}",
            stderr(&capsule)
        );
        assert!(
            stderr(&capsule)
                .contains("`Lever` in `one.bg` is a capsule, not a model; its models: Rc"),
            "{command:?}: {}",
            stderr(&capsule)
        );

        let several = run_with(tmp.path(), command, "two.bg", &[]);
        assert_eq!(
            several.status.code(),
            Some(2),
            "{command:?}: {}",
            stderr(&several)
        );
        assert!(
            stderr(&several).contains(
                "`two.bg` has several models; its models: Rc, Rc2; pick one with `--model NAME`"
            ),
            "{command:?}: {}",
            stderr(&several)
        );
    }
}

/// Two models of one name also make "several models", but the duplicate is the
/// model error to fix: exit 1, the plain line still printed.
#[test]
fn a_duplicate_model_name_is_a_model_error_not_a_model_flag_mistake() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "dup.bg", &format!("{RC}{RC}"));
    let out = bgc(tmp.path(), &["sim", "dup.bg"]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("error[R005]"), "{err}");
    assert!(
        err.contains("`dup.bg` has several models; its models: Rc, Rc"),
        "{err}"
    );
    assert!(
        err.contains("could not compile `dup.bg` (1 error)"),
        "{err}"
    );
}

#[test]
fn missing_lib_and_stdlib_folders_are_usage_errors_for_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    for command in MODEL_COMMANDS {
        for (flag, dir, reason) in [
            ("--stdlib", "nonexistent", "no such folder"),
            ("--lib", "nonexistent", "no such folder"),
            ("--lib", "rc.bg", "not a folder"),
        ] {
            let out = run_with(tmp.path(), command, "rc.bg", &[flag, dir]);
            assert_eq!(
                out.status.code(),
                Some(2),
                "{command:?} {flag}: {}",
                stderr(&out)
            );
            assert!(
                stderr(&out).contains(&format!("error: {flag} `{dir}`: {reason}")),
                "{command:?}: {}",
                stderr(&out)
            );
        }
    }
}

/// `freq`'s input is a hidden parameter of the compiled model; a mistyped `--param`
/// lists the user's parameters, not it, and it cannot be set.
#[test]
fn freq_param_mistakes_do_not_show_the_hidden_input() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", DRIVEN_RC);
    let freq = [
        "freq", "rc.bg", "--input", "src", "--output", "q", "--param",
    ];
    for (param, said) in [
        (
            "nope=1",
            "there is no parameter `nope`; parameters that can be set: r, c",
        ),
        (
            "__bgc_freq_input=1",
            "there is no parameter `__bgc_freq_input`; parameters that can be set: r, c",
        ),
    ] {
        let mut args = freq.to_vec();
        args.push(param);
        let out = bgc(tmp.path(), &args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{param}: {err}");
        assert!(err.contains(&format!("error: {said}\n")), "{param}: {err}");
    }
}

#[test]
fn a_sweep_axis_given_twice_is_a_usage_error() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(
        tmp.path(),
        &[
            "sweep", "rc.bg", "--param", "r=1,2", "--param", "r=3", "-o", "out.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("`--param r=…` is given twice"),
        "{}",
        stderr(&out)
    );
    assert!(!tmp.path().join("out.csv").exists());
}

#[test]
fn non_utf8_main_file_is_a_model_error() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("latin1.bg"),
        b"model M { param caf\xe9 = 1; }\n",
    )
    .unwrap();
    let out = bgc(tmp.path(), &["check", "latin1.bg"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("not valid UTF-8"), "{}", stderr(&out));
}

/// A library file defining `fn gain(x) = VALUE * x;`, and a model whose source uses it.
fn lib_file(value: &str) -> String {
    format!("/// A constant gain.\nfn gain(x) = {value} * x;\n")
}

const USES_PARTS: &str = "\
use parts::gain;
model M {
    Se src (e = gain(1));
    1 loop;
    R res (r = 1);
    C cap (c = 1);
    src -> loop;
    loop -> res;
    loop -> cap;
    output f = res.f;
    experiment { stop = 0.1; interval = 0.1; }
}
";

/// The `f` column at t = 0 of `bgc sim`: the source's effort over r = 1, since the
/// capacitor starts empty.
fn sim_gain(dir: &Path, args: &[&str]) -> Result<f64, String> {
    let mut all = vec!["sim", "main.bg"];
    all.extend_from_slice(args);
    let out = bgc(dir, &all);
    if out.status.code() != Some(0) {
        return Err(stderr(&out));
    }
    Ok(rows(&stdout(&out))[0][1])
}

#[test]
fn imports_resolve_relative_then_lib_then_bgc_path() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write(dir, "proj/main.bg", USES_PARTS);
    write(dir, "lib/parts.bg", &lib_file("2"));
    let proj = dir.join("proj");
    assert_eq!(sim_gain(&proj, &["--lib", "../lib"]).unwrap(), 2.0);
    write(dir, "proj/parts.bg", &lib_file("3"));
    assert_eq!(
        sim_gain(&proj, &["--lib", "../lib"]).unwrap(),
        3.0,
        "relative file wins"
    );
    std::fs::remove_file(dir.join("proj/parts.bg")).unwrap();

    // BGC_PATH comes after --lib.
    write(dir, "env/parts.bg", &lib_file("5"));
    let run_env = |args: &[&str]| {
        let mut all = vec!["sim", "main.bg"];
        all.extend_from_slice(args);
        let out = Command::new(env!("CARGO_BIN_EXE_bgc"))
            .args(&all)
            .current_dir(&proj)
            .env(
                "BGC_PATH",
                format!("/nonexistent:{}", dir.join("env").display()),
            )
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        rows(&stdout(&out))[0][1]
    };
    assert_eq!(run_env(&[]), 5.0);
    assert_eq!(run_env(&["--lib", "../lib"]), 2.0);

    // Not found anywhere: an error at the `use`, naming the places tried.
    let err = sim_gain(&proj, &[]).unwrap_err();
    assert!(err.contains("parts.bg"), "{err}");
}

#[test]
fn stdlib_override_replaces_the_embedded_library() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    write(
        dir,
        "main.bg",
        &USES_PARTS.replace("use parts::gain;", "use stdlib::extra::gain;"),
    );
    write(dir, "mystd/extra.bg", &lib_file("7"));
    assert_eq!(sim_gain(dir, &["--stdlib", "mystd"]).unwrap(), 7.0);
    // The embedded library has no `extra` module.
    assert!(sim_gain(dir, &[]).is_err());
}

#[test]
fn check_is_clean_for_a_good_model() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(tmp.path(), &["check", "rc.bg"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
}

#[test]
fn freq_matches_the_first_order_transfer_function() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "driven.bg", DRIVEN_RC);
    let out = bgc(
        tmp.path(),
        &[
            "freq",
            "driven.bg",
            "--input",
            "src",
            "--output",
            "q",
            "--from",
            "0.01",
            "--to",
            "100",
            "--points",
            "9",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = stdout(&out);
    assert_eq!(csv.lines().next(), Some("w,magnitude,phase_deg"));
    let data = rows(&csv);
    assert_eq!(data.len(), 9);
    // Q/E = 1 / (s + 1/2) with r = 1, c = 2: |H| = 1/sqrt(w² + 1/4), ∠H = −atan(2w).
    for (i, row) in data.iter().enumerate() {
        let w = 0.01 * 10f64.powf(i as f64 / 2.0);
        assert!((row[0] - w).abs() < 1e-9 * w);
        let magnitude = 1.0 / (w * w + 0.25).sqrt();
        assert!(
            (row[1] - magnitude).abs() < 1e-5 * magnitude,
            "w = {w}: {} vs {magnitude}",
            row[1]
        );
        assert!(
            (row[2] + (2.0 * w).atan().to_degrees()).abs() < 1e-3,
            "w = {w}: {}",
            row[2]
        );
    }
    // One pole at −1/(r c) = −0.5: wn = 0.5, ζ = 1.
    assert!(stderr(&out).contains("wn = 0.500000"), "{}", stderr(&out));
}

#[test]
fn freq_names_the_lack_of_outputs_rather_than_an_empty_list() {
    // A resistor on a source: no states, no outputs, so nothing can be measured.
    let tmp = tempfile::tempdir().unwrap();
    let text = "model S { Se s (e = 1); 1 j; R r (r = 2); s -> j; j -> r; }";
    write(tmp.path(), "static.bg", text);
    let args = ["freq", "static.bg", "--input", "s", "--output", "x"];
    let out = bgc(tmp.path(), &args);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("the model has neither outputs nor states"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn sweep_reports_each_grid_point_in_order() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let args = [
        "sweep",
        "rc.bg",
        "--param",
        "c=0.5,1",
        "--param",
        "q0=1,2,3",
        "-o",
        "sweep.csv",
    ];
    let out = bgc(tmp.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = std::fs::read_to_string(tmp.path().join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("c,q0,q_amplitude,q_max_abs"));
    let data = rows(&csv);
    assert_eq!(data.len(), 6);
    let mut i = 0;
    for c in [0.5, 1.0] {
        for q0 in [1.0, 2.0, 3.0] {
            let row = &data[i];
            assert_eq!((row[0], row[1]), (c, q0));
            // Decay: the maximum is the initial charge; over the last 20% (t ∈ [0.8, 1],
            // sampled every 0.1) half the drop is between (q(0.9) − q(1))/2 and
            // (q(0.8) − q(1))/2 depending on whether t = 0.8 falls in the window.
            assert!((row[3] - q0).abs() < 1e-9, "{row:?}");
            let q = |t: f64| q0 * (-t / c).exp();
            let (lo, hi) = ((q(0.9) - q(1.0)) / 2.0, (q(0.8) - q(1.0)) / 2.0);
            assert!(
                row[2] > lo - 1e-6 && row[2] < hi + 1e-6,
                "{row:?} not in [{lo}, {hi}]"
            );
            i += 1;
        }
    }
    // Parallel runs are deterministic: the same sweep gives the same file.
    let again = bgc(tmp.path(), &args);
    assert_eq!(again.status.code(), Some(0));
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("sweep.csv")).unwrap(),
        csv
    );
}

#[test]
fn plot_writes_a_png_beside_the_output() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(tmp.path(), &["sim", "rc.bg", "-o", "run.csv", "--plot"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let png = std::fs::read(tmp.path().join("run.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[cfg(unix)]
#[test]
fn a_plot_file_gets_the_same_permissions_as_the_csv() {
    use std::os::unix::fs::PermissionsExt;
    // Both are results the user shares; the plot was left private (0600).
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let args = ["sim", "rc.bg", "-o", "run.csv", "--plot", "run.svg"];
    let out = bgc(tmp.path(), &args);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let mode = |name: &str| {
        let meta = std::fs::metadata(tmp.path().join(name)).unwrap();
        meta.permissions().mode() & 0o777
    };
    assert_eq!(mode("run.svg"), mode("run.csv"));
}

#[test]
fn an_unknown_plot_format_is_refused_before_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    let out = bgc(
        tmp.path(),
        &["sim", "rc.bg", "-o", "run.csv", "--plot", "run.jpg"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("use .png or .svg"),
        "{}",
        stderr(&out)
    );
    // Refused up front: no run, so no CSV either.
    assert!(!tmp.path().join("run.csv").exists());
}

#[test]
fn freq_refuses_an_unknown_plot_format_before_writing_the_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let lowpass = "model Lp { Se src (e = 1); 1 j; R res (r = 1); C cap (c = 1); \
                   src -> j; j -> res; j -> cap; output q = cap.q; }";
    write(tmp.path(), "lp.bg", lowpass);
    let args = [
        "freq", "lp.bg", "--input", "src", "--output", "q", "-o", "bode.csv", "--plot", "bode.jpg",
    ];
    let out = bgc(tmp.path(), &args);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("use .png or .svg"),
        "{}",
        stderr(&out)
    );
    assert!(!tmp.path().join("bode.csv").exists());
}

#[test]
fn an_unwritable_output_names_the_file_asked_for_not_a_temporary() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    for args in [
        &["sim", "rc.bg", "-o", "missing/run.csv"][..],
        &["sim", "rc.bg", "-o", "run.csv", "--plot", "missing/run.png"][..],
    ] {
        let out = bgc(tmp.path(), args);
        assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains("`missing/run."), "{err}");
        assert!(!err.contains(".tmp") && !err.contains(".bgc-plot"), "{err}");
        assert!(!err.contains("cannot write the plot: cannot"), "{err}");
    }
}

/// A tank filled at a unit rate, q(t) = t exactly, whose experiment reads params:
/// `stop = T` (or `T2 = 2*T`), `interval = T/100`.
const RAMP: &str = "\
/// A tank filled at a unit rate.
model Ramp {
    param T = 2;
    param T2 = 2*T;
    Sf src (f = 1);
    C tank (c = 1);
    src -> tank;
    output q = tank.q;
    experiment { stop = STOP; interval = T/100; tolerance = 1e-10; }
}
";

fn ramp(stop: &str) -> String {
    RAMP.replace("STOP", stop)
}

/// Checks a run of the ramp that should stop at `t_end` with 100 intervals: 101 rows
/// t = k·t_end/100 (k = 0…100) under the `t,q` header, and q = t on each.
fn assert_ramp_run(csv: &str, t_end: f64) {
    assert_eq!(csv.lines().next(), Some("t,q"), "{csv}");
    let data = rows(csv);
    assert_eq!(data.len(), 101, "{csv}");
    for (k, row) in data.iter().enumerate() {
        let t = k as f64 * t_end / 100.0;
        assert!(
            (row[0] - t).abs() < 1e-12 * t_end,
            "row {k}: {row:?}, t = {t}"
        );
        assert!((row[1] - row[0]).abs() < 1e-8, "q = t fails: {row:?}");
    }
    assert_eq!(data[100][0], t_end, "the last row is not at the end time");
}

#[test]
fn experiment_settings_follow_param_overrides() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "ramp.bg", &ramp("T"));
    // The defaults first: T = 2.
    let out = bgc(tmp.path(), &["sim", "ramp.bg"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_ramp_run(&stdout(&out), 2.0);
    // `stop = T; interval = T/100` follow `--param T=4`: to t = 4 in steps of 0.04.
    let out = bgc(
        tmp.path(),
        &["sim", "ramp.bg", "--param", "T=4", "-o", "out.csv"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = std::fs::read_to_string(tmp.path().join("out.csv")).unwrap();
    assert_eq!(csv.lines().count(), 102, "a header and 101 rows: {csv}");
    assert_ramp_run(&csv, 4.0);
    // The flags still win over the experiment block.
    let out = bgc(
        tmp.path(),
        &[
            "sim",
            "ramp.bg",
            "--param",
            "T=4",
            "--t-end",
            "1",
            "--interval",
            "0.5",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let times: Vec<f64> = rows(&stdout(&out)).iter().map(|r| r[0]).collect();
    assert_eq!(times, [0.0, 0.5, 1.0]);
}

#[test]
fn a_setting_from_a_derived_param_follows_its_source() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "ramp.bg", &ramp("T2"));
    // T2 = 2·T: with T = 3 the run ends at 6, sampled every T/100 = 0.03, so 201 rows.
    let out = bgc(tmp.path(), &["sim", "ramp.bg", "--param", "T=3"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let data = rows(&stdout(&out));
    assert_eq!(data.len(), 201);
    assert_eq!(data[200][0], 6.0);
    assert!((data[200][1] - 6.0).abs() < 1e-8, "{:?}", data[200]);
    assert!((data[1][0] - 0.03).abs() < 1e-15, "{:?}", data[1]);
}

#[test]
fn an_overridden_setting_out_of_range_is_a_usage_error() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "ramp.bg", &ramp("T"));
    let out = bgc(tmp.path(), &["sim", "ramp.bg", "--param", "T=-1"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("the end time (-1) must be after the start time (0)"),
        "{}",
        stderr(&out)
    );
    // In a sweep, the point is named, and no run starts.
    let out = bgc(
        tmp.path(),
        &["sweep", "ramp.bg", "--param", "T=1,-2", "-o", "sweep.csv"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("at T=-2: the end time (-2) must be after the start time (0)"),
        "{}",
        stderr(&out)
    );
    assert!(!tmp.path().join("sweep.csv").exists());
    // A setting that reads time is a model error with its span.
    write(tmp.path(), "timed.bg", &ramp("t"));
    let out = bgc(tmp.path(), &["sim", "timed.bg"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("the experiment setting `stop` must be constant, but reads time")
            && stderr(&out).contains("timed.bg:9:25"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn each_sweep_point_runs_to_its_own_stop() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "ramp.bg", &ramp("T"));
    let out = bgc(
        tmp.path(),
        &["sweep", "ramp.bg", "--param", "T=1,2", "-o", "-"],
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = stdout(&out);
    assert_eq!(csv.lines().next(), Some("T,q_amplitude,q_max_abs"));
    let data = rows(&csv);
    assert_eq!(data.len(), 2, "{csv}");
    for (row, t_end) in data.iter().zip([1.0, 2.0]) {
        // q = t: max |q| is q(T) = T, and over the last 20% (t ≥ 0.8 T, samples every
        // T/100) half the rise is (T − 0.8 T)/2 = 0.1 T, or one sample less, 0.095 T.
        assert_eq!(row[0], t_end);
        assert!((row[2] - t_end).abs() < 1e-8, "{row:?}");
        assert!(
            row[1] > 0.095 * t_end - 1e-8 && row[1] < 0.1 * t_end + 1e-8,
            "{row:?}"
        );
    }
}

#[test]
fn doc_model_documents_one_item_and_refuses_an_unknown_one() {
    let tmp = tempfile::tempdir().unwrap();
    let lib = "/// First.\ncapsule A { port p; C c (k = 1); p -> c; }\n\
               /// Second.\ncapsule B { port p; R r (r = 2); p -> r; }\nfn f(x) = 2 * x;\n";
    write(tmp.path(), "lib.bg", lib);
    let all = bgc(tmp.path(), &["doc", "lib.bg"]);
    assert_eq!(all.status.code(), Some(0), "{}", stderr(&all));
    assert!(stdout(&all).contains("capsule A") && stdout(&all).contains("fn f(x)"));
    let one = bgc(tmp.path(), &["doc", "lib.bg", "--model", "B"]);
    assert_eq!(one.status.code(), Some(0), "{}", stderr(&one));
    assert_eq!(
        stdout(&one).trim_end(),
        "capsule B\n    Second.\n  ports: p (in)"
    );
    let unknown = bgc(tmp.path(), &["doc", "lib.bg", "--model", "Nope"]);
    assert_eq!(unknown.status.code(), Some(2), "{}", stderr(&unknown));
    assert!(
        stderr(&unknown).contains("has no item `Nope`; its items: A, B, f"),
        "{}",
        stderr(&unknown)
    );
    assert!(stdout(&unknown).is_empty());
}

#[test]
fn a_closed_stderr_keeps_the_exit_code() {
    // `bgc check bad.bg 2>&1 | head -1`: the reader goes away before bgc has written its
    // diagnostics. `eprintln!` panicked on the failed write and the exit code became 101.
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "rc.bg", RC);
    write(tmp.path(), "bad.bg", "model Bad { R r (r = 1); }\n");
    for (args, code) in [
        (&["check", "bad.bg"][..], 1),
        (&["sim", "rc.bg", "-o", "rc.csv"][..], 0),
        (&["sim", "missing.bg"][..], 2),
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let status = Command::new(env!("CARGO_BIN_EXE_bgc"))
            .args(args)
            .current_dir(tmp.path())
            .env_remove("BGC_PATH")
            .stderr(writer)
            .status()
            .unwrap();
        assert_eq!(status.code(), Some(code), "bgc {args:?}");
    }
}
