//! Unit tests of the front end: text in, printed graph or diagnostics out.

use expect_test::{Expect, expect};

use super::{codes, is_model_flag_mistake, lower, print_graph};
use crate::graph::BondGraph;
use crate::memory_world::MemoryWorld;
use crate::world::World;

/// Lower `main` (with extra modules `(path, text)`), returning the graph, if any,
/// and the diagnostics as `CODE line:col message` lines.
fn run(main: &str, modules: &[(&str, &str)], model: Option<&str>) -> (Option<BondGraph>, String) {
    let mut world = MemoryWorld::new();
    for (path, text) in modules {
        world.add_module(path, text);
    }
    let id = world.add_file("main.bg", main);
    let (graph, diags) = lower(&mut world, id, model);
    let mut out = String::new();
    for d in &diags {
        let source = world.source(d.primary.span.file);
        let (line, col) = source.line_col(d.primary.span.start);
        let file = if d.primary.span.file == id {
            String::new()
        } else {
            format!("{}:", source.name)
        };
        out.push_str(&format!("{} {file}{line}:{col} {}\n", d.code, d.message));
    }
    (graph, out)
}

fn check_graph(main: &str, expect: Expect) {
    let (graph, diags) = run(main, &[], None);
    let graph = graph.unwrap_or_else(|| panic!("expected a graph, got:\n{diags}"));
    expect.assert_eq(&format!("{diags}{}", print_graph(&graph)));
}

fn check_diags(main: &str, expect: Expect) {
    check_diags_with(main, &[], expect);
}

fn check_diags_with(main: &str, modules: &[(&str, &str)], expect: Expect) {
    let (_, diags) = run(main, modules, None);
    assert!(!diags.is_empty(), "expected diagnostics");
    expect.assert_eq(&diags);
}

fn graph_of(main: &str) -> BondGraph {
    let (graph, diags) = run(main, &[], None);
    graph.unwrap_or_else(|| panic!("expected a graph, got:\n{diags}"))
}

/// The constant a param's expression folds to, given the params before it.
fn param_value(graph: &BondGraph, name: &str) -> f64 {
    let values = super::params::param_values(graph);
    let index = graph
        .params
        .iter()
        .position(|p| p.name == name)
        .expect("param exists");
    values[index]
}

