//! The surface of LANGUAGE.md (§1 names and imports, §5 functions and units, §6 events,
//! §7 outputs, §10 the stdlib) probed as an unseen user would: small new models under
//! `tests/data/blind_surface/`, each value derived by hand in the test beside it.

use std::f64::consts::{LN_2, PI};

use bgc_cli::args::{Cli, Command, SolverArgs};
use bgc_cli::commands::sim;
use bgc_compiler::codegen;
use bgc_runtime::SimError;
use bgc_tests::compile::check_file;
use clap::Parser;

use crate::closed_form::{build_model, column, simulate};

const DIR: &str = "data/blind_surface";

/// `bgc check` on a file of this folder: the rendered diagnostics and summary.
fn checked(name: &str) -> String {
    check_file(&std::path::Path::new(DIR).join(name)).rendered
}

/// One run of a file of this folder with its own experiment; each output's column.
fn run(name: &str) -> (Vec<f64>, impl Fn(&str) -> Vec<f64>) {
    let system = build_model(&format!("tests/{DIR}/{name}"));
    let trace = simulate(&system, &[], &SolverArgs::default());
    let t = trace.t.clone();
    (t, move |output: &str| column(&trace, &system, output))
}

/// The value of output `name` in the last row, for models whose outputs are constant.
fn last(columns: &impl Fn(&str) -> Vec<f64>, name: &str) -> f64 {
    *columns(name).last().unwrap()
}

fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got}, want {want} (±{tol})"
    );
}

#[test]
fn experiment_settings_no_run_can_use_are_model_errors_at_their_spans() {
    // Each was accepted by `bgc check` and refused only as a usage error (exit 2, no
    // span) when `bgc sim` started.
    let text = checked("bad_experiment.bg");
    for (at, message) in [
        ("8:50", "the output interval must be positive, got 0"),
        ("8:65", "the relative tolerance must be positive"),
        ("8:81", "unknown solver `bfd`"),
        ("8:36", "the stop time (1) must be after the start time (2)"),
    ] {
        assert!(text.contains(message), "no `{message}` in:\n{text}");
        assert!(
            text.contains(&format!("bad_experiment.bg:{at}")),
            "`{message}` not at {at}:\n{text}"
        );
    }
    assert!(text.contains("(4 errors)"), "{text}");
}

#[test]
fn a_function_naming_one_parameter_twice_is_an_error() {
    // `fn f(x, x) = x` read one of the two and silently dropped the other argument.
    let text = checked("repeated_fn_param.bg");
    assert!(
        text.contains("error[R017]: function `f` names its parameter `x` twice"),
        "{text}"
    );
    assert!(text.contains("repeated_fn_param.bg:2:9"), "{text}");
}

#[test]
fn every_builtin_function_and_operator_precedence_by_hand() {
    let (_, columns) = run("functions.bg");
    let expected = [
        ("atan2_q1", PI / 4.0),
        ("atan2_q2", 3.0 * PI / 4.0),
        ("atan2_q3", -3.0 * PI / 4.0),
        ("atan2_q4", -PI / 4.0),
        ("atan2_neg_x_axis", PI),
        ("atan2_pos_y_axis", PI / 2.0),
        ("sign_zero", 0.0),
        ("sign_neg", -1.0),
        ("sign_pos", 1.0),
        ("min_", -2.0),
        ("max_", 3.0),
        ("hypot_", 5.0),
        ("log10_", 3.0),
        ("log_exp", 2.0),
        ("floor_neg", -3.0),
        ("ceil_neg", -2.0),
        ("floor_pos", 2.0),
        ("ceil_pos", 3.0),
        ("abs_", 4.5),
        ("sqrt_", 4.0),
        ("sin_", 1.0),
        ("cos_", -1.0),
        ("tan_", 0.0),
        ("asin_", PI / 2.0),
        ("acos_", PI),
        ("atan_", PI / 4.0),
        ("sinh_", 0.0),
        ("cosh_", 1.0),
        ("tanh_", 0.0),
        // Unary minus binds looser than `^`; `^` is right-associative.
        ("neg_square", -4.0),
        ("right_assoc_power", 512.0),
        ("paren_square", 4.0),
        ("neg_exponent", 0.5),
        ("neg_neg_exponent", -0.25),
        ("left_assoc_sub", 5.0),
        ("left_assoc_div", 2.0),
        ("power_before_mul", 18.0),
        ("nested_if", 20.0),
        ("else_if", 2.0),
        ("and_not", 1.0),
        ("or_ge", 1.0),
        // `and` binds tighter than `or`, `not` tighter than `and`.
        ("and_before_or", 1.0),
        ("not_before_and", 0.0),
        // h(1, 2) = g(1)·g(2) = 3·5.
        ("fn_calls_fn", 15.0),
    ];
    for (name, want) in expected {
        assert_close(name, last(&columns, name), want, 1e-15);
    }
}

