//! Fault tests that FAIL today and are therefore left out of `main.rs`'s `mod` list
//! (see the reliability report). Each asserts what LANGUAGE.md §6/§8 promises.
//! To run them: add `mod known_failures;` to main.rs (the helpers are in faults.rs).

use super::faults::{assert_stopped, sim_fault, solver};

/// A Newton loop without a root past t = 0.5 (f = exp(−e²) < 0.5 + t) should stop as
/// the loop's failure: "the algebraic loop in `damper.e` has no solution Newton's
/// method can find …". The runtime sees only the NaN it leaves (today: "output
/// `force` became NaN"); `bgc_cli::run::blame_model` renames it from the interpreter's
/// `Program::last_error`, but `commands/sim.rs` does not call it yet. The root up to
/// t = 0.5 is found (faults.rs, `newton_from_a_stationary_guess_still_finds_the_root`).
#[test]
fn a_newton_failure_is_named_as_the_loop_and_its_variable() {
    let text = "model NoRoot {\n    MSf drive (f = 0.5 + t);\n    1 j;\n    R damper { f = exp(-e*e) };\n    C spring (k = 1);\n    drive -> j; j -> damper; j -> spring;\n    output force = damper.e;\n    experiment { interval = 0.01; }\n}\n";
    let stopped = sim_fault(text, solver(1.0));
    let t = assert_stopped(&stopped, "the algebraic loop in `damper.e`", 50);
    assert!(stopped.message.contains("Newton"), "{}", stopped.message);
    assert!(
        (0.49..=0.51).contains(&t),
        "stopped at {t}: {}",
        stopped.message
    );
}
