//! Unit tests of the DAG builder's simplifications, symbolic differentiation (against
//! central differences) and law inversion (round trips `g(g⁻¹(y)) = y`).

use super::dag::{Dag, FastMap, fold};
use super::derive::derive;
use super::invert::invert;
use crate::graph::{BinOp, BondId, Expr, Func, UnOp};
use crate::ode::{Node, NodeId};

fn param(dag: &mut Dag, i: u32) -> NodeId {
    dag.intern(Node::Param(i))
}

#[test]
fn identities_simplify_and_constants_fold() {
    let mut dag = Dag::default();
    let (x, y) = (param(&mut dag, 0), param(&mut dag, 1));
    let (zero, one) = (dag.zero(), dag.one());
    assert_eq!(dag.add(x, zero), x);
    assert_eq!(dag.add(zero, x), x);
    assert_eq!(dag.mul(x, one), x);
    assert_eq!(dag.mul(zero, x), zero);
    assert_eq!(dag.sub(x, x), zero);
    assert_eq!(dag.div(x, one), x);
    let neg = dag.neg(x);
    assert_eq!(dag.neg(neg), x, "double negation");
    let diff = dag.sub(x, y);
    let flipped = dag.sub(y, x);
    assert_eq!(dag.neg(diff), flipped, "-(x - y) = y - x");
    let (two, three) = (dag.num(2.0), dag.num(3.0));
    assert_eq!(dag.mul(two, three), dag.num(6.0));
    let three_x = dag.mul(three, x);
    let six = dag.num(6.0);
    let six_x = dag.mul(x, six);
    assert_eq!(dag.mul(two, three_x), six_x, "constants gather and fold");
    // Params stay symbolic, and equal expressions are one node.
    let sum = dag.add(x, y);
    assert!(matches!(dag.node(sum), Node::Binary(BinOp::Add, a, b) if a == x && b == y));
    assert_eq!(dag.add(x, y), sum);
    // 0·∞ is not folded away.
    let inf = dag.num(f64::INFINITY);
    let product = dag.mul(zero, inf);
    assert!(dag.constant(product).is_some_and(f64::is_nan));
}

/// Evaluate a DAG node with param `i` = `values[i]`.
fn eval(dag: &Dag, id: NodeId, values: &[f64]) -> f64 {
    match dag.node(id) {
        Node::Const(c) => c,
        Node::Param(i) => values[i as usize],
        Node::Unary(UnOp::Neg, a) => -eval(dag, a, values),
        Node::Unary(UnOp::Not, a) => f64::from(eval(dag, a, values) == 0.0),
        Node::Binary(op, a, b) => fold(op, eval(dag, a, values), eval(dag, b, values)),
        Node::Call1(f, a) => f.eval(&[eval(dag, a, values)]),
        Node::Call2(f, a, b) => f.eval(&[eval(dag, a, values), eval(dag, b, values)]),
        Node::If(c, a, b) => {
            if eval(dag, c, values) != 0.0 {
                eval(dag, a, values)
            } else {
                eval(dag, b, values)
            }
        }
        other => panic!("unexpected leaf {other:?}"),
    }
}

#[test]
fn derivatives_match_central_differences() {
    let mut dag = Dag::default();
    let (x, y) = (param(&mut dag, 0), param(&mut dag, 1));
    let mut exprs = Vec::new();
    for f in [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Atan,
        Func::Sinh,
        Func::Cosh,
        Func::Tanh,
        Func::Exp,
        Func::Abs,
    ] {
        let xy = dag.mul(x, y);
        exprs.push(dag.call1(f, xy));
    }
    for f in [Func::Log, Func::Log10, Func::Sqrt] {
        let sq = dag.mul(x, x);
        let one = dag.one();
        let pos = dag.add(sq, one);
        exprs.push(dag.call1(f, pos));
    }
    for f in [Func::Atan2, Func::Hypot, Func::Min, Func::Max] {
        exprs.push(dag.call2(f, x, y));
    }
    let q = dag.div(x, y);
    exprs.push(q);
    let half = dag.num(0.5);
    let sin = dag.call1(Func::Sin, x);
    let asin_arg = dag.mul(half, sin);
    exprs.push(dag.call1(Func::Asin, asin_arg));
    exprs.push(dag.call1(Func::Acos, asin_arg));
    let y2 = dag.mul(y, y);
    let one = dag.one();
    let base = dag.add(y2, one);
    exprs.push(dag.pow(base, x));
    let three = dag.num(3.0);
    exprs.push(dag.pow(x, three));
    let c = dag.binary(BinOp::Gt, x, y);
    let x2 = dag.mul(x, x);
    exprs.push(dag.if_(c, x2, y));
    let mut rng = fastrand::Rng::with_seed(3);
    for &e in &exprs {
        let mut memo = FastMap::default();
        let mut by_x = |dag: &mut Dag, node: Node| {
            if node == Node::Param(0) {
                dag.one()
            } else {
                dag.zero()
            }
        };
        let d = derive(&mut dag, e, &mut memo, &mut by_x);
        for _ in 0..10 {
            let (a, b) = (0.2 + 0.8 * rng.f64(), 0.2 + 0.8 * rng.f64());
            let h = 1e-6;
            let numeric = (eval(&dag, e, &[a + h, b]) - eval(&dag, e, &[a - h, b])) / (2.0 * h);
            let exact = eval(&dag, d, &[a, b]);
            assert!(
                (numeric - exact).abs() <= 1e-6 * (1.0 + exact.abs()),
                "{:?}: {exact} vs {numeric}",
                dag.node(e)
            );
        }
    }
}

