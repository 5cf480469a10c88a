//! Symbolic differentiation over the DAG. The caller says what the derivative of each
//! leaf is (time, params, states, variables), so one routine serves the time
//! derivative of dependent storage, the Jacobian and the linearity test of loops.

use super::dag::Dag;
use super::memo::Memo;
use crate::ode::{BinOp, Func, Node, NodeId, UnOp};

/// The derivative of a leaf node (`Time`, `Param`, `State` or `Var`); constants and
/// modes (piecewise constant between events) have derivative zero without asking.
pub type LeafRule<'a> = dyn FnMut(&mut Dag, Node) -> NodeId + 'a;

/// d `root` / d (whatever `leaf` differentiates by), memoized in `memo` so that a
/// shared subexpression is differentiated once.
pub fn derive(
    dag: &mut Dag,
    root: NodeId,
    memo: &mut impl Memo,
    leaf: &mut LeafRule<'_>,
) -> NodeId {
    if let Some(d) = memo.get(root) {
        return d;
    }
    let node = dag.node(root);
    let d = match node {
        Node::Const(_) | Node::Mode(_) | Node::Held(_) => dag.zero(),
        Node::Time | Node::Param(_) | Node::State(_) | Node::Var(_) => leaf(dag, node),
        Node::Unary(UnOp::Neg, a) => {
            let da = derive(dag, a, memo, leaf);
            dag.neg(da)
        }
        Node::Unary(UnOp::Not, _) => dag.zero(),
        Node::Binary(op, a, b) => {
            let da = derive(dag, a, memo, leaf);
            let db = derive(dag, b, memo, leaf);
            derive_binary(dag, op, a, b, da, db)
        }
        Node::Call1(f, a) => {
            let da = derive(dag, a, memo, leaf);
            if dag.is_const(da, 0.0) {
                dag.zero()
            } else {
                let outer = derive_call1(dag, f, a, root);
                dag.mul(outer, da)
            }
        }
        Node::Call2(f, a, b) => {
            let da = derive(dag, a, memo, leaf);
            let db = derive(dag, b, memo, leaf);
            derive_call2(dag, f, a, b, root, da, db)
        }
        Node::If(c, a, b) => {
            let da = derive(dag, a, memo, leaf);
            let db = derive(dag, b, memo, leaf);
            dag.if_(c, da, db)
        }
    };
    memo.insert(root, d);
    d
}

pub(super) fn derive_binary(
    dag: &mut Dag,
    op: BinOp,
    a: NodeId,
    b: NodeId,
    da: NodeId,
    db: NodeId,
) -> NodeId {
    match op {
        BinOp::Add => dag.add(da, db),
        BinOp::Sub => dag.sub(da, db),
        // One factor that does not vary (k·x, x·k): the general rule's 0·b (or a·0)
        // folds to zero and adding zero gives the other term back, so those two calls
        // are skipped. Only when the term is not a constant (0 + c folds anew) and the
        // factor facing zero is not a constant either (0·∞ is NaN).
        BinOp::Mul if dag.is_const(da, 0.0) && dag.constant(b).is_none() => {
            let r = dag.mul(a, db);
            if dag.constant(r).is_none() {
                r
            } else {
                dag.add(da, r)
            }
        }
        BinOp::Mul if dag.is_const(db, 0.0) && dag.constant(a).is_none() => {
            let l = dag.mul(da, b);
            if dag.constant(l).is_none() {
                l
            } else {
                dag.add(l, db)
            }
        }
        BinOp::Mul => {
            let l = dag.mul(da, b);
            let r = dag.mul(a, db);
            dag.add(l, r)
        }
        // A divisor that does not vary: with plain operands a/b is the node being
        // differentiated (it exists) and not a constant, so the general rule's
        // (a/b)·0 folds to zero and da - 0 to da: only the last division is new.
        BinOp::Div if dag.is_const(db, 0.0) && plain(dag, a) && plain(dag, b) => dag.div(da, b),
        BinOp::Div => {
            // (da - (a/b)·db) / b
            let q = dag.div(a, b);
            let qdb = dag.mul(q, db);
            let num = dag.sub(da, qdb);
            dag.div(num, b)
        }
        BinOp::Pow => {
            let zero_db = dag.is_const(db, 0.0);
            let zero_da = dag.is_const(da, 0.0);
            let mut total = dag.zero();
            if !zero_da {
                // b · a^(b-1) · da
                let one = dag.one();
                let bm1 = dag.sub(b, one);
                let p = dag.pow(a, bm1);
                let bp = dag.mul(b, p);
                total = dag.mul(bp, da);
            }
            if !zero_db {
                // a^b · ln(a) · db
                let p = dag.pow(a, b);
                let ln = dag.call1(Func::Log, a);
                let t = dag.mul(p, ln);
                let t = dag.mul(t, db);
                total = dag.add(total, t);
            }
            total
        }
        BinOp::Lt
        | BinOp::Le
        | BinOp::Gt
        | BinOp::Ge
        | BinOp::Eq
        | BinOp::Ne
        | BinOp::And
        | BinOp::Or => dag.zero(),
    }
}

