//! Fault tests that FAIL today and are therefore left out of `main.rs`'s `mod` list
//! (see the reliability report). Each asserts what LANGUAGE.md §6/§8 promises.
//! To run them: add `mod known_failures;` to main.rs (the helpers are in faults.rs).

use bgc_cli::args::SolverArgs;

use super::faults::{assert_stopped, pushed_mass, sim_fault, solver};

/// A Newton inversion whose starting guess sits on a stationary point of the law
/// (f = exp(−e²) has zero slope at e = 0) divides by the zero derivative: the run
/// stops at t = 0 with "output `force` became NaN" and no rows, although a root
/// (e = √ln 2 ≈ 0.8326) exists until t = 0.5. Expected: the rows up to t ≈ 0.5,
/// then a Newton failure.
#[test]
fn newton_from_a_stationary_guess_still_finds_the_root() {
    let text = "model NoRoot {\n    MSf drive (f = 0.5 + t);\n    1 j;\n    R damper { f = exp(-e*e) };\n    C spring (k = 1);\n    drive -> j; j -> damper; j -> spring;\n    output force = damper.e;\n    experiment { interval = 0.01; }\n}\n";
    let stopped = sim_fault(text, solver(1.0));
    let t = assert_stopped(&stopped, "Newton", 40);
    assert!(
        (0.49..=0.51).contains(&t),
        "stopped at {t}: {}",
        stopped.message
    );
}

/// A relation of time switching every ~3 ns: the runtime samples guards at step ends
/// only, sees an arbitrary sign there, locates ~90 spurious events and reports
/// success (exit 0) with a meaningless trajectory. Expected: exit 3, an event storm.
#[test]
fn an_event_storm_of_time_relations_is_stopped() {
    let stopped = sim_fault(
        &pushed_mass("if sin(1e9*t) > 0 then 1 else -1"),
        solver(1.0),
    );
    assert_stopped(&stopped, "event", 1);
}

/// The same with a state relation (q̇ = 1 or 2 by the sign of sin(1e9·q)): 19
/// events, exit 0. Expected: exit 3, chattering of that event.
#[test]
fn chattering_of_a_fast_state_relation_is_stopped() {
    let text = "model Chatter {\n    MSf drive (f = if sin(1e9*tank.q) > 0 then 1 else 2);\n    C tank (k = 1);\n    drive -> tank;\n    output q = tank.q;\n}\n";
    let stopped = sim_fault(text, solver(1.0));
    assert_stopped(&stopped, "chatters", 1);
}

#[test]
fn twisting_relay_chatters_without_a_sliding_motion_and_stops() {
    // ẍ = −2·sign(x) − sign(ẋ) from x = 1 (the "twisting" relay): the trajectory
    // reaches the origin in finite time through infinitely many switchings. Neither
    // guard can slide (each field crosses its surface the same way on both sides), so
    // the run must stop there as chattering, not loop. TODAY: the run does not
    // finish (still running after 10 minutes of a test run), i.e. the chattering
    // detector never fires and `--timeout` is the user's only way out.
    let text = "model Twisting {\n    MSe push (e = -2*(if position.q + 1 > 0 then 1 else -1) - (if mass.f > 0 then 1 else -1));\n    1 j;\n    I mass (m = 1);\n    Df position;\n    push -> j; j -> mass; j -> position;\n    output x = position.q + 1;\n    output v = mass.f;\n}\n";
    let args = SolverArgs {
        t_end: Some(20.0),
        rtol: Some(1e-8),
        atol: Some(1e-10),
        ..SolverArgs::default()
    };
    let stopped = sim_fault(text, args);
    assert_stopped(&stopped, "chatters", 10);
    assert!(
        stopped.message.contains("event `"),
        "the event is not named: {}",
        stopped.message
    );
}
