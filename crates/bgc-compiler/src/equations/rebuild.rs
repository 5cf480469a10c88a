//! Rebuilding an expression node by node through the simplifying constructors, with
//! some leaves replaced: substitution inside one DAG, or translation into another.

use super::dag::Dag;
use super::memo::Memo;
use crate::ode::{Node, NodeId};

/// The replacement of a leaf, or `None` to keep it.
pub type LeafMap<'a> = dyn FnMut(&mut Dag, Node) -> Option<NodeId> + 'a;

/// Rebuild `root` (a node of `src`, or of `dst` itself when `src` is `None`) in `dst`.
/// `memo` maps source nodes to rebuilt ones and may be kept across calls as long as
/// `leaf` keeps giving the same answers.
pub fn rebuild(
    src: Option<&[Node]>,
    dst: &mut Dag,
    root: NodeId,
    memo: &mut impl Memo,
    leaf: &mut LeafMap<'_>,
) -> NodeId {
    operand(src, dst, root, memo, leaf)
}

/// [`rebuild`] of one node: memo hits and leaves handled in place, so that only
/// operator nodes cost a call (most operands are leaves or already rebuilt).
#[inline(always)]
fn operand(
    src: Option<&[Node]>,
    dst: &mut Dag,
    id: NodeId,
    memo: &mut impl Memo,
    leaf: &mut LeafMap<'_>,
) -> NodeId {
    if let Some(done) = memo.get(id) {
        return done;
    }
    let node = match src {
        Some(nodes) => nodes[id.index()],
        None => dst.node(id),
    };
    let rebuilt = match node {
        Node::Unary(..) | Node::Binary(..) | Node::Call1(..) | Node::Call2(..) | Node::If(..) => {
            operator(src, dst, node, memo, leaf)
        }
        leaf_node => match leaf(dst, leaf_node) {
            Some(replacement) => replacement,
            None => dst.intern(leaf_node),
        },
    };
    memo.insert(id, rebuilt);
    rebuilt
}

/// An operator node rebuilt from its rebuilt operands, in order.
#[inline(never)]
fn operator(
    src: Option<&[Node]>,
    dst: &mut Dag,
    node: Node,
    memo: &mut impl Memo,
    leaf: &mut LeafMap<'_>,
) -> NodeId {
    match node {
        Node::Unary(op, a) => {
            let a = operand(src, dst, a, memo, leaf);
            dst.unary(op, a)
        }
        Node::Binary(op, a, b) => {
            let a = operand(src, dst, a, memo, leaf);
            let b = operand(src, dst, b, memo, leaf);
            dst.binary(op, a, b)
        }
        Node::Call1(f, a) => {
            let a = operand(src, dst, a, memo, leaf);
            dst.call1(f, a)
        }
        Node::Call2(f, a, b) => {
            let a = operand(src, dst, a, memo, leaf);
            let b = operand(src, dst, b, memo, leaf);
            dst.call2(f, a, b)
        }
        Node::If(c, a, b) => {
            let c = operand(src, dst, c, memo, leaf);
            let a = operand(src, dst, a, memo, leaf);
            let b = operand(src, dst, b, memo, leaf);
            dst.if_(c, a, b)
        }
        _ => unreachable!("leaves are rebuilt by `operand`"),
    }
}
