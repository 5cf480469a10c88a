//! Relations become zero-crossing guards `g = lhs − rhs`; those of time alone that
//! reduce to `t op c` are scheduled time events.

use super::dag::{Dag, FastMap, children};
use super::derive::derive;
use super::rebuild::rebuild;
use crate::ode::{CmpOp, Node, NodeId, Relation};

/// The relation `lhs op rhs` (nodes of the result's DAG), recognized as a time event
/// when `lhs − rhs = a·t + b` with a non-zero constant `a` and `b` reading only
/// params: then it is `t op' (−b/a)`, the operator flipped when `a < 0`.
pub fn relation(dag: &mut Dag, op: CmpOp, lhs: NodeId, rhs: NodeId, origin: String) -> Relation {
    let plain = Relation {
        op,
        lhs,
        rhs,
        time: None,
        origin: origin.clone(),
    };
    if !reads_time_alone(dag, lhs) || !reads_time_alone(dag, rhs) {
        return plain;
    }
    let g = dag.sub(lhs, rhs);
    let mut memo = FastMap::default();
    let mut by_time = |dag: &mut Dag, node: Node| {
        if node == Node::Time {
            dag.one()
        } else {
            dag.zero()
        }
    };
    let slope = derive(dag, g, &mut memo, &mut by_time);
    let Some(a) = dag.constant(slope).filter(|a| *a != 0.0 && a.is_finite()) else {
        return plain;
    };
    let mut at_zero = |dag: &mut Dag, node: Node| (node == Node::Time).then(|| dag.zero());
    let offset = rebuild(None, dag, g, &mut FastMap::default(), &mut at_zero);
    let scale = dag.num(-1.0 / a);
    let instant = dag.mul(scale, offset);
    let op = if a < 0.0 { flipped(op) } else { op };
    let time = dag.intern(Node::Time);
    Relation {
        op,
        lhs: time,
        rhs: instant,
        time: Some(instant),
        origin,
    }
}

/// `a op b` ⇔ `b flipped(op) a`.
fn flipped(op: CmpOp) -> CmpOp {
    match op {
        CmpOp::Lt => CmpOp::Gt,
        CmpOp::Le => CmpOp::Ge,
        CmpOp::Gt => CmpOp::Lt,
        CmpOp::Ge => CmpOp::Le,
        CmpOp::Eq => CmpOp::Eq,
        CmpOp::Ne => CmpOp::Ne,
    }
}

/// True when the node reads nothing but time, params and constants.
fn reads_time_alone(dag: &Dag, root: NodeId) -> bool {
    let mut stack = vec![root];
    let mut seen: FastMap<NodeId, ()> = FastMap::default();
    while let Some(id) = stack.pop() {
        if seen.insert(id, ()).is_some() {
            continue;
        }
        match dag.node(id) {
            Node::State(_) | Node::Var(_) | Node::Mode(_) | Node::Held(_) => return false,
            node => stack.extend(children(node)),
        }
    }
    true
}
