//! Unit tests of `frontend::check`: a file's capsules that no model reaches are
//! flattened on their own, and what that says is listed after the model's diagnostics.

use expect_test::{Expect, expect};

use super::check;
use crate::memory_world::MemoryWorld;
use crate::world::World;

/// `frontend::check` on `main` (with extra modules `(path, text)`): whether a model
/// graph came back, then the model's diagnostics, `--`, the capsules' ones, each as
/// `CODE line:col message`.
fn run(main: &str, modules: &[(&str, &str)], model: Option<&str>) -> String {
    let mut world = MemoryWorld::new();
    for (path, text) in modules {
        world.add_module(path, text);
    }
    let id = world.add_file("main.bg", main);
    let checked = check(&mut world, id, model);
    let mut out = format!("graph: {}\n", checked.graph.is_some());
    let line = |d: &bgc_parser::Diagnostic| {
        let source = world.source(d.primary.span.file);
        let (line, col) = source.line_col(d.primary.span.start);
        format!("{} {line}:{col} {}\n", d.code, d.message)
    };
    out.extend(checked.diags.iter().map(line));
    out.push_str("--\n");
    out.extend(checked.capsules.iter().map(line));
    out
}

fn check_lib(main: &str, expect: Expect) {
    expect.assert_eq(&run(main, &[], None));
}

