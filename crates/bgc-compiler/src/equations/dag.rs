//! A hash-consing builder for the expression DAG: every node is stored once, numeric
//! constants fold, and the usual algebraic identities simplify as nodes are made.
//!
//! Parameters stay symbolic (`Node::Param`): only `Node::Const` operands fold, so a
//! `--param` override still reaches every expression that reads it.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::ode::{BinOp, Func, Node, NodeId, UnOp};

/// The hashable identity of a node (constants by their bit pattern).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Const(u64),
    Time,
    Param(u32),
    State(u32),
    Var(u32),
    Mode(u32),
    Unary(UnOp, u32),
    Binary(BinOp, u32, u32),
    Call1(Func, u32),
    Call2(Func, u32, u32),
    If(u32, u32, u32),
}

fn key(node: Node) -> Key {
    match node {
        // -0.0 and 0.0 share one node: no law distinguishes them.
        Node::Const(c) => Key::Const(if c == 0.0 { 0 } else { c.to_bits() }),
        Node::Time => Key::Time,
        Node::Param(i) => Key::Param(i),
        Node::State(i) => Key::State(i),
        Node::Var(i) => Key::Var(i),
        Node::Mode(i) => Key::Mode(i),
        Node::Unary(op, a) => Key::Unary(op, a.0),
        Node::Binary(op, a, b) => Key::Binary(op, a.0, b.0),
        Node::Call1(f, a) => Key::Call1(f, a.0),
        Node::Call2(f, a, b) => Key::Call2(f, a.0, b.0),
        Node::If(c, a, b) => Key::If(c.0, a.0, b.0),
    }
}

