//! A hash-consing builder for the expression DAG: every node is stored once, numeric
//! constants fold, and the usual algebraic identities simplify as nodes are made.
//!
//! Parameters stay symbolic (`Node::Param`): only `Node::Const` operands fold, so a
//! `--param` override still reaches every expression that reads it.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use super::intern::InternTable;
use crate::ode::{BinOp, Func, Node, NodeId, UnOp};

/// A small multiplicative hasher (FxHash's step) for the maps keyed by ids and names:
/// SipHash would dominate the cost of building large models. `finish` rotates the
/// well-mixed high bits down, because the table picks buckets by the low bits, which a
/// multiplication leaves depending on the low bits of the input alone (ids that agree
/// in their low bits would otherwise share long probe sequences).
#[derive(Default)]
pub struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        self.0.rotate_left(26)
    }
    fn write(&mut self, bytes: &[u8]) {
        // Strings (names) word by word; the tail padded with zeros.
        let mut chunks = bytes.chunks_exact(8);
        for chunk in &mut chunks {
            let mut word = [0u8; 8];
            word.copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut word = [0u8; 8];
            word[..rest.len()].copy_from_slice(rest);
            self.write_u64(u64::from_le_bytes(word));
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

/// No node yet, in the dense tables below.
const NONE: u32 = u32::MAX;

/// The DAG under construction. Children always precede parents.
///
/// Leaves (params, states, variables, modes, time, 0 and 1) are found through dense
/// tables indexed by their number: they are the most frequent nodes asked for, and a
/// table read is much cheaper than hashing. Everything else goes through `index`.
pub struct Dag {
    pub nodes: Vec<Node>,
    index: InternTable,
    params: Vec<u32>,
    states: Vec<u32>,
    vars: Vec<u32>,
    modes: Vec<u32>,
    /// Time, 0.0 and 1.0 (`NONE` until first made).
    time: u32,
    zero: u32,
    one: u32,
}

impl Default for Dag {
    fn default() -> Dag {
        Dag {
            nodes: Vec::new(),
            index: InternTable::default(),
            params: Vec::new(),
            states: Vec::new(),
            vars: Vec::new(),
            modes: Vec::new(),
            time: NONE,
            zero: NONE,
            one: NONE,
        }
    }
}

/// The slot of leaf `i` in a dense table, grown on demand.
fn slot(table: &mut Vec<u32>, i: u32) -> &mut u32 {
    let i = i as usize;
    if table.len() <= i {
        table.resize((i + 1).max(2 * table.len()), NONE);
    }
    &mut table[i]
}

impl Dag {
    /// An empty DAG with room for `nodes` nodes, so that building a big model does
    /// not rehash its index over and over.
    pub fn with_capacity(nodes: usize) -> Dag {
        Dag {
            nodes: Vec::with_capacity(nodes),
            // About half the nodes are leaves, which the table does not hold.
            index: InternTable::with_capacity(nodes / 2, nodes),
            ..Dag::default()
        }
    }

    /// Make room in the dense table of `Var` leaves for variables `0..n`, so that
    /// it is not grown (and copied) by doubling while a large model is lowered.
    pub fn reserve_vars(&mut self, n: usize) {
        if self.vars.len() < n {
            self.vars.resize(n, NONE);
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

    fn push(&mut self, node: Node) -> NodeId {
        // `NONE` itself is never an id: the tables would mistake it for "no node".
        let id = u32::try_from(self.nodes.len())
            .ok()
            .filter(|&i| i != NONE)
            .expect("expression DAG exceeds 2^32 - 1 nodes");
        self.nodes.push(node);
        NodeId(id)
    }

    /// Store a node as given (no simplification), reusing an identical one. Inlined:
    /// a leaf is a table read, cheaper than the call (at 10^4 cells, ~50 instructions
    /// a call of which the lookup is a handful); compound nodes go out of line.
    #[inline]
    pub fn intern(&mut self, node: Node) -> NodeId {
        let (table, i) = match node {
            Node::Param(i) => (&self.params, i),
            Node::State(i) => (&self.states, i),
            Node::Var(i) => (&self.vars, i),
            Node::Mode(i) => (&self.modes, i),
            _ => return self.intern_hashed(node),
        };
        match table.get(i as usize) {
            Some(&id) if id != NONE => NodeId(id),
            _ => self.intern_new_leaf(node),
        }
    }

    /// A leaf met for the first time (once per leaf): record and push it.
    #[inline(never)]
    fn intern_new_leaf(&mut self, node: Node) -> NodeId {
        let id = self.push(node);
        let (table, i) = match node {
            Node::Param(i) => (&mut self.params, i),
            Node::State(i) => (&mut self.states, i),
            Node::Var(i) => (&mut self.vars, i),
            Node::Mode(i) => (&mut self.modes, i),
            _ => unreachable!("only leaves have dense tables"),
        };
        *slot(table, i) = id.0;
        id
    }

    #[inline(never)]
    fn intern_hashed(&mut self, node: Node) -> NodeId {
        let cached = match node {
            Node::Time => Some(&mut self.time),
            // A float pattern matches by `==`: -0.0 is 0.0 here too.
            Node::Const(0.0) => Some(&mut self.zero),
            Node::Const(1.0) => Some(&mut self.one),
            _ => None,
        };
        if let Some(cached) = cached {
            if *cached == NONE {
                *cached = self.nodes.len() as u32;
                return self.push(node);
            }
            return NodeId(*cached);
        }
        let next = self.nodes.len() as u32;
        match self.index.find_or_insert(&self.nodes, node, next) {
            Some(id) => id,
            None => self.push(node),
        }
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

    /// `a op b`, folded and simplified. Inlined for the usual case, operands that
    /// are neither constants nor negations: no identity in [`Dag::simplify`] applies
    /// to those (every rule tests a constant or a negation, but `x - x`), so the node
    /// is interned straight away. This is the hottest constructor (junction sums,
    /// every rebuild and chain-rule step).
    #[inline]
    pub fn binary(&mut self, op: BinOp, a: NodeId, b: NodeId) -> NodeId {
        let operands = (self.node(a), self.node(b));
        let plain = |node: Node| !matches!(node, Node::Const(_) | Node::Unary(UnOp::Neg, _));
        if plain(operands.0) && plain(operands.1) && !(op == BinOp::Sub && a == b) {
            return self.intern(Node::Binary(op, a, b));
        }
        self.binary_folded(op, (a, b), operands)
    }

    /// [`Dag::binary`] where a constant or a negation may fold or simplify.
    #[inline(never)]
    fn binary_folded(
        &mut self,
        op: BinOp,
        (a, b): (NodeId, NodeId),
        operands: (Node, Node),
    ) -> NodeId {
        if let (Node::Const(x), Node::Const(y)) = operands {
            return self.num(fold(op, x, y));
        }
        if let Some(simpler) = self.simplify(op, (a, b), operands) {
            return simpler;
        }
        self.intern(Node::Binary(op, a, b))
    }

    /// The identities applied at construction (`nodes` are the operands' nodes).
    /// Multiplying by zero folds to zero unless the other factor is a non-finite
    /// constant (where 0·∞ is NaN).
    fn simplify(
        &mut self,
        op: BinOp,
        (a, b): (NodeId, NodeId),
        (node_a, node_b): (Node, Node),
    ) -> Option<NodeId> {
        let constant = |node: Node| match node {
            Node::Const(c) => Some(c),
            _ => None,
        };
        let ca = constant(node_a);
        let cb = constant(node_b);
        match op {
            BinOp::Add => {
                if ca == Some(0.0) {
                    return Some(b);
                }
                if cb == Some(0.0) {
                    return Some(a);
                }
                // x + (-y) = x - y; (-x) + y = y - x
                if let Node::Unary(UnOp::Neg, y) = node_b {
                    return Some(self.sub(a, y));
                }
                if let Node::Unary(UnOp::Neg, x) = node_a {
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
                if let Node::Unary(UnOp::Neg, y) = node_b {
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
                match (node_a, node_b) {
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
                if let Node::Unary(UnOp::Neg, x) = node_a {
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

/// Push the children of a node onto `stack`, in order: what `stack.extend(children(
/// node))` does, without the chained iterator (the walks over whole DAGs do this for
/// every node).
#[inline]
pub fn push_children(node: Node, stack: &mut Vec<NodeId>) {
    // Plain pushes: `extend_from_slice` of two ids was a `memcpy` call.
    match node {
        Node::Unary(_, a) | Node::Call1(_, a) => stack.push(a),
        Node::Binary(_, a, b) | Node::Call2(_, a, b) => {
            stack.push(a);
            stack.push(b);
        }
        Node::If(c, a, b) => {
            stack.push(c);
            stack.push(a);
            stack.push(b);
        }
        _ => {}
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
