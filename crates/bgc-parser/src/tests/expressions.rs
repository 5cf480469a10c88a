//! Precedence, associativity, primaries and units.

use expect_test::expect;

use super::check_exprs;

#[test]
fn unary_minus_binds_looser_than_power() {
    check_exprs(
        &["-x^2", "2^-1", "-2^-x^2", "- -x", "a - -b"],
        expect![[r#"
        (neg (^ x 2.0))
        (^ 2.0 (neg 1.0))
        (neg (^ 2.0 (neg (^ x 2.0))))
        (neg (neg x))
        (- a (neg b))
    "#]],
    );
}

#[test]
fn power_is_right_associative() {
    check_exprs(
        &["2^3^2", "(2^3)^2", "a*b^c*d"],
        expect![[r#"
        (^ 2.0 (^ 3.0 2.0))
        (^ (^ 2.0 3.0) 2.0)
        (* (* a (^ b c)) d)
    "#]],
    );
}

#[test]
fn arithmetic_precedence_and_left_associativity() {
    check_exprs(
        &["a - b - c", "a / b / c", "a + b * c - d / e", "(a + b) * c"],
        expect![[r#"
        (- (- a b) c)
        (/ (/ a b) c)
        (- (+ a (* b c)) (/ d e))
        (* (+ a b) c)
    "#]],
    );
}

#[test]
fn logic_precedence() {
    check_exprs(
        &[
            "a < b and not c or d",
            "not a < b",
            "not a and b",
            "a or b and c",
            "a + 1 >= b * 2 == c",
        ],
        expect![[r#"
            (or (and (< a b) (not c)) d)
            (not (< a b))
            (and (not a) b)
            (or a (and b c))
            (== (>= (+ a 1.0) (* b 2.0)) c)
        "#]],
    );
}

#[test]
fn if_is_the_loosest_and_its_else_extends_right() {
    check_exprs(
        &[
            "if c then a else b + 1",
            "1 + if c then a else b",
            "if a then if b then 1 else 2 else 3",
            "if a then 1 else if b then 2 else 3",
            "if if p then q else r then 1 else 0",
            "-if c then 1 else 2",
        ],
        expect![[r#"
            (if c a (+ b 1.0))
            (+ 1.0 (if c a b))
            (if a (if b 1.0 2.0) 3.0)
            (if a 1.0 (if b 2.0 3.0))
            (if (if p q r) 1.0 0.0)
            (neg (if c 1.0 2.0))
        "#]],
    );
}

#[test]
fn numbers() {
    check_exprs(
        &["1", "1.5", "1e-8", "2.5E3", ".5", "1e+3", "0.001"],
        expect![[r#"
        1.0
        1.5
        1e-8
        2500.0
        0.5
        1000.0
        0.001
    "#]],
    );
}

#[test]
fn units() {
    check_exprs(
        &[
            "16 [kN/m]",
            "1200[N*s/m]",
            "9.81 [m/s^2]",
            "2 [kg*m^2]",
            "3 [1/s]",
            "4 [mm^2]",
            "1 [m/s/s]",
            "1 [a/b*c]",
            "1 [s^-2]",
        ],
        expect![[r#"
            16.0[kN m^-1]
            1200.0[N s m^-1]
            9.81[m s^-2]
            2.0[kg m^2]
            3.0[1 s^-1]
            4.0[mm^2]
            1.0[m s^-1 s^-1]
            1.0[a b^-1 c]
            1.0[s^-2]
        "#]],
    );
}

#[test]
fn paths_and_calls() {
    check_exprs(
        &[
            "t",
            "front.spring.q",
            "lever.1.e",
            "sin(x)",
            "atan2(y, x)",
            "noevent(x > 0)",
            "f()",
            "max(a, b,)",
            "self.type",
        ],
        expect![[r#"
            t
            front.spring.q
            lever.1.e
            (call sin x)
            (call atan2 y x)
            (call noevent (> x 0.0))
            (call f)
            (call max a b)
            self.type
        "#]],
    );
}

#[test]
fn words_containing_keywords_are_names() {
    check_exprs(
        &[
            "input_force",
            "ifx + order",
            "notable - andy",
            "elsewhere * thenceforth",
            "true",
        ],
        expect![[r#"
        input_force
        (+ ifx order)
        (- notable andy)
        (* elsewhere thenceforth)
        true
    "#]],
    );
}
