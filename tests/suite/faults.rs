//! Numerical faults end a run the same way (LANGUAGE.md §6, §8): exit 3, a message
//! naming the time and the cause, and the rows computed so far written to the output
//! file with an `# incomplete:` marker. Each model is run through `bgc sim`'s library
//! entry (`bgc_cli::commands::sim::run`), so no process is spawned.

use bgc_cli::args::{Backend, ModelArgs, SimArgs, SolverArgs};
use bgc_cli::commands::sim;

/// How a faulty run ended, as the user sees it.
pub struct Stopped {
    pub code: u8,
    pub message: String,
    pub csv: String,
}

/// Write `text` as a model in a fresh folder and `bgc sim` it to a CSV there.
pub fn sim_fault(text: &str, solver: SolverArgs) -> Stopped {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fault.bg");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("out.csv");
    let args = SimArgs {
        model: ModelArgs {
            file,
            model: None,
            libs: Vec::new(),
            stdlib: None,
        },
        solver,
        params: Vec::new(),
        out: Some(out.clone()),
        plot: None,
        backend: Backend::Interp,
    };
    let outcome = sim::run(&args);
    let csv = std::fs::read_to_string(&out).unwrap_or_default();
    match outcome {
        Ok(()) => Stopped {
            code: 0,
            message: String::new(),
            csv,
        },
        Err(err) => Stopped {
            code: err.code,
            message: err.message.unwrap_or_default(),
            csv,
        },
    }
}

pub fn solver(t_end: f64) -> SolverArgs {
    SolverArgs {
        t_end: Some(t_end),
        ..SolverArgs::default()
    }
}

/// The time named in "simulation stopped at t = T: …".
fn stop_time(message: &str) -> f64 {
    let rest = message
        .split("stopped at t = ")
        .nth(1)
        .unwrap_or_else(|| panic!("no stop time in {message:?}"));
    rest.split(':').next().unwrap().trim().parse().unwrap()
}

/// Exit 3; the message names `cause`; the CSV has its header, at least `min_rows`
/// rows, every row before the stop time, and ends with the incomplete marker.
pub fn assert_stopped(stopped: &Stopped, cause: &str, min_rows: usize) -> f64 {
    let Stopped { code, message, csv } = stopped;
    assert_eq!(
        *code,
        3,
        "exit code; message: {message}\ncsv tail: {}",
        tail(csv)
    );
    assert!(
        message.contains(cause),
        "cause `{cause}` not named in: {message}"
    );
    let t_stop = stop_time(message);
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines.first().is_some_and(|h| h.starts_with("t,")),
        "header: {}",
        tail(csv)
    );
    let last = lines.last().unwrap();
    assert!(
        last.starts_with("# incomplete: "),
        "not marked incomplete: {}",
        tail(csv)
    );
    let rows: Vec<f64> = lines[1..lines.len() - 1]
        .iter()
        .map(|row| row.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(rows.len() >= min_rows, "{} rows: {}", rows.len(), tail(csv));
    assert!(rows.iter().all(|&t| t <= t_stop), "rows after t = {t_stop}");
    t_stop
}

fn tail(csv: &str) -> String {
    let lines: Vec<&str> = csv.lines().collect();
    lines[lines.len().saturating_sub(3)..].join("\n")
}

/// A unit mass pushed by the effort `e`, its velocity recorded every 0.01 s.
pub fn pushed_mass(e: &str) -> String {
    format!(
        "model Fault {{\n    MSe push (e = {e});\n    I mass (m = 1);\n    push -> mass;\n    output v = mass.f;\n    experiment {{ interval = 0.01; }}\n}}\n"
    )
}

#[test]
fn zero_over_zero_stops_at_the_instant_it_appears() {
    // floor(t) − 1 is exactly 0 on [1, 2): the force is 0/0 = NaN from t = 1.
    let stopped = sim_fault(&pushed_mass("(floor(t) - 1)/(floor(t) - 1)"), solver(1.5));
    let t = assert_stopped(&stopped, "NaN", 50);
    assert!((1.0..=1.01).contains(&t), "stopped at {t}");
}

#[test]
fn sqrt_of_a_negative_names_the_state_and_time() {
    // The force sqrt(1 − t) is real until t = 1.
    let stopped = sim_fault(&pushed_mass("sqrt(1 - t)"), solver(2.0));
    let t = assert_stopped(&stopped, "mass.p", 90);
    assert!((0.99..=1.01).contains(&t), "stopped at {t}");
    // Before the fault the run is right: v(t) = ∫ sqrt(1 − s) ds = 2/3 (1 − (1 − t)^1.5).
    let row = stopped.csv.lines().find(|l| l.starts_with("0.5,")).unwrap();
    let v: f64 = row.split(',').nth(1).unwrap().parse().unwrap();
    assert!(
        (v - 2.0 / 3.0 * (1.0 - 0.5f64.powf(1.5))).abs() < 1e-5,
        "v(0.5) = {v}"
    );
}