#[test]
fn every_unit_name_and_prefix_converts_to_si() {
    let (_, columns) = run("units.bg");
    let expected = [
        ("kn_per_m", 1e3),
        ("kg_m2", 1.0),
        ("mm2", 1e-6),
        ("bar_", 1e5),
        ("deg_", PI),
        ("rpm_", 2.0 * PI),
        ("litre", 1e-3),
        ("minute", 60.0),
        ("hour", 3600.0),
        ("milliohm", 1e-3),
        ("microfarad", 1e-6),
        ("gigapascal", 1e9),
        ("gram", 1e-3),
        ("candela", 1.0),
        ("mole", 1.0),
        ("accel", 1.0),
        ("damping", 1.0),
        ("per_second", 1.0),
        ("centimetre", 1e-2),
        ("nanofarad", 1e-9),
        ("megahertz", 1e6),
        ("kilojoule", 1e3),
        ("milliamp", 1e-3),
        ("kelvin", 1.0),
        ("kilowatt", 1e3),
        ("millihenry", 1e-3),
        ("microcoulomb", 1e-6),
        ("milligram", 1e-6),
        ("km_per_h", 10.0),
        ("ml_per_min", 1e-6),
        ("per_mm", 1e3),
        ("kilovolt", 1e3),
        ("kiloohm", 1e3),
        ("megapascal", 1e6),
        ("cm3", 1e-6),
        ("deg_per_s", PI / 180.0),
        ("newton_metre", 1.0),
        ("watt_per_volt", 1.0),
        ("hertz", 1.0),
        ("radian", 1.0),
        ("ampere", 1.0),
        ("joule", 1.0),
        ("pascal", 1.0),
    ];
    for (name, want) in expected {
        assert_close(name, last(&columns, name), want, 1e-12 * want.abs());
    }
}

#[test]
fn road_profiles_follow_their_formulas() {
    // bump: h·sin(π v/l (t − t0)) on [t0, t0 + l/v], its derivative π h v/l cos(…);
    // sine: a sin(w t), a w cos(w t).
    let (t, columns) = run("road_profiles.bg");
    let (b, bv, sn, sv) = (columns("b"), columns("bv"), columns("sn"), columns("sv"));
    let (h, l, v, t0, a, w) = (0.1, 2.0, 4.0, 0.5, 0.2, 3.0);
    for i in 0..t.len() {
        let s = t[i];
        // The rows at the bump's ends are left out: a row at an event instant holds
        // the value before the switch.
        if (s - t0).abs() < 1e-12 || (s - (t0 + l / v)).abs() < 1e-12 {
            continue;
        }
        let on = s > t0 && s < t0 + l / v;
        let phase = PI * v / l * (s - t0);
        let (want_b, want_bv) = if on {
            (h * phase.sin(), PI * h * v / l * phase.cos())
        } else {
            (0.0, 0.0)
        };
        assert_close(&format!("bump({s})"), b[i], want_b, 1e-14);
        assert_close(&format!("bump_velocity({s})"), bv[i], want_bv, 1e-14);
        assert_close(&format!("sine({s})"), sn[i], a * (w * s).sin(), 1e-14);
        assert_close(
            &format!("sine_velocity({s})"),
            sv[i],
            a * w * (w * s).cos(),
            1e-14,
        );
    }
    assert_eq!(t.len(), 13, "rows every 0.125 s over [0, 1.5]");
}

#[test]
fn a_state_relation_switches_at_the_closed_form_crossing() {
    // q = 1 − e^{−t} crosses 0.5 at ln 2: clock.q = t − ln 2 after it, for both the
    // event and the `noevent` spelling; only the first is an event.
    let system = build_model(&format!("tests/{DIR}/state_event.bg"));
    let trace = simulate(&system, &[], &SolverArgs::default());
    let (since, quiet) = (
        column(&trace, &system, "since"),
        column(&trace, &system, "since_noevent"),
    );
    for (i, &s) in trace.t.iter().enumerate() {
        let want = (s - LN_2).max(0.0);
        assert_close(&format!("since({s})"), since[i], want, 1e-9);
        assert_close(&format!("since_noevent({s})"), quiet[i], want, 1e-8);
    }
    assert_eq!(trace.events.len(), 1, "noevent(...) made an event");
    let at = trace.events[0].t;
    assert_close("the crossing", at, LN_2, 1e-9);
}

