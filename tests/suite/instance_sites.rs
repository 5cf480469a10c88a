//! A diagnostic raised inside a capsule instance says which instance: one secondary
//! label "in instance `path` declared here" per instantiation site, innermost first,
//! so the last one is in the model's own file. The expected places are found in the
//! data files' text (tests/data/instance_sites/), not taken from the compiler.

use bgc_cli::args::ModelArgs;
use bgc_cli::pipeline::{Session, build_from};
use bgc_parser::{Diagnostic, Severity};

use bgc_tests::compile::compile_text;

use crate::closed_form::workspace_file;

const DIR: &str = "tests/data/instance_sites";

/// Compile the only model of `name`: the session (its sources and diagnostics) and
/// whether it produced a system.
fn compile(name: &str) -> (Session, bool) {
    let args = ModelArgs {
        file: workspace_file(&format!("{DIR}/{name}")),
        model: None,
        libs: Vec::new(),
        stdlib: None,
    };
    let mut session = Session::open(&args).expect("file opens");
    let built = build_from(&mut session, None, |_| Ok(())).expect("no usage error");
    (session, built.is_some())
}

/// A place as `(file name, line, column, message)`.
type Site = (String, usize, usize, String);

/// The instance labels of `diag`, in order, as places.
fn instance_labels(session: &Session, diag: &Diagnostic) -> Vec<Site> {
    diag.secondary
        .iter()
        .filter(|label| label.message.starts_with("in instance"))
        .map(|label| {
            let source = session
                .world
                .sources()
                .iter()
                .find(|s| s.id == label.span.file)
                .expect("a label in a loaded file");
            let (line, col) = source.line_col(label.span.start);
            let file = source.name.rsplit('/').next().unwrap().to_string();
            (file, line, col, label.message.clone())
        })
        .collect()
}

/// Where `word` starts in the first line (not a comment) of data file `file` that
/// holds `line_text`.
fn site(file: &str, line_text: &str, word: &str, message: &str) -> Site {
    let text = std::fs::read_to_string(workspace_file(&format!("{DIR}/{file}"))).unwrap();
    let (index, line) = text
        .lines()
        .enumerate()
        .find(|(_, l)| !l.trim_start().starts_with("//") && l.contains(line_text))
        .unwrap_or_else(|| panic!("no `{line_text}` in {file}"));
    let col = line.find(line_text).unwrap() + line_text.find(word).unwrap() + 1;
    (file.to_string(), index + 1, col, message.to_string())
}

fn with_code<'a>(session: &'a Session, code: &str) -> Vec<&'a Diagnostic> {
    session.diags.iter().filter(|d| d.code == code).collect()
}

#[test]
fn each_unused_start_speed_in_a_stdlib_inertia_names_its_own_chain_of_instances() {
    let (session, built) = compile("nested.bg");
    assert!(built, "warnings only: {:#?}", session.diags);
    let unused = with_code(&session, "E012");
    assert_eq!(unused.len(), 2, "{:#?}", session.diags);
    for (diag, outer) in unused.iter().zip(["d1", "d2"]) {
        assert_eq!(diag.severity, Severity::Warning);
        assert!(
            diag.message.contains(&format!("`{outer}.load.rotor`")),
            "{}",
            diag.message
        );
        // The primary span is the stdlib's `I rotor`, shared by every instance.
        let want = vec![
            site(
                "drive.bg",
                "Inertia load",
                "load",
                &format!("in instance `{outer}.load` declared here"),
            ),
            site(
                "nested.bg",
                &format!("Drive {outer}"),
                outer,
                &format!("in instance `{outer}` declared here"),
            ),
        ];
        assert_eq!(instance_labels(&session, diag), want);
    }
    // The note on the same element says the same.
    let notes = with_code(&session, "E007");
    assert_eq!(notes.len(), 2, "{:#?}", session.diags);
    assert_eq!(
        instance_labels(&session, notes[1]).last().unwrap().3,
        "in instance `d2` declared here"
    );
}

#[test]
fn a_reversed_bond_inside_a_capsule_names_the_port_as_written_and_the_instance() {
    let (session, built) = compile("reversed.bg");
    assert!(!built);
    let reversed = with_code(&session, "R026");
    assert_eq!(reversed.len(), 1, "{:#?}", session.diags);
    assert_eq!(
        reversed[0].message,
        "power leaves the capsule at `inner.o` (of instance `w.inner`), but this bond runs the other way"
    );
    assert_eq!(reversed[0].hint.as_deref(), Some("write `inner.o -> j`"));
    assert_eq!(
        instance_labels(&session, reversed[0]),
        vec![site(
            "reversed.bg",
            "Wrap w",
            "w",
            "in instance `w` declared here"
        )]
    );
}

#[test]
fn a_causal_conflict_inside_an_imported_capsule_names_the_instance() {
    let (session, built) = compile("conflict.bg");
    assert!(!built);
    let conflict = with_code(&session, "C001");
    assert_eq!(conflict.len(), 1, "{:#?}", session.diags);
    assert_eq!(
        instance_labels(&session, conflict[0]),
        vec![site(
            "conflict.bg",
            "TwoFlows flows",
            "flows",
            "in instance `flows` declared here"
        )]
    );
}

