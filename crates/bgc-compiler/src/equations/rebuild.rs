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
    if let Some(done) = memo.get(root) {
        return done;
    }
    let node = match src {
        Some(nodes) => nodes[root.index()],
        None => dst.node(root),
    };
    let id = match node {
        Node::Unary(op, a) => {
            let a = rebuild(src, dst, a, memo, leaf);
            dst.unary(op, a)
        }
        Node::Binary(op, a, b) => {
            let a = rebuild(src, dst, a, memo, leaf);
            let b = rebuild(src, dst, b, memo, leaf);
            dst.binary(op, a, b)
        }
        Node::Call1(f, a) => {
            let a = rebuild(src, dst, a, memo, leaf);
            dst.call1(f, a)
        }
        Node::Call2(f, a, b) => {
            let a = rebuild(src, dst, a, memo, leaf);
            let b = rebuild(src, dst, b, memo, leaf);
            dst.call2(f, a, b)
        }
        Node::If(c, a, b) => {
            let c = rebuild(src, dst, c, memo, leaf);
            let a = rebuild(src, dst, a, memo, leaf);
            let b = rebuild(src, dst, b, memo, leaf);
            dst.if_(c, a, b)
        }
        leaf_node => match leaf(dst, leaf_node) {
            Some(replacement) => replacement,
            None => dst.intern(leaf_node),
        },
    };
    memo.insert(root, id);
    id
}
