//! Every parse diagnostic: code, position, message.

use expect_test::expect;

use super::check;

#[test]
fn syntax_errors_name_what_was_expected() {
    check(
        "model M { port a b; }",
        expect![[r#"
        error P001 1:18: expected `;` or `,`, found `b`
    "#]],
    );
    check(
        "model M { output y = ; }",
        expect![[r#"
        error P001 1:22: expected an expression, found `;`
    "#]],
    );
    check(
        "model M { output y = 1 2; }",
        expect![[r#"
        error P001 1:24: expected `;`, a unit `[…]` or an operator, found `2`
    "#]],
    );
    check(
        "model M { param if = 1; }",
        expect![[r#"
        error P001 1:17: expected a name, found keyword `if`
        hint: keyword `if` is reserved and cannot be used as a name
    "#]],
    );
    check(
        "model M { 3 }",
        expect![[r#"
        error P001 1:11: expected a statement or `}`, found `3`
    "#]],
    );
    check(
        "garbage",
        expect![[r#"
        error P001 1:1: expected an item (`use`, `fn`, `model` or `capsule`), found `garbage`
    "#]],
    );
    check(
        "model M { output y = a = b; }",
        expect![[r#"
        error P001 1:24: expected `;`, `(` or an operator, found `=`
        hint: to compare, write `==`
    "#]],
    );
    check(
        "model M {",
        expect![[r#"
        error P001 1:10: expected a statement or `}`, found end of file
    "#]],
    );
    check(
        "model M { I m (k = 1) }",
        expect![[r#"
        error P001 1:23: expected `;` or `{`, found `}`
    "#]],
    );
    check(
        "model M { output y = 1 [kN/]; }",
        expect![[r#"
        error P001 1:28: expected a unit name, found `]`
    "#]],
    );
    check(
        "model M {\n  param a = 1 // one\n  param b = 2;\n}",
        expect![[r#"
        error P001 3:3: expected `;`, a unit `[…]` or an operator, found keyword `param`
        hint: is a `;` missing at the end of the previous line?
    "#]],
    );
    check(
        "model M {} garbage",
        expect![[r#"
            error P001 1:12: expected an item (`use`, `fn`, `model` or `capsule`) or end of file, found `garbage`
        "#]],
    );
    check(
        "\u{0}\u{1}",
        expect![[r#"
        error P001 1:1: expected an item (`use`, `fn`, `model` or `capsule`), found the character `\u{0}`
    "#]],
    );
}

#[test]
fn lexical_errors() {
    check(
        "model M {\n  /* never closed\n}",
        expect![[r#"
        error P002 2:3: unterminated block comment
        hint: close it with `*/` (block comments do not nest)
    "#]],
    );
    check(
        "model M { experiment { solver = \"bdf; } }",
        expect![[r#"
        error P003 1:33: unterminated string
        hint: a string ends with `"` on the same line
    "#]],
    );
}

#[test]
fn range_errors() {
    check(
        "fn f() = 1e999;",
        expect![[r#"
        error P006 1:10: number `1e999` is too large for a 64-bit float
        hint: the largest finite value is about 1.8e308
    "#]],
    );
    check(
        "fn f() = 1 [m^99999999999];",
        expect![[r#"
        error P007 1:13: the power of unit `m` does not fit in a 32-bit integer
    "#]],
    );
    check(
        "fn f() = 1 [m/s^-2147483648];",
        expect![[r#"
        error P007 1:15: the power of unit `s` does not fit in a 32-bit integer
    "#]],
    );
}