/// A small multiplicative hasher: node keys are a few integers, and SipHash would
/// dominate the cost of building large models.
#[derive(Default)]
pub struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.write_u64(u64::from(i));
    }
    fn write_u32(&mut self, i: u32) {
        self.write_u64(u64::from(i));
    }
    fn write_isize(&mut self, i: isize) {
        self.write_u64(i as u64);
    }
    fn write_usize(&mut self, i: usize) {
        self.write_u64(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

pub type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;

/// The DAG under construction. Children always precede parents.
#[derive(Default)]
pub struct Dag {
    pub nodes: Vec<Node>,
    index: FastMap<Key, NodeId>,
}

impl Dag {
    /// An empty DAG with room for `nodes` nodes, so that building a big model does
    /// not rehash its index over and over.
    pub fn with_capacity(nodes: usize) -> Dag {
        Dag {
            nodes: Vec::with_capacity(nodes),
            index: FastMap::with_capacity_and_hasher(nodes, Default::default()),
        }
    }

    pub fn node(&self, id: NodeId) -> Node {
        self.nodes[id.index()]
    }

    /// The constant value of a node, if it is one.
    pub fn constant(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c),
            _ => None,
        }
    }

    pub fn is_const(&self, id: NodeId, value: f64) -> bool {
        self.constant(id) == Some(value)
    }

    /// Store a node as given (no simplification), reusing an identical one.
    pub fn intern(&mut self, node: Node) -> NodeId {
        let k = key(node);
        if let Some(&id) = self.index.get(&k) {
            return id;
        }
        let id =
            NodeId(u32::try_from(self.nodes.len()).expect("expression DAG exceeds 2^32 nodes"));
        self.nodes.push(node);
        self.index.insert(k, id);
        id
    }

    pub fn num(&mut self, value: f64) -> NodeId {
        self.intern(Node::Const(value))
    }

    pub fn zero(&mut self) -> NodeId {
        self.num(0.0)
    }

    pub fn one(&mut self) -> NodeId {
        self.num(1.0)
    }

    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Add, a, b)
    }

    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Sub, a, b)
    }

    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Mul, a, b)
    }

    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Div, a, b)
    }

    pub fn pow(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.binary(BinOp::Pow, a, b)
    }

    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.unary(UnOp::Neg, a)
    }

    pub fn call1(&mut self, f: Func, a: NodeId) -> NodeId {
        if let Some(x) = self.constant(a) {
            return self.num(f.eval(&[x]));
        }
        // abs(abs x) = abs x; sign(sign x) = sign x.
        if let Node::Call1(g, _) = self.node(a)
            && g == f
            && matches!(f, Func::Abs | Func::Sign)
        {
            return a;
        }
        self.intern(Node::Call1(f, a))
    }

    pub fn call2(&mut self, f: Func, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.num(f.eval(&[x, y]));
        }
        self.intern(Node::Call2(f, a, b))
    }

    pub fn if_(&mut self, c: NodeId, a: NodeId, b: NodeId) -> NodeId {
        if let Some(x) = self.constant(c) {
            return if x != 0.0 { a } else { b };
        }
        if a == b {
            return a;
        }
        self.intern(Node::If(c, a, b))
    }

    pub fn unary(&mut self, op: UnOp, a: NodeId) -> NodeId {
        if let Some(x) = self.constant(a) {
            return self.num(match op {
                UnOp::Neg => -x,
                UnOp::Not => f64::from(x == 0.0),
            });
        }
        match (op, self.node(a)) {
            // --x = x
            (UnOp::Neg, Node::Unary(UnOp::Neg, inner)) => inner,
            // -(x - y) = y - x
            (UnOp::Neg, Node::Binary(BinOp::Sub, x, y)) => self.sub(y, x),
            _ => self.intern(Node::Unary(op, a)),
        }
    }

    pub fn binary(&mut self, op: BinOp, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            return self.num(fold(op, x, y));
        }
        if let Some(simpler) = self.simplify(op, a, b) {
            return simpler;
        }
        self.intern(Node::Binary(op, a, b))
    }

    /// The identities applied at construction. Multiplying by zero folds to zero
    /// unless the other factor is a non-finite constant (where 0·∞ is NaN).
    fn simplify(&mut self, op: BinOp, a: NodeId, b: NodeId) -> Option<NodeId> {
        let ca = self.constant(a);
        let cb = self.constant(b);
        match op {
            BinOp::Add => {
                if ca == Some(0.0) {
                    return Some(b);
                }
                if cb == Some(0.0) {
                    return Some(a);
                }
                // x + (-y) = x - y; (-x) + y = y - x
                if let Node::Unary(UnOp::Neg, y) = self.node(b) {
                    return Some(self.sub(a, y));
                }
                if let Node::Unary(UnOp::Neg, x) = self.node(a) {
                    return Some(self.sub(b, x));
                }
                None
            }
            BinOp::Sub => {
                if a == b {
                    return Some(self.zero());
                }
                if cb == Some(0.0) {
                    return Some(a);
                }
                if ca == Some(0.0) {
                    return Some(self.neg(b));
                }
                // x - (-y) = x + y
                if let Node::Unary(UnOp::Neg, y) = self.node(b) {
                    return Some(self.add(a, y));
                }
                None
            }
            BinOp::Mul => {
                if ca == Some(0.0) || cb == Some(0.0) {
                    return Some(self.zero());
                }
                if ca == Some(1.0) {
                    return Some(b);
                }
                if cb == Some(1.0) {
                    return Some(a);
                }
                if ca == Some(-1.0) {
                    return Some(self.neg(b));
                }
                if cb == Some(-1.0) {
                    return Some(self.neg(a));
                }
                // (-x)·(-y) = x·y; (-x)·y = -(x·y)
                match (self.node(a), self.node(b)) {
                    (Node::Unary(UnOp::Neg, x), Node::Unary(UnOp::Neg, y)) => Some(self.mul(x, y)),
                    (Node::Unary(UnOp::Neg, x), _) => {
                        let m = self.mul(x, b);
                        Some(self.neg(m))
                    }
                    (_, Node::Unary(UnOp::Neg, y)) => {
                        let m = self.mul(a, y);
                        Some(self.neg(m))
                    }
                    // Constants gather on the left so that c1·(c2·x) folds.
                    (_, Node::Const(_)) => Some(self.mul(b, a)),
                    (Node::Const(c1), Node::Binary(BinOp::Mul, x, y)) => {
                        let c2 = self.constant(x)?;
                        let c = self.num(c1 * c2);
                        Some(self.mul(c, y))
                    }
                    _ => None,
                }
            }
            BinOp::Div => {
                if cb == Some(1.0) {
                    return Some(a);
                }
                if cb == Some(-1.0) {
                    return Some(self.neg(a));
                }
                if ca == Some(0.0) && cb.is_none_or(|y| y != 0.0) {
                    return Some(self.zero());
                }
                if let Node::Unary(UnOp::Neg, x) = self.node(a) {
                    let d = self.div(x, b);
                    return Some(self.neg(d));
                }
                None
            }
            BinOp::Pow => {
                if cb == Some(1.0) {
                    return Some(a);
                }
                if cb == Some(0.0) {
                    return Some(self.one());
                }
                None
            }
            BinOp::And => {
                if ca == Some(0.0) || cb == Some(0.0) {
                    return Some(self.zero());
                }
                None
            }
            BinOp::Or => {
                if ca.is_some_and(|x| x != 0.0) || cb.is_some_and(|y| y != 0.0) {
                    return Some(self.one());
                }
                None
            }
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne => None,
        }
    }
}

/// Numeric value of a binary operator (comparisons and logic give 1.0 or 0.0).
pub fn fold(op: BinOp, x: f64, y: f64) -> f64 {
    match op {
        BinOp::Add => x + y,
        BinOp::Sub => x - y,
        BinOp::Mul => x * y,
        BinOp::Div => x / y,
        BinOp::Pow => x.powf(y),
        BinOp::Lt => f64::from(x < y),
        BinOp::Le => f64::from(x <= y),
        BinOp::Gt => f64::from(x > y),
        BinOp::Ge => f64::from(x >= y),
        BinOp::Eq => f64::from(x == y),
        BinOp::Ne => f64::from(x != y),
        BinOp::And => f64::from(x != 0.0 && y != 0.0),
        BinOp::Or => f64::from(x != 0.0 || y != 0.0),
    }
}

/// The children of a node, in order.
pub fn children(node: Node) -> impl Iterator<Item = NodeId> {
    let (a, b, c) = match node {
        Node::Unary(_, a) | Node::Call1(_, a) => (Some(a), None, None),
        Node::Binary(_, a, b) | Node::Call2(_, a, b) => (Some(a), Some(b), None),
        Node::If(c, a, b) => (Some(c), Some(a), Some(b)),
        _ => (None, None, None),
    };
    a.into_iter().chain(b).chain(c)
}