#[test]
fn log_of_a_negative_stops_the_run() {
    // log(1 − t) → −∞ at t = 1 and is NaN after.
    let stopped = sim_fault(&pushed_mass("log(1 - t)"), solver(2.0));
    let t = assert_stopped(&stopped, "mass.p", 90);
    assert!((0.98..=1.01).contains(&t), "stopped at {t}");
}

#[test]
fn finite_time_blow_up_is_a_step_size_underflow_or_overflow() {
    // q̇ = q² from q = 1 blows up at t = 1: q = 1/(1 − t).
    let text = "model Blowup {\n    MSf feed (f = tank.q^2);\n    C tank (k = 1, q0 = 1);\n    feed -> tank;\n    output q = tank.q;\n}\n";
    let stopped = sim_fault(text, solver(2.0));
    // Either way the state that blows up is named: an underflow names the state
    // changing fastest against its tolerance (q̇ = q² → ∞ is the only one).
    let t = assert_stopped(&stopped, "`tank.q`", 10);
    assert!(
        (0.9..=1.0 + 1e-6).contains(&t),
        "stopped at {t}: {}",
        stopped.message
    );
}

#[test]
fn a_blow_up_beside_a_quiet_state_names_the_one_that_blows_up() {
    // ṗ = p² from p = 1 escapes at t = 1 (p = 1/(1 − t)); the R–C beside it decays as
    // e^{−t}, q(0) = 1, and must not be blamed.
    let text = "model TwoStates {\n    MSe drive (e = body.p^2);\n    I body (m = 1, p0 = 1);\n    drive -> body;\n    0 node;\n    C tank (c = 1, q0 = 1);\n    R drain (r = 1);\n    node -> tank;\n    node -> drain;\n}\n";
    let stopped = sim_fault(text, solver(2.0));
    let t = assert_stopped(&stopped, "`body.p`", 10);
    assert!(
        !stopped.message.contains("tank.q"),
        "blames the quiet state: {}",
        stopped.message
    );
    assert!(
        (0.99..=1.0 + 1e-6).contains(&t),
        "stopped at {t}: {}",
        stopped.message
    );
}

#[test]
fn an_algebraic_loop_without_solution_stops_naming_its_variable() {
    // The flow 0.5 + t is imposed on a damper whose law f = exp(−(e − 1)²) never
    // exceeds 1: the numeric inversion has a root until t = 0.5 and none after.
    let text = "model NoRoot {\n    MSf drive (f = 0.5 + t);\n    1 j;\n    R damper { f = exp(-(e - 1)*(e - 1)) };\n    C spring (k = 1);\n    drive -> j; j -> damper; j -> spring;\n    output force = damper.e;\n    experiment { interval = 0.01; }\n}\n";
    let stopped = sim_fault(text, solver(1.0));
    // At t = 0.5 the root e = 1 is double (zero slope) and beyond it there is none:
    // the stop names the loop's variable as a Newton failure, not the NaN it leaves.
    let t = assert_stopped(&stopped, "the algebraic loop in `damper.e`", 40);
    assert!(stopped.message.contains("Newton"), "{}", stopped.message);
    assert!(
        (0.49..=0.51).contains(&t),
        "stopped at {t}: {}",
        stopped.message
    );
}

#[test]
fn max_steps_stops_with_the_rows_so_far() {
    let text = "model Slow {\n    Se push (e = 1);\n    1 j;\n    I mass (m = 1);\n    C spring (k = 1);\n    push -> j; j -> mass; j -> spring;\n    output x = spring.q;\n}\n";
    let args = SolverArgs {
        t_end: Some(100.0),
        max_step: Some(0.01),
        max_steps: Some(500),
        ..SolverArgs::default()
    };
    let stopped = sim_fault(text, args);
    let t = assert_stopped(&stopped, "maximum number of steps (500)", 400);
    // 500 steps of at most 0.01 s.
    assert!(t <= 5.0 + 1e-9, "stopped at {t}");
    // Undamped spring under a unit force: x = 1 − cos t, checked on the last row.
    let rows: Vec<&str> = stopped
        .csv
        .lines()
        .filter(|l| !l.starts_with(['t', '#']))
        .collect();
    let last: Vec<f64> = rows
        .last()
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    assert!((last[1] - (1.0 - last[0].cos())).abs() < 1e-6, "{last:?}");
}

#[test]
fn timeout_stops_with_the_rows_so_far() {
    // 1e12 steps of 1e-3 s cannot finish within 0.3 s of wall time on any machine.
    let text = "model Long {\n    Se push (e = 1);\n    1 j;\n    I mass (m = 1);\n    R damper (r = 1);\n    push -> j; j -> mass; j -> damper;\n    output v = mass.f;\n}\n";
    let args = SolverArgs {
        t_end: Some(1e9),
        max_step: Some(1e-3),
        max_steps: Some(u64::MAX),
        timeout: Some(0.3),
        ..SolverArgs::default()
    };
    let stopped = sim_fault(text, args);
    assert_stopped(&stopped, "time limit", 1);
}