#[test]
fn relations_of_time_alone_switch_at_their_instants() {
    // t² > 0.09 at 0.3; sin t > 0.5 on (π/6, 5π/6); t > 2·t0 + 0.1 at 0.6.
    let (t, columns) = run("time_events.bg");
    let (square, wave, late) = (
        columns("since_square"),
        columns("since_wave"),
        columns("since_late"),
    );
    let on = |s: f64, from: f64, to: f64| (s.min(to) - from).max(0.0);
    for i in 0..t.len() {
        let s = t[i];
        assert_close(&format!("square({s})"), square[i], on(s, 0.3, 9.0), 1e-12);
        assert_close(
            &format!("wave({s})"),
            wave[i],
            on(s, PI / 6.0, 5.0 * PI / 6.0),
            3e-12,
        );
        assert_close(&format!("late({s})"), late[i], on(s, 0.6, 9.0), 1e-12);
    }
}

#[test]
fn stdlib_struts_tyre_and_mass_as_tabled() {
    let (t, columns) = run("stdlib_items.bg");
    let c = |name: &str| columns(name);
    let (c_max, c_min) = (3394.0, 339.4);
    for (i, &s) in t.iter().enumerate() {
        let at = |name: &str| format!("{name}({s})");
        // Strut: bottom rises at 1 m/s, top still: travel = t, rate = 1.
        assert_close(&at("travel"), c("travel")[i], s, 1e-9);
        assert_close(&at("rate"), c("rate")[i], 1.0, 1e-12);
        assert_close(&at("force"), c("force")[i], 100.0 * s + 7.0, 1e-7);
        assert_close(&at("damper_force"), c("damper_force")[i], 7.0, 1e-9);
        // RSStrut: travel sin t, rate cos t: c_max only when sin t cos t < 0.
        let rs = if s.sin() * s.cos() < 0.0 {
            c_max
        } else {
            c_min
        };
        assert_close(&at("rs_damping"), c("rs_damping")[i], rs, 1e-9);
        assert_close(
            &at("rs_damper_force"),
            c("rs_damper_force")[i],
            rs * s.cos(),
            1e-6,
        );
        // SkyhookStrut: v_body = 0.5 − t against rate cos t.
        let sky = if (0.5 - s) * s.cos() < 0.0 {
            c_max
        } else {
            c_min
        };
        assert_close(&at("sky_damping"), c("sky_damping")[i], sky, 1e-9);
        assert_close(
            &at("sky_damper_force"),
            c("sky_damper_force")[i],
            sky * s.cos(),
            1e-6,
        );
        // Tyre: default k = 200 kN/m, c = 0.
        assert_close(&at("tyre_deflection"), c("tyre_deflection")[i], s, 1e-9);
        assert_close(&at("tyre_force"), c("tyre_force")[i], 2e5 * s, 1e-4);
        // Mass: default m = 20 kg, v0 = 1, under 10 N.
        assert_close(&at("v"), c("v")[i], 1.0 + s / 2.0, 1e-9);
        assert_close(&at("x"), c("x")[i], s + s * s / 4.0, 1e-9);
    }
    assert_eq!(t, [0.0, 1.0, 2.0]);
}

/// `bgc sim FILE ARGS… -o OUT.csv` through the CLI's own parser: the exit code, the
/// error message and the CSV.
fn sim_cli(name: &str, args: &[&str]) -> (u8, String, String) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let file = format!("{DIR}/{name}");
    let mut argv = vec!["bgc", "sim", file.as_str()];
    argv.extend(args);
    argv.extend(["-o", out.to_str().unwrap()]);
    let cli = match Cli::try_parse_from(&argv) {
        Ok(cli) => cli,
        Err(err) => return (2, err.to_string(), String::new()),
    };
    let Command::Sim(args) = cli.command else {
        unreachable!("a sim command line")
    };
    let (code, message) = match sim::run(&args) {
        Ok(()) => (0, String::new()),
        Err(err) => (err.code, err.message.unwrap_or_default()),
    };
    (
        code,
        message,
        std::fs::read_to_string(&out).unwrap_or_default(),
    )
}