/// Evaluate a law with its own flow `x` (Flow(0)), effort `y` (Effort(0)) and param
/// `i` = `params[i]`.
fn eval_expr(e: &Expr, x: f64, y: f64, params: &[f64]) -> f64 {
    let go = |e: &Expr| eval_expr(e, x, y, params);
    match e {
        Expr::Const(c) => *c,
        Expr::Flow(_) => x,
        Expr::Effort(_) => y,
        Expr::Param(p) => params[p.index()],
        Expr::Unary(UnOp::Neg, a) => -go(a),
        Expr::Binary(op, a, b) => fold(*op, go(a), go(b)),
        Expr::Call(f, args) => f.eval(&args.iter().map(go).collect::<Vec<_>>()),
        Expr::NoEvent(a) => go(a),
        other => panic!("unexpected {other:?}"),
    }
}

fn parse_law(text: &str) -> Expr {
    // A tiny prefix notation keeps the test independent of the front end.
    fn go(tokens: &mut std::slice::Iter<'_, &str>) -> Expr {
        let t = *tokens.next().expect("token");
        let bin = |op, tokens: &mut std::slice::Iter<'_, &str>| {
            let a = go(tokens);
            let b = go(tokens);
            Expr::Binary(op, Box::new(a), Box::new(b))
        };
        match t {
            "+" => bin(BinOp::Add, tokens),
            "-" => bin(BinOp::Sub, tokens),
            "*" => bin(BinOp::Mul, tokens),
            "/" => bin(BinOp::Div, tokens),
            "^" => bin(BinOp::Pow, tokens),
            "neg" => Expr::Unary(UnOp::Neg, Box::new(go(tokens))),
            "x" => Expr::Flow(BondId(0)),
            "k" => Expr::Param(crate::graph::ParamId(0)),
            "m" => Expr::Param(crate::graph::ParamId(1)),
            name => match Func::from_name(name) {
                Some(f) => Expr::Call(f, (0..f.arity()).map(|_| go(tokens)).collect()),
                None => Expr::Const(name.parse().expect("a number")),
            },
        }
    }
    let tokens: Vec<&str> = text.split_whitespace().collect();
    go(&mut tokens.iter())
}

#[test]
fn invertible_laws_round_trip() {
    let laws = [
        "* k x",                                 // r·f
        "+ / x k m",                             // f/r + e0
        "* * k x abs x",                         // k·f·|f|
        "* * k ^ x 2 sign x",                    // k·f²·sign(f)
        "* sign x sqrt abs x",                   // sign(f)·sqrt|f|
        "* k ^ x 3",                             // c·f³
        "- exp x 1",                             // exp(f) − 1
        "* * * k m sign x sqrt / * 2 abs x 875", // Cd·A·sign(e)·sqrt(2|e|/ρ)
        "neg / k - m x",                         // −k/(m − f)
    ];
    let is_x = |e: &Expr| *e == Expr::Flow(BondId(0));
    let mut rng = fastrand::Rng::with_seed(5);
    for text in laws {
        let law = parse_law(text);
        let inverse = invert(&law, &is_x, Expr::Effort(BondId(0)))
            .unwrap_or_else(|| panic!("{text}: no inverse"));
        for _ in 0..10 {
            let params = [0.5 + rng.f64(), 2.0 + rng.f64()];
            let x = 1.5 * (2.0 * rng.f64() - 1.0);
            let y = eval_expr(&law, x, 0.0, &params);
            let back = eval_expr(&inverse, 0.0, y, &params);
            assert!(
                (back - x).abs() <= 1e-9 * (1.0 + x.abs()),
                "{text}: x = {x}, g⁻¹(g(x)) = {back}"
            );
        }
    }
}

#[test]
fn laws_without_a_clean_inverse_are_refused() {
    let is_x = |e: &Expr| *e == Expr::Flow(BondId(0));
    for text in ["^ x 2", "* x x", "+ x ^ x 3", "sin x", "* x cos x"] {
        let law = parse_law(text);
        assert!(
            invert(&law, &is_x, Expr::Effort(BondId(0))).is_none(),
            "{text} has no monotone inverse"
        );
    }
}