#[test]
fn a_library_is_checked_capsule_by_capsule_instead_of_asking_for_a_model() {
    check_lib(
        "capsule Lever { port a, b; param n = 2; TF lever (n = n); a -> lever -> b; }\n\
         capsule Broken { port a; R r (r = undefined_name); a -> r; }",
        expect![[r#"
            graph: false
            --
            R008 2:35 unknown name `undefined_name`
        "#]],
    );
    check_lib(
        "capsule Lever { port a, b; param n = 2; TF lever (n = n); a -> lever -> b; }",
        expect![[r#"
            graph: false
            --
        "#]],
    );
    // Functions only: a library too, with nothing to flatten.
    check_lib(
        "fn twice(x) = 2*x;",
        expect![[r#"
            graph: false
            --
        "#]],
    );
}

#[test]
fn a_port_stands_for_one_open_bond() {
    // The element behind a port has that port's bond: bonded once inside, it is
    // clean; bonded again inside, it has two bonds, as in any instance.
    check_lib(
        "capsule Open { port a; R r (r = 1); a -> r; }\n\
         capsule Hub { port a, b; 0 j; a -> j; j -> b; }\n\
         capsule Twice { port a; R r (r = 1); 0 j; a -> r; j -> r; }",
        expect![[r#"
            graph: false
            --
            R031 3:27 R `r` is a one-port, but has 2 bonds
        "#]],
    );
    check_lib(
        "capsule Loose { port a, b; R r (r = 1); a -> r; }\n\
         capsule Lever { port a, b; TF lever (n = 2); a -> lever -> b; }\n\
         capsule Reversed { port p; Lever l; p -> l.b; }",
        expect![[r#"
            graph: false
            --
            R025 1:25 port `b` has no inside bond
            R026 3:37 power leaves the capsule at `l.b`, but this bond runs the other way
            R027 3:34 port `l.a` is not bonded
        "#]],
    );
}

#[test]
fn a_named_bond_at_a_port_is_readable() {
    check_lib(
        "capsule Probe { port a; nb: a -> r; R r (r = 1); output v = nb.f * r.e; }",
        expect![[r#"
            graph: false
            --
        "#]],
    );
}

#[test]
fn values_without_defaults_are_left_unset_not_reported() {
    check_lib(
        "capsule Needs { port a, b; param k; input u; C c (k = k); MSe s (e = u); a -> c; s -> b; }",
        expect![[r#"
            graph: false
            --
        "#]],
    );
    // What does not depend on the value is still checked.
    check_lib(
        "capsule Needs { port a; param k; C c (k = k, q0 = nowhere); a -> c; }",
        expect![[r#"
            graph: false
            --
            R008 1:51 unknown name `nowhere`
        "#]],
    );
}

#[test]
fn the_model_s_capsules_are_checked_once_inside_it_and_the_rest_alone() {
    check_lib(
        "capsule Used { port a; R r (r = 1); }\n\
         capsule Unused { port a; R r (r = 1); R r (r = 2); a -> r; }\n\
         model M { Used u; Se s (e = 1); s -> u; }",
        expect![[r#"
            graph: false
            R025 1:21 port `a` has no inside bond
            R031 1:26 `u.r` is not bonded
            --
            R007 2:41 `r` is declared more than once
        "#]],
    );
    // An unused broken capsule leaves the model's graph in place.
    check_lib(
        "capsule Unused { port a; R r (r = 1); R r (r = 2); a -> r; }\n\
         model M { Se s (e = 1); R r (r = 1); s -> r; }",
        expect![[r#"
            graph: true
            --
            R007 1:41 `r` is declared more than once
        "#]],
    );
}

#[test]
fn a_capsule_another_one_uses_is_checked_inside_it() {
    check_lib(
        "capsule Inner { port a; R r (r = 1); }\n\
         capsule Outer { port a; Inner i; a -> i; }",
        expect![[r#"
            graph: false
            --
            R025 1:22 port `a` has no inside bond
            R031 1:27 `i.r` is not bonded
        "#]],
    );
    check_lib(
        "capsule A { port a; B b; a -> b; }\ncapsule B { port a; A x; a -> x; }",
        expect![[r#"
            graph: false
            --
            R023 2:21 capsule `A` instantiates itself: A -> B -> A
        "#]],
    );
}

#[test]
fn several_models_ask_for_one_and_imported_capsules_are_not_checked() {
    check_lib(
        "model A { }\nmodel B { }\ncapsule K { R r (r = nowhere); }",
        expect![[r#"
            graph: false
            R006 1:1 `main.bg` has several models
            --
        "#]],
    );
    let parts = "capsule Broken { port a; R r (r = nowhere); a -> r; }";
    expect![[r#"
        graph: false
        --
    "#]]
    .assert_eq(&run("use parts::Broken;", &[("parts", parts)], None));
}

#[test]
fn a_capsule_past_the_size_cap_is_reported_once() {
    let mut text = String::from("capsule A1 { 1 j; R r (r = 1); j -> r; }\n");
    for level in 2..=40 {
        let below = level - 1;
        text.push_str(&format!("capsule A{level} {{ A{below} a; A{below} b; }}\n"));
    }
    let out = run(&text, &[], None);
    assert_eq!(out.matches("R043").count(), 1, "{out}");
    assert_eq!(out.lines().count(), 3, "{out}");
}

#[test]
fn capsules_checked_alone_share_one_model_s_size_cap() {
    // A19 holds 2^19 elements (two per A1) and 2^19 - 2 instances (16 each, as
    // `size::INSTANCE_COST`), and each root one instance more: 17 * 2^19 - 16 =
    // 8,912,880. R1 is checked; R2 still starts under the 10-million cap; R3 would
    // take the total past it and is skipped, with a note and no error.
    let mut text = String::from("capsule A1 { 1 j; R r (r = 1); j -> r; }\n");
    for level in 2..=19 {
        let below = level - 1;
        text.push_str(&format!("capsule A{level} {{ A{below} a; A{below} b; }}\n"));
    }
    text.push_str("capsule R1 { A19 x; }\ncapsule R2 { A19 x; }\ncapsule R3 { A19 x; }\n");
    let out = run(&text, &[], None);
    assert_eq!(out.matches("R043").count(), 1, "{out}");
    assert!(
        out.contains("R043 22:9 capsule `R3` is not checked on its own"),
        "{out}"
    );
}

/// A function nothing calls is lowered on its own, with the diagnostics (and codes) a
/// call of it would give; one that is called is reported once, from its call.
#[test]
fn functions_nothing_calls_are_checked_as_called_ones_are() {
    check_lib(
        "fn unused(x) = x * nowhere;\n\
         fn typo(x) = sine(x);\n\
         fn many(x) = sin(x, x);\n\
         fn inner(x) = x + missing;\n\
         fn outer(x) = inner(x) * t * pi;",
        expect![[r#"
            graph: false
            --
            R008 1:20 unknown name `nowhere` in function `unused`
            R010 2:14 unknown function `sine`
            R011 3:14 `sin` takes 1 argument, but 2 were given
            R008 4:19 unknown name `missing` in function `inner`
        "#]],
    );
    // A chain is checked link by link, not inlined from each link: the nesting limit
    // is a property of calls, and none is made here.
    let chain: String = (0..200)
        .map(|i| format!("fn f{i}(x) = f{}(x) + f{}(x);\n", i + 1, i + 1))
        .chain(["fn f200(x) = x;\n".to_string()])
        .collect();
    check_lib(
        &chain,
        expect![[r#"
            graph: false
            --
        "#]],
    );
    // Called by the model: reported from the call only.
    expect![[r#"
        graph: false
        R008 1:18 unknown name `nowhere` in function `used`
        --
    "#]]
    .assert_eq(&run(
        "fn used(x) = x * nowhere;\nmodel M { Se s (e = used(1)); I m (m = 1); s -> m; }",
        &[],
        None,
    ));
    // A clean function beside a model adds nothing.
    expect![[r#"
        graph: true
        --
    "#]]
    .assert_eq(&run(
        "fn twice(x) = 2*x*t;\nmodel M { Se s (e = 1); I m (m = 1); s -> m; }",
        &[],
        None,
    ));
}