#[test]
fn numeric_flags_take_negative_numbers() {
    // The run starts at t = −2; `--t-end -1` stops it halfway. clap took `-1` for a flag
    // and refused the command line ("unexpected argument '-1' found").
    let (code, message, csv) = sim_cli("negative_start.bg", &["--t-end", "-1"]);
    assert_eq!(code, 0, "{message}");
    let rows: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|row| {
            let (t, q) = row.split_once(',').unwrap();
            (t.parse().unwrap(), q.parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 3, "{csv}");
    for (i, &(t, q)) in rows.iter().enumerate() {
        assert_eq!(t, -2.0 + 0.5 * i as f64);
        assert_close(&format!("q({t})"), q, t + 2.0, 1e-12);
    }
    // A negative tolerance reaches the check that names it.
    let (code, message, _) = sim_cli("negative_start.bg", &["--rtol", "-1"]);
    assert_eq!(code, 2);
    assert!(
        message.contains("the relative tolerance must be positive, got -1"),
        "{message}"
    );
}

#[test]
fn outputs_follow_the_sliding_motion() {
    // While sliding, an output of one side alone contradicted the states: a stuck block
    // showed the full Coulomb force and a net force of −0.3 N at constant velocity.
    let (t, columns) = run("stuck_block.bg");
    let (v, friction, net) = (
        columns("v"),
        columns("friction_force"),
        columns("net_force"),
    );
    let stop = 10.0 / 3.0;
    for (i, &s) in t.iter().enumerate() {
        let (want_v, want_friction, want_net) = if s < stop {
            (1.0 - 0.3 * s, 0.5, -0.3)
        } else {
            (0.0, 0.2, 0.0)
        };
        assert_close(&format!("v({s})"), v[i], want_v, 1e-8);
        assert_close(&format!("friction({s})"), friction[i], want_friction, 1e-8);
        assert_close(&format!("net({s})"), net[i], want_net, 1e-8);
    }
    let (t, columns) = run("relay_slide.bg");
    let (q, flow) = (columns("q"), columns("flow"));
    for (i, &s) in t.iter().enumerate() {
        let (want_q, want_flow) = if s < 1.0 { (1.0 - s, -1.0) } else { (0.0, 0.0) };
        assert_close(&format!("q({s})"), q[i], want_q, 1e-8);
        // The row at t = 1 itself holds the value before the switch.
        if s != 1.0 {
            assert_close(&format!("flow({s})"), flow[i], want_flow, 1e-8);
        }
    }
}

#[test]
fn radau5_steps_across_a_jump_inside_noevent() {
    // The same crossing at ln 2 under radau5: its Newton iteration refused every step
    // across the `noevent` jump ("failed to converge") and the run stopped at t = ln 2.
    let system = build_model(&format!("tests/{DIR}/state_event.bg"));
    let solver = SolverArgs {
        solver: Some("radau5".into()),
        ..SolverArgs::default()
    };
    let trace = simulate(&system, &[], &solver);
    let (q, since, quiet) = (
        column(&trace, &system, "q"),
        column(&trace, &system, "since"),
        column(&trace, &system, "since_noevent"),
    );
    assert_eq!(trace.t.last(), Some(&2.0));
    for (i, &s) in trace.t.iter().enumerate() {
        let want = (s - LN_2).max(0.0);
        assert_close(&format!("q({s})"), q[i], 1.0 - (-s).exp(), 1e-9);
        assert_close(&format!("since({s})"), since[i], want, 1e-8);
        assert_close(&format!("since_noevent({s})"), quiet[i], want, 1e-8);
    }
}

#[test]
fn a_stiff_solvers_newton_failure_is_not_called_an_algebraic_loop() {
    // radau5's own iteration failing was reported as "the Newton iteration of an
    // algebraic loop failed to converge", in models without any loop.
    let system = build_model(&format!("tests/{DIR}/state_event.bg"));
    let message = bgc_cli::run::describe(&SimError::NewtonFailure { t: 1.0 }, &system, &[]);
    assert!(
        !message.contains("algebraic loop") && message.contains("stiff solver"),
        "{message}"
    );
    // The generated binary words it the same.
    let options = codegen::Options {
        runtime: codegen::RuntimeDep::Version("0".into()),
        crate_name: "state_event".into(),
    };
    let krate = codegen::emit(&system, &options);
    assert!(
        krate.files.iter().any(|(_, text)| text.contains(&message)),
        "the generated crate does not say `{message}`"
    );
}

#[test]
fn bgc_doc_shows_the_doc_comment_of_a_port() {
    // The comment before `port a;` was kept by the parser and dropped by `bgc doc`.
    let mut world = bgc_compiler::MemoryWorld::new();
    let text = std::fs::read_to_string(format!("{DIR}/documented_ports.bg")).unwrap();
    let main = world.add_file("documented_ports.bg", &text);
    let (items, diags) = bgc_compiler::frontend::library_items(&mut world, main);
    assert!(diags.is_empty(), "{diags:?}");
    let shown = bgc_cli::commands::doc::format_item(&items[0]);
    assert_eq!(
        shown,
        "capsule Lever\n    A lever between two shafts.\n  port a (in)  // Driving side.\n  \
         port b (out)\n  param n = 2  // Ratio [-].\n"
    );
}

/// `bgc ARGS…` (freq or sweep) through the CLI's own parser: exit code and message.
fn freq_or_sweep(argv: &[&str]) -> (u8, String) {
    let cli = Cli::try_parse_from(argv).expect("a valid command line");
    let outcome = match &cli.command {
        Command::Freq(args) => bgc_cli::commands::freq::run(args),
        Command::Sweep(args) => bgc_cli::commands::sweep::run(args),
        _ => unreachable!("freq or sweep"),
    };
    match outcome {
        Ok(()) => (0, String::new()),
        Err(err) => (err.code, err.message.unwrap_or_default()),
    }
}

#[test]
fn freq_and_sweep_refuse_a_json_output_they_cannot_write() {
    // Both wrote CSV under the `.json` name (where `bgc sim` writes JSON), exit 0.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.json");
    let (file, out_arg) = (format!("{DIR}/time_events.bg"), out.to_str().unwrap());
    let freq = [
        "bgc",
        "freq",
        &file,
        "--input",
        "late",
        "--output",
        "since_late",
        "-o",
        out_arg,
    ];
    let sweep = [
        "bgc",
        "sweep",
        &file,
        "--param",
        "t0=0.25,0.5",
        "-o",
        out_arg,
    ];
    for (argv, command) in [(&freq[..], "freq"), (&sweep[..], "sweep")] {
        let (code, message) = freq_or_sweep(argv);
        assert_eq!(code, 2, "{command}: {message}");
        assert!(
            message.contains(&format!("`bgc {command}` writes CSV only")),
            "{message}"
        );
        assert!(!out.exists(), "{command} wrote {}", out.display());
    }
}

#[test]
fn a_name_wrong_only_in_case_gets_the_right_hint() {
    // By edit distance alone the kind `r` suggested `0`, `1`, `C`; `SIN` got no hint
    // (three edits from `sin`); `T` suggested `a`, `b`, `s` before `t`.
    let text = checked("case_hints.bg");
    for hint in [
        "did you mean `R`?",
        "did you mean `sin`?",
        "did you mean `t`?",
    ] {
        assert!(text.contains(hint), "no `{hint}` in:\n{text}");
    }
}

#[test]
fn a_unit_power_without_its_caret_gets_a_hint_with_it() {
    // `[mm2]` suggested `mm`, `mA`, `mC`.
    let text = checked("unit_power_hint.bg");
    for hint in [
        "a power is written with `^`: `mm^2`",
        "a power is written with `^`: `cm^3`",
    ] {
        assert!(text.contains(hint), "no `{hint}` in:\n{text}");
    }
    assert!(text.contains("unknown unit `mm2`"), "{text}");
}

#[test]
fn a_sweep_point_without_rows_has_no_measures() {
    // Its max |value| was written as 0, as if measured, beside a NaN amplitude.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep.csv");
    let file = format!("{DIR}/sweep_failing_point.bg");
    let argv = [
        "bgc",
        "sweep",
        &file,
        "--param",
        "c=0,1",
        "-o",
        out.to_str().unwrap(),
    ];
    let (code, message) = freq_or_sweep(&argv);
    assert_eq!(code, 3, "{message}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // Columns: c, q_amplitude, q_max_abs, i_amplitude, i_max_abs.
    assert_eq!(rows.len(), 2, "{csv}");
    assert_eq!(rows[0][0], 0.0);
    assert!(rows[0][1..].iter().all(|v| v.is_nan()), "{csv}");
    // c = 1: both start at 2 and fall; the last fifth holds one row, so no swing.
    assert_eq!(rows[1], [1.0, 0.0, 2.0, 0.0, 2.0], "{csv}");
}