/// Neither a constant nor a negation: `Dag::binary` interns such operands as given.
pub(super) fn plain(dag: &Dag, id: NodeId) -> bool {
    !matches!(dag.node(id), Node::Const(_) | Node::Unary(UnOp::Neg, _))
}

/// f'(a) for a one-argument function; `value` is the node f(a) itself.
pub(super) fn derive_call1(dag: &mut Dag, f: Func, a: NodeId, value: NodeId) -> NodeId {
    let one = dag.one();
    match f {
        Func::Sin => dag.call1(Func::Cos, a),
        Func::Cos => {
            let s = dag.call1(Func::Sin, a);
            dag.neg(s)
        }
        Func::Tan => {
            let c = dag.call1(Func::Cos, a);
            let c2 = dag.mul(c, c);
            dag.div(one, c2)
        }
        Func::Asin | Func::Acos => {
            let a2 = dag.mul(a, a);
            let d = dag.sub(one, a2);
            let s = dag.call1(Func::Sqrt, d);
            let r = dag.div(one, s);
            if f == Func::Acos { dag.neg(r) } else { r }
        }
        Func::Atan => {
            let a2 = dag.mul(a, a);
            let d = dag.add(one, a2);
            dag.div(one, d)
        }
        Func::Sinh => dag.call1(Func::Cosh, a),
        Func::Cosh => dag.call1(Func::Sinh, a),
        Func::Tanh => {
            let v2 = dag.mul(value, value);
            dag.sub(one, v2)
        }
        Func::Exp => value,
        Func::Log => dag.div(one, a),
        Func::Log10 => {
            let ln10 = dag.num(std::f64::consts::LN_10);
            let d = dag.mul(a, ln10);
            dag.div(one, d)
        }
        Func::Sqrt => {
            let two = dag.num(2.0);
            let d = dag.mul(two, value);
            dag.div(one, d)
        }
        Func::Abs => dag.call1(Func::Sign, a),
        // Piecewise constant: zero almost everywhere.
        Func::Sign | Func::Floor | Func::Ceil => dag.zero(),
        Func::Atan2 | Func::Min | Func::Max | Func::Hypot => {
            panic!("two-argument function {f:?} in a Call1 node")
        }
    }
}

pub(super) fn derive_call2(
    dag: &mut Dag,
    f: Func,
    a: NodeId,
    b: NodeId,
    value: NodeId,
    da: NodeId,
    db: NodeId,
) -> NodeId {
    if dag.is_const(da, 0.0) && dag.is_const(db, 0.0) {
        return dag.zero();
    }
    match f {
        Func::Atan2 => {
            // atan2(y = a, x = b): (x·dy - y·dx) / (x² + y²)
            let l = dag.mul(b, da);
            let r = dag.mul(a, db);
            let num = dag.sub(l, r);
            let a2 = dag.mul(a, a);
            let b2 = dag.mul(b, b);
            let den = dag.add(a2, b2);
            dag.div(num, den)
        }
        // The comparisons here are direct (no event): they only pick a branch of an
        // already-switched expression's derivative.
        Func::Min => {
            let c = dag.binary(BinOp::Le, a, b);
            dag.if_(c, da, db)
        }
        Func::Max => {
            let c = dag.binary(BinOp::Ge, a, b);
            dag.if_(c, da, db)
        }
        Func::Hypot => {
            let l = dag.mul(a, da);
            let r = dag.mul(b, db);
            let num = dag.add(l, r);
            dag.div(num, value)
        }
        _ => panic!("one-argument function {f:?} in a Call2 node"),
    }
}
