//! Items, statements and doc comments.

use expect_test::expect;

use super::check;

#[test]
fn empty_file() {
    check(
        "",
        expect![[r#"
        (file)
    "#]],
    );
    check(
        "  // just a comment\n/* and a block */\n",
        expect![[r#"
        (file)
    "#]],
    );
}

#[test]
fn use_items() {
    check(
        "use stdlib::vehicle::{Strut, Tyre};\nuse stdlib::road::bump_velocity;\nuse parts::Lever;\nuse a::b::{X,};",
        expect![[r#"
            (file
              (use stdlib::vehicle {Strut Tyre})
              (use stdlib::road {bump_velocity})
              (use parts {Lever})
              (use a::b {X}))
        "#]],
    );
}

#[test]
fn fn_items() {
    check(
        "fn f(a, b) = a + b;\nfn g() = 1;\n/// Doubled.\nfn twice(x) = 2*x;",
        expect![[r#"
        (file
          (fn f (a b) (+ a b))
          (fn g () 1.0)
          (fn twice (x) (* 2.0 x)
            (doc "Doubled.")))
    "#]],
    );
}

#[test]
fn capsule_statements() {
    check(
        r#"capsule Strut {
    port top, bottom;
    param k = 20 [kN/m];
    param m;
    input u = 1;
    input v;
    output travel = spring.q;
    experiment { stop = 15 [s]; interval = 0.001 [s]; solver = "bdf"; tolerance = 1e-8; }
    experiment {}
}"#,
        expect![[r#"
            (file
              (capsule Strut
                (port top bottom)
                (param k 20.0[kN m^-1])
                (param m)
                (input u 1.0)
                (input v)
                (output travel spring.q)
                (experiment
                  (stop 15.0[s])
                  (interval 0.001[s])
                  (solver "bdf")
                  (tolerance 1e-8))
                (experiment)))
        "#]],
    );
}

#[test]
fn declarations() {
    check(
        "model M {
    0 j;
    1 s;
    I body (m = ms, p0 = 0);
    R d (r = 1,);
    C c { e = q / 2 }
    R r { e = f; f = e; };
    MR mr (a = 1) { e = a * f; }
    Strut front (k = kf, c = cf);
    Se src ();
}",
        expect![[r#"
            (file
              (model M
                (decl 0 j)
                (decl 1 s)
                (decl I body
                  (arg m ms)
                  (arg p0 0.0))
                (decl R d
                  (arg r 1.0))
                (decl C c
                  (law e (/ q 2.0)))
                (decl R r
                  (law e f)
                  (law f e))
                (decl MR mr
                  (arg a 1.0)
                  (law e (* a f)))
                (decl Strut front
                  (arg k kf)
                  (arg c cf))
                (decl Se src)))
        "#]],
    );
}

#[test]
fn bonds() {
    check(
        "model M {\n  road -> tyre_j -> wheel;\n  b7: strut_j -> rel;\n  x -> lever.1;  lever.2 -> y;\n  front.top -> body;\n}",
        expect![[r#"
            (file
              (model M
                (bonds road -> tyre_j -> wheel)
                (bonds b7: strut_j -> rel)
                (bonds x -> lever.1)
                (bonds lever.2 -> y)
                (bonds front.top -> body)))
        "#]],
    );
}

#[test]
fn doc_comments() {
    check(
        "/// A model.
/// Second line.
model M {
    /// Mass.
    ///
    ///   indented
    param m = 1;
    //// four slashes is a plain comment
    param k = 2;
    /// doc before a plain comment
    // plain
    param c = 3;
    output y = /// not a doc
        m;
    /// Stray, before the closing brace.
}
/// Stray, at the end of the file.
",
        expect![[r#"
            (file
              (model M
                (doc "A model.\nSecond line.")
                (param m 1.0
                  (doc "Mass.\n\n  indented"))
                (param k 2.0)
                (param c 3.0
                  (doc "doc before a plain comment"))
                (output y m)))
        "#]],
    );
}

#[test]
fn spans_cover_their_text() {
    let text = "model M {\n  /// d\n  I body (m = 2 [kg]);\n  a -> b;\n}";
    let file = crate::parse(&super::source(text)).expect("valid");
    let crate::ast::Item::Component(model) = &file.items[0] else {
        panic!("a model")
    };
    assert_eq!(&text[file.span.range()], text);
    assert_eq!(&text[model.span.range()], text);
    let crate::ast::Stmt::Decl(decl) = &model.body[0] else {
        panic!("a decl")
    };
    assert_eq!(&text[decl.span.range()], "I body (m = 2 [kg]);");
    assert_eq!(&text[decl.kind.span.range()], "I");
    assert_eq!(&text[decl.args[0].span.range()], "m = 2 [kg]");
    assert_eq!(&text[decl.args[0].value.span.range()], "2 [kg]");
    let crate::ast::ExprKind::Number {
        unit: Some(unit), ..
    } = &decl.args[0].value.kind
    else {
        panic!("unit")
    };
    assert_eq!(&text[unit.span.range()], "[kg]");
    assert_eq!(decl.span.file, crate::FileId(7));
    let crate::ast::Stmt::Bonds(chain) = &model.body[1] else {
        panic!("bonds")
    };
    assert_eq!(&text[chain.ends[1].span().range()], "b");
}

/// A port reference's span is worked out from its segments (`PortRef::span`); it is
/// the text of the reference, dots included.
#[test]
fn dotted_port_references_span_their_text() {
    let text = "model M {\n  front.spring -> tf.1 -> x;\n}";
    let file = crate::parse(&super::source(text)).expect("valid");
    let crate::ast::Item::Component(model) = &file.items[0] else {
        panic!("a model")
    };
    let crate::ast::Stmt::Bonds(chain) = &model.body[0] else {
        panic!("bonds")
    };
    let spelled: Vec<&str> = chain
        .ends
        .iter()
        .map(|end| &text[end.span().range()])
        .collect();
    assert_eq!(spelled, ["front.spring", "tf.1", "x"]);
}

#[test]
fn expression_spans() {
    let text = "fn f(x) = -(x + 1) * if x then 2 else 3;";
    let file = crate::parse(&super::source(text)).expect("valid");
    let crate::ast::Item::Fn(f) = &file.items[0] else {
        panic!("a fn")
    };
    assert_eq!(&text[f.body.span.range()], "-(x + 1) * if x then 2 else 3");
    let crate::ast::ExprKind::Binary { lhs, rhs, .. } = &f.body.kind else {
        panic!("binary")
    };
    assert_eq!(&text[lhs.span.range()], "-(x + 1)");
    assert_eq!(&text[rhs.span.range()], "if x then 2 else 3");
}

/// A body of 10^5 chain cells holds 1.1 million statements, so each byte of `Stmt`
/// is a megabyte: the rare, large parts are boxed to keep the enum at the size of a
/// declaration's two names, its arguments, one pointer and a span. An expression
/// (one in each of 3 * 10^5 arguments) boxes its rare unit and call name.
#[test]
fn a_statement_stays_small() {
    use crate::ast::{Decl, Expr, Stmt};
    assert_eq!(std::mem::size_of::<Decl>(), 104);
    assert_eq!(std::mem::size_of::<crate::ast::ExprKind>(), 32);
    assert_eq!(std::mem::size_of::<crate::ast::Arg>(), 96);
    assert_eq!(std::mem::size_of::<Stmt>(), 104);
    assert_eq!(std::mem::size_of::<Expr>(), 48);
    assert_eq!(std::mem::size_of::<crate::ast::PortRef>(), 32);
}