#[test]
fn a_chain_deeper_than_eight_sites_keeps_both_ends_and_counts_the_middle() {
    // L0's `R r` is not bonded; `top` is ten instances deep: `top`, `top.x`, …, with
    // nine `.x` at the instance of L0.
    let mut text = String::from("capsule L0 { R r (r = 1); }\n");
    for level in 1..10 {
        text.push_str(&format!("capsule L{level} {{ L{} x; }}\n", level - 1));
    }
    text.push_str("model M { L9 top; }\n");
    let compiled = compile_text(&text);
    let unbonded = compiled
        .diags
        .iter()
        .find(|d| d.code == "R031")
        .unwrap_or_else(|| panic!("{:#?}", compiled.diags));
    let path = |depth: usize| format!("top{}", ".x".repeat(depth));
    let labels: Vec<&str> = unbonded
        .secondary
        .iter()
        .map(|l| l.message.as_str())
        .collect();
    let want: Vec<String> = [9, 8, 7, 6, 3, 2, 1, 0]
        .iter()
        .map(|&depth| format!("in instance `{}` declared here", path(depth)))
        .collect();
    assert_eq!(labels, want);
    assert!(
        unbonded.notes.contains(&format!(
            "2 instantiation sites between `{}` and `{}` are not shown",
            path(6),
            path(3)
        )),
        "{:#?}",
        unbonded.notes
    );
}

#[test]
fn a_mistake_in_a_capsule_text_is_told_once_at_the_first_instance_and_counts_the_others() {
    // `b` of `Body` has no inside bond: the same in each of the three instances.
    let text = "capsule Body { port p, b; I body (m = 1); p -> body; }
        model M { Se s (e = 1); 1 j; s -> j; Body t1; Body t2; Body t3;
                  j -> t1.p; j -> t2.p; j -> t3.p; }";
    let diag = only(text, "R025");
    let labels: Vec<&str> = diag.secondary.iter().map(|l| l.message.as_str()).collect();
    assert_eq!(labels, ["in instance `t1` declared here"]);
    assert_eq!(diag.notes, ["the same in 2 other instances of the capsule"]);
}

#[test]
fn an_unbonded_port_of_a_nested_instance_is_spelled_as_its_capsule_writes_it() {
    // `Hold` leaves the port `o` of its `Tap inner` open; the bond to write is in
    // Hold's text, where the port is `inner.o`, not `h.inner.o`.
    let text = "capsule Tap { port o; Se s (e = 1); s -> o; }
        capsule Hold { port a; Tap inner; 1 j; a -> j; }
        model M { Se s (e = 1); Hold h; s -> h.a; }";
    let diag = only(text, "R027");
    assert_eq!(
        diag.message,
        "port `inner.o` (of instance `h.inner`) is not bonded"
    );
    assert_eq!(diag.hint.as_deref(), Some("bond it: `inner.o -> x`"));
    let labels: Vec<&str> = diag.secondary.iter().map(|l| l.message.as_str()).collect();
    assert_eq!(labels, ["in instance `h` declared here"]);
}

/// The one diagnostic of `code` that compiling `text` gives.
fn only(text: &str, code: &str) -> Diagnostic {
    let compiled = compile_text(text);
    let found: Vec<&Diagnostic> = compiled.diags.iter().filter(|d| d.code == code).collect();
    assert_eq!(found.len(), 1, "{:#?}", compiled.diags);
    found[0].clone()
}

#[test]
fn junctions_are_named_by_their_kind_not_by_a_bare_digit() {
    let zero = "model M { Se s (e = 1); 0 j; R r (r = 1); s -> j; j -> r; output x = j.p; }";
    let diag = only(zero, "R037");
    assert_eq!(diag.message, "0-junction `j` has no state `p`");
    // In the model's own text: no instance to name.
    assert!(diag.secondary.is_empty(), "{diag:#?}");
    let one = "model M { Sf s (f = 1); 1 k; R r (r = 1); s -> k; k -> r; output x = k.q; }";
    assert_eq!(only(one, "R037").message, "1-junction `k` has no state `q`");
    let argument = "model M { Se s (e = 1); 0 j (x = 1); R r (r = 1); s -> j; j -> r; }";
    assert_eq!(
        only(argument, "R016").message,
        "0-junction has no argument `x`; it takes no arguments"
    );
}

#[test]
fn the_rename_suggested_for_a_shadowed_param_is_free_and_not_an_initial_state_name() {
    let shadowed = |extra: &str| {
        format!(
            "model M {{ param p = 2; {extra} Se s (e = 1); 1 j; I m {{ f = p / 2 }}; s -> j; j -> m; }}"
        )
    };
    let hint = |text: &str| only(text, "R044").hint.unwrap();
    assert_eq!(
        hint(&shadowed("")),
        "rename the parameter (e.g. `p_set`) to read it here"
    );
    assert_eq!(
        hint(&shadowed("param p_set = 1;")),
        "rename the parameter (e.g. `p_set2`) to read it here"
    );
    // The suggestion taken: the law reads the param and nothing is said.
    let renamed =
        "model M { param p_set = 2; Se s (e = 1); 1 j; I m { f = p_set / 2 }; s -> j; j -> m; }";
    let compiled = compile_text(renamed);
    assert!(compiled.diags.is_empty(), "{:#?}", compiled.diags);
}