#[test]
fn mass_spring_damper_flattens() {
    check_graph(
        r#"
model Msd {
    param m = 2 [kg];
    param k = 16 [kN/m];
    Se force (e = 1);
    1 v;
    I mass (m = m, p0 = 0.5);
    C spring (k = k);
    R damper (r = 3);
    force -> v;
    v -> mass;
    v -> spring;
    v -> damper;
    output x = spring.q;
    output vel = mass.f;
    experiment { stop = 2 [s]; tolerance = 1e-8; solver = "bdf"; }
}
"#,
        expect![[r#"
            model Msd
            param m = 2 (overridable)
            param k = 16000 (overridable)
            element #0 Se force [b0] e = 1;
            element #1 1 v [b0 b1 b2 b3]
            element #2 I mass [b1] f = x[mass] / m; initial 0.5;
            element #3 C spring [b2] e = k * x[spring];
            element #4 R damper [b3] e = 3 * f[b3];
            bond b0: force -> v
            bond b1: v -> mass
            bond b2: v -> spring
            bond b3: v -> damper
            output x = x[spring]
            output vel = f[b1]
            outputs x, vel
            experiment stop=2 rtol=0.00000001 solver=bdf
        "#]],
    );
}

const STRUT: &str = r#"
/// A spring between two bodies.
capsule Spring {
    port a, b;
    param k = 2 [kN/m];
    input u = 1;
    0 node;
    C spring (k = k);
    s: a -> node;
    node -> b;
    node -> spring;
    output x = spring.q;
    output force = node.e;
}
"#;

#[test]
fn capsule_ports_merge_into_one_bond() {
    let main = format!(
        "{STRUT}
model Two {{
    param kf = 3;
    Sf ground (f = 0);
    Spring front (k = 2*kf, u = t);
    1 body;
    I mass (m = 1);
    ground -> front.a;
    front.b -> body;
    body -> mass;
    output travel = front.x;
    output probe = front.spring.q + front.s.f;
}}
"
    );
    let (graph, diags) = run(&main, &[], None);
    let graph = graph.unwrap_or_else(|| panic!("{diags}"));
    expect![[r#"
        model Two
        param kf = 3 (overridable)
        param front.k = 2 * kf
        instance front: Spring
        element #0 Sf ground [b1] f = 0;
        element #1 0 front.node [b0 b1 b2]
        element #2 C front.spring [b0] e = front.k * x[front.spring];
        element #3 1 body [b2 b3]
        element #4 I mass [b3] f = x[mass] / 1;
        bond b0: front.node -> front.spring
        bond b1: ground -> front.node
        bond b2: front.node -> body
        bond b3: body -> mass
        input front.u = t
        output front.x = x[front.spring]
        output front.force = e[b0]
        output travel = front.x
        output probe = x[front.spring] + f[b1]
        outputs travel, probe
    "#]]
    .assert_eq(&print_graph(&graph));
}

#[test]
fn imports_resolve_and_report() {
    let parts = "capsule Lever { port a; Se s (e = 1); s -> a; }\nfn double(x) = 2*x;";
    let (graph, diags) = run(
        "use parts::{Lever, double};\nmodel M { param k = double(3); Lever l; R r (r = k); l -> r; }",
        &[("parts", parts)],
        None,
    );
    let graph = graph.unwrap_or_else(|| panic!("{diags}"));
    assert_eq!(param_value(&graph, "k"), 6.0);
    check_diags_with(
        "use nowhere::X;\nuse parts::{Levr, double};\nuse parts::double;\nfn Lever() = 1;\nmodel M { }",
        &[("parts", parts)],
        expect![[r#"
            R001 1:5 cannot find module `nowhere`
            R002 2:13 module `parts` has no item `Levr`
            R004 3:12 `double` is already defined or imported in this file
        "#]],
    );
}

#[test]
fn import_cycle_is_reported_at_the_use() {
    check_diags_with(
        "use a::X;\nmodel M { }",
        &[
            ("a", "use b::Y;\ncapsule X { }"),
            ("b", "use a::X;\ncapsule Y { }"),
        ],
        expect![[r#"
            R003 b.bg:1:5 import cycle: a.bg -> b.bg -> a.bg
        "#]],
    );
}

#[test]
fn duplicate_items_and_model_selection() {
    check_diags(
        "model A { }\nmodel A { }",
        expect![[r#"
        R005 2:7 `A` is defined more than once in this file
        R006 1:1 `main.bg` has several models
    "#]],
    );
    check_diags(
        "capsule K { }",
        expect![[r#"
        R006 1:1 `main.bg` has no model to flatten
    "#]],
    );
    let (_, diags) = run("model A { }\nmodel B { }", &[], None);
    expect![[r#"
        R006 1:1 `main.bg` has several models
    "#]]
    .assert_eq(&diags);
    let (_, diags) = run("model A { }\ncapsule B { }", &[], Some("B"));
    expect![[r#"
        R006 1:1 `B` in `main.bg` is a capsule, not a model
    "#]]
    .assert_eq(&diags);
    let (graph, _) = run("model A { }\nmodel B { }", &[], Some("B"));
    assert_eq!(graph.expect("B is a model").name, "B");
}

/// The selection mistakes `--model` fixes are told apart from a file without a model.
#[test]
fn model_flag_mistakes_are_the_selections_the_command_line_fixes() {
    let flag_mistake = |text: &str, wanted: Option<&str>| {
        let mut world = MemoryWorld::new();
        let main = world.add_file("main.bg", text);
        let (_, diags) = lower(&mut world, main, wanted);
        let selection: Vec<_> = diags
            .iter()
            .filter(|d| d.code == codes::MODEL_SELECTION)
            .collect();
        assert_eq!(selection.len(), 1, "{text:?} {wanted:?}: {diags:?}");
        is_model_flag_mistake(selection[0])
    };
    assert!(flag_mistake("model A { }", Some("Nope")));
    assert!(flag_mistake("model A { }\ncapsule B { }", Some("B")));
    assert!(flag_mistake("capsule K { }", Some("K")));
    assert!(flag_mistake("model A { }\nmodel B { }", None));
    assert!(!flag_mistake("capsule K { }", None));
}

#[test]
fn namespace_clashes() {
    check_diags(
        "model M { param k = 1; R k (r = 1); 1 j; j -> k; x: j -> j2; 0 j2; param x = 2; }",
        expect![[r#"
            R007 1:26 `k` is declared more than once
            R007 1:74 `x` is declared more than once
            R028 1:47 `k` is a parameter; only elements, junctions and capsule ports can be bonded
        "#]],
    );
}

#[test]
fn unknown_names_units_and_functions() {
    check_diags(
        "model M { param a = 1 [kNm]; param b = sine(1); param c = sin(1, 2); param d = cc; param cd = 1; Se s (e = 1); s -> j; 1 j; j -> r; R r (r = 1); }",
        expect![[r#"
            R009 1:24 unknown unit `kNm`
            R010 1:40 unknown function `sine`
            R011 1:59 `sin` takes 1 argument, but 2 were given
            R008 1:80 unknown name `cc`
        "#]],
    );
}

#[test]
fn recursive_functions_are_errors() {
    check_diags(
        "fn a(x) = b(x) + 1;\nfn b(x) = a(x);\nfn c(x) = c(x);\nmodel M { param k = a(1); }",
        expect![[r#"
            R012 2:4 function `b` is recursive: a -> b -> a
            R012 3:4 function `c` is recursive: c -> c
        "#]],
    );
}

#[test]
fn params_are_ordered_and_cycles_reported() {
    let graph = graph_of(
        "model M { param c = 2*zeta*sqrt(k*m); param zeta = 0.5; param k = 4; param m = 9; }",
    );
    let names: Vec<&str> = graph.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["zeta", "k", "m", "c"]);
    // c = 2 * 0.5 * sqrt(4 * 9) = 6, by hand.
    assert_eq!(param_value(&graph, "c"), 6.0);
    check_diags(
        "model M { param a = b + 1; param b = c; param c = a; }",
        expect![[r#"
        R013 1:11 parameters are defined in a cycle: a -> b -> c -> a
    "#]],
    );
    check_diags(
        "model M { param a = t; Se s (e = 1); s -> r; R r (r = 1); param b = r.e; }",
        expect![[r#"
        R014 1:21 the parameter `a` must be constant, but reads time `t`
        R014 1:69 the parameter `b` must be constant, but reads `r.e`
    "#]],
    );
}

#[test]
fn element_arguments_and_laws() {
    check_diags(
        "model M {
    1 j;
    I x (k = 1);
    C c (k = 1, c = 2);
    R r;
    I i2 (m = 1) { f = p / 2 }
    R r2 (r = 1, r = 2);
    C c2 { f = q }
    TF tf;
    j -> x; j -> c; j -> r; j -> i2; j -> r2; j -> c2; j -> tf -> i3;
    I i3 (m = 1);
}",
        expect![[r#"
            R016 3:10 I has no argument `k`; expected `m` or `p0`
            R019 3:7 I `x` needs a mass `m`
            R018 4:17 give a C either a stiffness `k` or a compliance `c`, not both
            R019 5:7 R `r` needs a resistance `r`
            R018 6:20 `i2` has both the linear argument `m` and a law
            R017 7:18 argument `r` is given twice
            R020 8:12 a law of C defines `e = φ(q)`, not `f`
            R019 9:8 TF `tf` needs a modulus `n`
        "#]],
    );
}

#[test]
fn plain_elements_may_not_read_signals() {
    check_diags(
        "model M {
    Se s (e = sin(t));
    1 j;
    R r (r = 2 + t);
    I i { f = p / 2 + s.e }
    C c (k = 1, q0 = t);
    MR mr (r = 2 + t);
    s -> j; j -> r; j -> i; j -> c; j -> mr;
}",
        expect![[r#"
            R021 4:18 R `r` is not modulated, but reads time `t`
            R021 5:23 I `i` is not modulated, but reads `s.e`
            R042 6:22 the initial value `q0` of `c` must be constant, but reads time `t`
        "#]],
    );
}

#[test]
fn law_variables_and_signal_paths() {
    let graph = graph_of(
        "model M {
    Se s (e = 1);
    1 j;
    R r { f = e / 4 }
    I i { f = p / 2 }
    C c { e = 3 * q }
    0 z;
    s -> j; j -> r; j -> i; j -> z; z -> c;
    output a = i.p + c.q + j.f + z.e;
}",
    );
    expect![[r#"
        model M
        element #0 Se s [b0] e = 1;
        element #1 1 j [b0 b1 b2 b3]
        element #2 R r [b1] f = e[b1] / 4;
        element #3 I i [b2] f = x[i] / 2;
        element #4 C c [b4] e = 3 * x[c];
        element #5 0 z [b3 b4]
        bond b0: s -> j
        bond b1: j -> r
        bond b2: j -> i
        bond b3: j -> z
        bond b4: z -> c
        output a = x[i] + x[c] + f[b0] + e[b3]
        outputs a
    "#]]
    .assert_eq(&print_graph(&graph));
    check_diags(
        "model M {
    Se s (e = 1);
    1 j;
    I i (m = 1);
    C c (k = 1);
    TF tf (n = 2);
    0 z;
    s -> j; j -> i; j -> tf -> z; z -> c;
    output a = i.q;
    output b = c.p;
    output d = tf.e;
    output g = j.e;
    output h = z.f;
    output k = i.x;
    output l = j;
    output m = i.p.q;
}",
        expect![[r#"
            R037 9:16 I `i` stores momentum `p`, not `q`
            R037 10:16 C `c` stores displacement `q`, not `p`
            R037 11:16 TF `tf` has two bonds, so `tf.e` is ambiguous
            R037 12:16 the bonds of 1-junction `j` carry different efforts
            R037 13:16 the bonds of 0-junction `z` carry different flows
            R037 14:16 `i.x`: no variable `x`
            R038 15:16 `j` is an element, not a value
            R037 16:16 `i` is an element; `i.p.q` names nothing in it
        "#]],
    );
}

#[test]
fn import_clashing_with_a_local_item() {
    check_diags_with(
        "use parts::Lever;\ncapsule Lever { }\nmodel M { }",
        &[("parts", "capsule Lever { }")],
        expect![[r#"
            R004 1:12 `Lever` is already defined or imported in this file
        "#]],
    );
}

#[test]
fn prefixed_units_give_the_double_nearest_the_written_number() {
    // Each expectation is the literal with its exponent moved by hand: a product with
    // the rounded factor (5 * 1e-6) is one ulp off for several of these.
    let graph = graph_of(
        "model M {
    param a = 5 [mL];
    param b = 3 [nm];
    param c = 4.7 [uF];
    param d = 0.1 [mm];
    param e = 2.5 [kN];
    param f = 36 [km/h];
    param g = 1.2 [mm^2];
    param h = 7 [cm^3];
    param i = 0.3 [ms];
}",
    );
    let expected = [
        ("a", 5e-6),
        ("b", 3e-9),
        ("c", 4.7e-6),
        ("d", 1e-4),
        ("e", 2500.0),
        ("f", 10.0),
        ("g", 1.2e-6),
        ("h", 7e-6),
        ("i", 3e-4),
    ];
    for (name, value) in expected {
        assert_eq!(param_value(&graph, name), value, "{name}");
    }
}

#[test]
fn units_convert_to_exact_si() {
    let graph = graph_of(
        "model M {
    param a = 16 [kN/m];
    param b = 1 [bar];
    param c = 3000 [rpm];
    param d = 2 [mm^2];
    param e = 1 [L/min];
    param f = 90 [deg];
    param g = 5 [mg];
    param h = 2 [h];
    param i = 3 [MPa];
    param j = 4 [cm];
    param k = 7 [kg*m^2];
    param l = 2 [N*s/m];
    param m = 50 [Hz];
    param n = 10 [uF];
    param o = 1 [1/s];
    param p = 5 [mL];
    param q = 1 [GPa];
}",
    );
    let expected = [
        ("a", 16000.0),
        ("b", 1e5),
        ("c", 100.0 * std::f64::consts::PI),
        ("d", 2e-6),
        ("e", 1e-3 / 60.0),
        ("f", std::f64::consts::FRAC_PI_2),
        ("g", 5e-6),
        ("h", 7200.0),
        ("i", 3e6),
        ("j", 0.04),
        ("k", 7.0),
        ("l", 2.0),
        ("m", 50.0),
        ("n", 1e-5),
        ("o", 1.0),
        ("p", 5e-6),
        ("q", 1e9),
    ];
    for (name, value) in expected {
        let got = param_value(&graph, name);
        assert!(
            (got - value).abs() <= 1e-15 * value.abs(),
            "{name}: {got} != {value}"
        );
    }
    assert_eq!(param_value(&graph, "a"), 16000.0);
    assert_eq!(param_value(&graph, "b"), 100000.0);
    assert_eq!(param_value(&graph, "d"), 2e-6);
    assert!((param_value(&graph, "e") - 1.6667e-5).abs() < 1e-9);
    assert!((param_value(&graph, "c") - 314.159_265_358_979).abs() < 1e-9);
}

#[test]
fn functions_are_inlined() {
    let graph = graph_of(
        "fn ramp(t, rate) = if t > 1 then rate * t else noevent(t < 0);
fn twice(x) = 2 * x;
model M {
    param k = twice(twice(pi));
    MSe s (e = ramp(t, k));
    R r (r = 1);
    s -> r;
}",
    );
    expect![[r#"
        model M
        param k = 2 * (2 * 3.141592653589793) (overridable)
        element #0 MSe s [b0] e = if t > 1 then k * t else noevent(t < 0);
        element #1 R r [b0] e = 1 * f[b0];
        bond b0: s -> r
    "#]]
    .assert_eq(&print_graph(&graph));
    assert_eq!(param_value(&graph, "k"), 4.0 * std::f64::consts::PI);
}

#[test]
fn capsule_errors() {
    let main = format!(
        "{STRUT}
model M {{
    Sf ground (f = 0);
    Spring front (kk = 1);
    Spring rear;
    1 body;
    I mass (m = 1);
    ground -> front.a;
    body -> front.b;
    front.a -> mass;
    ground -> rear;
    rear.b -> body;
    rear.c -> body;
    body -> front.spring;
}}
"
    );
    check_diags(
        &main,
        expect![[r#"
        R016 18:19 capsule `Spring` has no parameter or input `kk`
        R026 23:5 power leaves the capsule at `front.b`, but this bond runs the other way
        R027 24:5 port `front.a` is bonded more than once
        R028 25:15 `rear` (Spring) has 2 ports; name the one to bond
        R028 27:5 capsule `Spring` has no port `c`
        R028 28:13 capsule `Spring` has no port `spring`
        R027 19:12 port `rear.a` is not bonded
    "#]],
    );
}

#[test]
fn capsule_ports_and_values() {
    check_diags(
        "capsule Bad {
    port p, q, r;
    param k;
    input u;
    R x (r = 1);
    R y (r = 1);
    p -> x;
    p -> y;
    r -> q;
}
model M {
    Bad b;
    Se s (e = 1);
    s -> b.p;
}",
        expect![[r#"
            R022 12:9 parameter `k` of `Bad` has no default, and `b` does not set it
            R022 12:9 input `u` of `Bad` has no default, and `b` does not set it
            R025 8:5 port `p` has more than one inside bond
            R028 9:5 a bond cannot join two ports of the same capsule directly
        "#]],
    );
}

#[test]
fn self_instantiation_is_an_error() {
    check_diags(
        "capsule A { port p; B b; p -> b; }\ncapsule B { port p; A a; p -> a; }\nmodel M { Se s (e = 1); A a; s -> a; }",
        expect![[r#"
            R023 2:21 capsule `A` instantiates itself: A -> B -> A
        "#]],
    );
}

#[test]
fn bond_structure_errors() {
    check_diags(
        "model M {
    port p;
    Se s (e = 1);
    1 j;
    0 lonely;
    TF tf (n = 2);
    R r (r = 1);
    C c (k = 1);
    b: s -> j -> r;
    j -> j;
    j -> tf.1;
    j -> tf.1;
    c -> j;
    s.1 -> r;
    q -> r;
    R r2 (r = 1);
    j -> r2;
    j -> r2;
}",
        expect![[r#"
            R040 2:5 a model has no power ports
            R029 9:5 the named bond `b` is a chain of 2 bonds
            R030 10:5 this bond runs from `j` to itself
            R028 14:5 Se `s` has no port `1`
            R008 15:5 unknown name `q`
            R033 5:7 junction `lonely` has no bonds
            R032 6:8 port 1 of TF `tf` is bonded 2 times
            R032 6:8 port 2 of TF `tf` is not bonded
            R031 16:7 R `r2` is a one-port, but has 2 bonds
            R034 13:5 this bond points out of C `c`; the usual orientation is into it
        "#]],
    );
}

#[test]
fn experiment_settings() {
    let graph = graph_of(
        "model M { param T = 3; experiment { start = 1 [min]; stop = 2*T; interval = 1 [ms]; rtol = 1e-6; atol = 1e-9; max_step = 0.1; solver = \"rk4\"; } }",
    );
    let x = &graph.experiment;
    // Settings stay expressions (`stop = 2*T` follows `--param T`); at the defaults:
    let values = super::params::param_values(&graph);
    let at = |e: &Option<crate::graph::Expr>| {
        e.as_ref()
            .map(|e| super::params::eval_const(e, &values).expect("constant"))
    };
    assert_eq!(
        (at(&x.start), at(&x.stop), at(&x.interval)),
        (Some(60.0), Some(6.0), Some(1e-3))
    );
    assert_eq!(
        (at(&x.rtol), at(&x.atol), at(&x.max_step)),
        (Some(1e-6), Some(1e-9), Some(0.1))
    );
    assert!(
        matches!(x.stop, Some(crate::graph::Expr::Binary(..))),
        "{:?}",
        x.stop
    );
    assert_eq!(x.solver.as_deref(), Some("rk4"));
    check_diags(
        "model M {
    experiment { stpo = 1; stop = \"x\"; solver = 3; rtol = 1; tolerance = 2; interval = t; }
    experiment { }
}",
        expect![[r#"
            R041 3:5 a model has at most one experiment block
            R035 2:18 unknown experiment setting `stpo` (ignored)
            R036 2:35 `stop` is a number, not text
            R036 2:40 `solver` is a name in quotes
            R041 2:62 `tolerance` is set twice
            R036 2:88 the experiment setting `interval` must be constant, but reads time `t`
        "#]],
    );
}

#[test]
fn item_kind_misuse() {
    let (_, diags) = run(
        "fn f(x) = x;\nmodel Other { }\ncapsule Cap { port a; R r (r = 1); a -> r; experiment { } }\nmodel M { f x; Other o; Strut s; param k = Cap(1); Se src (e = 1); C c; src -> c; }",
        &[],
        Some("M"),
    );
    expect![[r#"
        R039 4:11 `f` is a function, not an element kind or capsule
        R039 4:16 `Other` is a model; only capsules can be instantiated
        R015 4:25 unknown element kind or capsule `Strut`
        R039 4:44 `Cap` is a capsule or model, not a function
        R019 4:70 C `c` needs a stiffness `k` or compliance `c`
    "#]]
    .assert_eq(&diags);
}

#[test]
fn reversed_port_bond_hint_shows_the_right_spelling() {
    let main = format!(
        "{STRUT}\nmodel M {{ Sf g (f = 0); Spring s; 1 body; I m (m = 1); g -> s.a; body -> s.b; body -> m; }}"
    );
    let mut world = MemoryWorld::new();
    let id = world.add_file("main.bg", &main);
    let (_, diags) = lower(&mut world, id, None);
    let reversed = diags
        .iter()
        .find(|d| d.code == "R026")
        .expect("a reversed-bond error");
    assert_eq!(reversed.hint.as_deref(), Some("write `s.b -> body`"));
}

#[test]
fn wrong_argument_message_lists_the_allowed_ones() {
    let (_, diags) = run("model M { Se s (e = 1); I x (k = 1); s -> x; }", &[], None);
    assert!(
        diags.contains("R016 1:30 I has no argument `k`; expected `m` or `p0`"),
        "{diags}"
    );
}

#[test]
fn library_items_lists_docs_ports_and_params() {
    let mut world = MemoryWorld::new();
    let id = world.add_file(
        "lib.bg",
        &format!("{STRUT}\n/// Doubles.\nfn double(x) = 2 * x;"),
    );
    let (items, diags) = super::library_items(&mut world, id);
    assert!(diags.is_empty(), "{diags:?}");
    let names: Vec<&str> = items.iter().map(|i| i.name.as_str()).collect();
    assert_eq!(names, ["Spring", "double"]);
    let spring = &items[0];
    assert_eq!(
        spring.doc.as_deref().map(str::trim),
        Some("A spring between two bodies.")
    );
    let ports: Vec<(&str, Option<bool>)> = spring
        .ports
        .iter()
        .map(|p| (p.name.as_str(), p.enters))
        .collect();
    assert_eq!(ports, [("a", Some(true)), ("b", Some(false))]);
    assert_eq!(spring.params[0].default.as_deref(), Some("2 [kN/m]"));
    assert_eq!(spring.params[0].unit.as_deref(), Some("kN/m"));
    assert_eq!(spring.inputs[0].value.as_deref(), Some("1"));
    let outputs: Vec<&str> = spring.outputs.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(outputs, ["x", "force"]);
    assert_eq!(items[1].fn_params, ["x"]);
}

#[test]
fn noevent_takes_one_argument_and_source_orientation_warns() {
    let (graph, diags) = run(
        "model M { MSe s (e = noevent(t < 1, 2)); R r (r = 1); r -> s; }",
        &[],
        None,
    );
    assert!(graph.is_none());
    let codes: Vec<&str> = diags.lines().map(|l| &l[..4]).collect();
    // The arity error, then one warning for each end: out of R, into MSe.
    assert_eq!(codes, ["R011", "R034", "R034"], "{diags}");
}

/// `n` capsules `A1..An`: `A1` holds 2 elements, each `Ak` holds `copies` of
/// `A(k-1)` and one junction of its own.
fn capsule_tree(n: usize, copies: usize) -> String {
    let mut text = String::from("capsule A1 { 1 j; R r (r = 1); j -> r; }\n");
    for k in 2..=n {
        text.push_str(&format!("capsule A{k} {{ 0 j;"));
        for c in 0..copies {
            text.push_str(&format!(" A{} a{c};", k - 1));
        }
        text.push_str(" }\n");
    }
    text
}

#[test]
fn a_capsule_tree_past_the_element_cap_is_refused_before_flattening() {
    // A40 of a doubling tree: A1 holds 2 elements and A(k) = 2·(16 + A(k-1)) (two
    // instances at 16 each), so A40 = 34·2^39 − 32.
    let mut main = String::from("capsule A1 { 1 j; R r (r = 1); j -> r; }\n");
    for k in 2..=40 {
        main.push_str(&format!("capsule A{k} {{ A{0} a; A{0} b; }}\n", k - 1));
    }
    main.push_str("model M { A40 x; }\n");
    check_diags(
        &main,
        expect![[r#"
            R043 41:15 instance `x` would flatten to a size of 18691697672160 (an element counts 1, a capsule instance 16), past the cap of 10000000
        "#]],
    );
    // A(k) = 3·(16 + A(k-1)) + 1 junction from A1 = 2, so A(k) = 26.5·3^(k-1) − 24.5:
    // A12 = 4694371 fits, A13 = 14083162 does not; the model's own four elements come
    // first.
    let mut main = capsule_tree(13, 3);
    main.push_str("model M { Se s (e = 1); 1 j; R r (r = 1); 0 k; s -> j -> k -> r; A13 big; }\n");
    let (graph, _) = run(&main, &[], None);
    assert!(graph.is_none());
    let mut world = MemoryWorld::new();
    let id = world.add_file("main.bg", &main);
    let (_, diags) = lower(&mut world, id, None);
    let [diag] = diags.as_slice() else {
        panic!("one diagnostic expected: {diags:?}")
    };
    assert_eq!(diag.code, "R043");
    assert_eq!(
        diag.message,
        "instance `big` would flatten to a size of 14083162 (an element counts 1, a capsule instance 16), past the cap of 10000000"
    );
    assert_eq!(
        diag.notes,
        [
            "capsule path of the bulk of them: `A13` → 3 × `A12` → 3 × `A11` → 3 × `A10` → 3 × `A9` → … → 3 × `A2` → 3 × `A1`",
            "the model has a size of 4 before it",
        ]
    );
    // 2^70 saturates: the count is a lower bound, still far past the cap.
    let mut main = capsule_tree(70, 2);
    main.push_str("model M { A70 x; A70 y; }\n");
    check_diags(
        &main,
        expect![[r#"
            R043 71:15 instance `x` would flatten to a size of 18446744073709551615 (an element counts 1, a capsule instance 16), past the cap of 10000000
        "#]],
    );
}

#[test]
fn a_param_named_like_a_law_variable_is_shadowed_with_a_warning() {
    check_diags(
        "capsule Damper { port p; param f = 2; input e = 1; R d { e = 3 * f }; MR m { f = e * 2 }; 1 j; p -> j; j -> d; j -> m; }
model M { param q = 1; Se s (e = 1); C c { e = 10 * q }; Damper x; 1 j; s -> j; j -> x; j -> c; output y = x.d.e + q; }",
        expect![[r#"
            R044 2:53 `q` here is the state `c.q`, not the parameter `q`
            R044 1:66 `f` here is the flow `d.f`, not the parameter `f`
            R044 1:82 `e` here is the effort `m.e`, not the input `e`
        "#]],
    );
}