/// The CSV of a run that stopped is never mistaken for a complete one, and one that
/// finished has no marker: both sides of the check above.
#[test]
fn complete_runs_have_no_incomplete_marker() {
    let stopped = sim_fault(&pushed_mass("1"), solver(1.0));
    assert_eq!(stopped.code, 0, "{}", stopped.message);
    assert!(!stopped.csv.contains("# incomplete"));
    let last = stopped.csv.lines().last().unwrap();
    // v = t under a unit force on a unit mass.
    assert_eq!(last.split(',').next().unwrap().parse::<f64>().unwrap(), 1.0);
    let v: f64 = last.split(',').nth(1).unwrap().parse().unwrap();
    assert!((v - 1.0).abs() < 1e-9, "{v}");
}

#[test]
fn newton_from_a_stationary_guess_still_finds_the_root() {
    // f = exp(−e²) has zero slope at the starting guess e = 0; a root e = ±√(−ln f)
    // exists while the imposed flow f = 0.5 + t ≤ 1, i.e. until t = 0.5. The iteration
    // moves off the stationary point and finds it, so the rows run up to t = 0.5.
    // Past t = 0.5 there is no root: the stop names the loop and its variable.
    let text = "model NoRoot {\n    MSf drive (f = 0.5 + t);\n    1 j;\n    R damper { f = exp(-e*e) };\n    C spring (k = 1);\n    drive -> j; j -> damper; j -> spring;\n    output force = damper.e;\n    experiment { interval = 0.01; }\n}\n";
    let stopped = sim_fault(text, solver(1.0));
    let t = assert_stopped(&stopped, "the algebraic loop in `damper.e`", 50);
    assert!(stopped.message.contains("Newton"), "{}", stopped.message);
    assert!(
        (0.49..=0.51).contains(&t),
        "stopped at {t}: {}",
        stopped.message
    );
    // At t = 0.2 the damper's effort is a root of exp(−e²) = 0.7: |e| = √(−ln 0.7).
    let row = stopped.csv.lines().find(|l| l.starts_with("0.2,")).unwrap();
    let e: f64 = row.split(',').nth(1).unwrap().parse().unwrap();
    assert!(
        (e.abs() - (-(0.7f64.ln())).sqrt()).abs() < 1e-8,
        "e(0.2) = {e}"
    );
}

/// A relation of time switching every π ns (sin(1e9·t)): no step resolves it. The
/// runtime shortens the step until the crossings come one at a time, and 50 of them
/// within 1e-6 of the span are chattering with no sliding motion (the guard does not
/// depend on the state). Before, it located ~90 arbitrary crossings and exited 0.
#[test]
fn an_event_storm_of_time_relations_is_stopped() {
    let stopped = sim_fault(
        &pushed_mass("if sin(1e9*t) > 0 then 1 else -1"),
        solver(1.0),
    );
    assert_stopped(&stopped, "chatters (50 events in", 1);
    assert!(
        stopped.message.contains("event `"),
        "the event is not named: {}",
        stopped.message
    );
}

/// The same with a state relation (q̇ = 1 or 2 by the sign of sin(1e9·q)): both fields
/// cross each surface the same way, so it chatters. Before: 19 events, exit 0.
#[test]
fn chattering_of_a_fast_state_relation_is_stopped() {
    let text = "model Chatter {\n    MSf drive (f = if sin(1e9*tank.q) > 0 then 1 else 2);\n    C tank (k = 1);\n    drive -> tank;\n    output q = tank.q;\n}\n";
    let stopped = sim_fault(text, solver(1.0));
    assert_stopped(&stopped, "chatters (50 events in", 1);
}

#[test]
fn twisting_relay_chatters_without_a_sliding_motion_and_stops() {
    // ẍ = −2·sign(x) − sign(ẋ) from x = 1 (the "twisting" relay) reaches the origin in
    // finite time through infinitely many switchings: each half turn takes (4/3)√(2A)
    // and shrinks the amplitude A threefold, so they accumulate at
    // T* = (4√2/3)/(1 − 1/√3) ≈ 4.4614. Neither guard can slide (each field crosses its
    // surface the same way on both sides), so the run stops there. Before, it never
    // finished: at round-off the events came just too slowly for the chatter window.
    let accumulation = 4.0 * 2.0_f64.sqrt() / 3.0 / (1.0 - 1.0 / 3.0_f64.sqrt());
    let text = "model Twisting {\n    MSe push (e = -2*(if position.q + 1 > 0 then 1 else -1) - (if mass.f > 0 then 1 else -1));\n    1 j;\n    I mass (m = 1);\n    Df position;\n    push -> j; j -> mass; j -> position;\n    output x = position.q + 1;\n    output v = mass.f;\n}\n";
    let args = SolverArgs {
        t_end: Some(20.0),
        rtol: Some(1e-8),
        atol: Some(1e-10),
        ..SolverArgs::default()
    };
    let stopped = sim_fault(text, args);
    let t = assert_stopped(&stopped, "chatters", 10);
    assert!(
        stopped.message.contains("event `"),
        "the event is not named: {}",
        stopped.message
    );
    assert!(
        t < accumulation && t > accumulation - 0.05,
        "stopped at {t}"
    );
    let at: f64 = stopped
        .message
        .split("accumulate at t = ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no accumulation time in {}", stopped.message));
    assert!((at - accumulation).abs() < 1e-6, "accumulates at {at}");
}
