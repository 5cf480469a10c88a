//! The surface of LANGUAGE.md (§1 names and imports, §5 functions and units, §6 events,
//! §7 outputs, §10 the stdlib) probed as an unseen user would: small new models under
//! `tests/data/blind_surface/`, each value derived by hand in the test beside it.

use bgc_tests::compile::check_file;

const DIR: &str = "data/blind_surface";

/// `bgc check` on a file of this folder: the rendered diagnostics and summary.
fn checked(name: &str) -> String {
    check_file(&std::path::Path::new(DIR).join(name)).rendered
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
