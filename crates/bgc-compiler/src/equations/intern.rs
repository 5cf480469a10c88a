//! The hash-consing table of the DAG's compound nodes and constants: open addressing
//! with linear probing over 64-bit slots, each holding 32 bits of the node's hash and
//! its id. A lookup that finds nothing (the usual case while a model is being built)
//! touches one cache line and no node; a general-purpose map would also fetch a
//! separate control byte and a 24-byte entry, and at 10^6 nodes each is a cache miss.

use crate::ode::{Node, NodeId};

/// An empty slot (ids are stored plus one).
const EMPTY: u64 = 0;

pub struct InternTable {
    slots: Vec<u64>,
    len: usize,
    /// `64 - log2(slots.len())`: the hash's top bits pick the first slot.
    shift: u32,
}

impl Default for InternTable {
    fn default() -> InternTable {
        InternTable::with_capacity(0)
    }
}

/// A node as two words: equal words exactly when the nodes are the same node for
/// hash-consing (constants by bit pattern, with -0.0 taken as 0.0).
fn words(node: Node) -> (u64, u64) {
    let pack = |tag: u64, op: u64, a: u32| tag | (op << 8) | (u64::from(a) << 32);
    let pair = |a: NodeId, b: NodeId| u64::from(a.0) | (u64::from(b.0) << 32);
    match node {
        // -0.0 and 0.0 share one node: no law distinguishes them.
        Node::Const(c) => (0, if c == 0.0 { 0 } else { c.to_bits() }),
        Node::Time => (1, 0),
        Node::Param(i) => (pack(2, 0, i), 0),
        Node::State(i) => (pack(3, 0, i), 0),
        Node::Var(i) => (pack(4, 0, i), 0),
        Node::Mode(i) => (pack(5, 0, i), 0),
        Node::Unary(op, a) => (pack(6, op as u64, a.0), 0),
        Node::Binary(op, a, b) => (pack(7, op as u64, a.0), u64::from(b.0)),
        Node::Call1(f, a) => (pack(8, f as u64, a.0), 0),
        Node::Call2(f, a, b) => (pack(9, f as u64, a.0), u64::from(b.0)),
        Node::If(c, a, b) => (pack(10, 0, c.0), pair(a, b)),
    }
}

fn hash(w: (u64, u64)) -> u64 {
    let h = (w.0.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ w.1).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h ^ (h >> 31)
}

impl InternTable {
    /// A table with room for `nodes` entries before it grows.
    pub fn with_capacity(nodes: usize) -> InternTable {
        let slots = (2 * nodes).next_power_of_two().max(16);
        InternTable {
            slots: vec![EMPTY; slots],
            len: 0,
            shift: 64 - slots.trailing_zeros(),
        }
    }

    /// The id of the node in `nodes` equal to `node`, or `None` after recording that
    /// `node` gets id `next` (the caller then pushes it).
    pub fn find_or_insert(&mut self, nodes: &[Node], node: Node, next: u32) -> Option<NodeId> {
        if 2 * (self.len + 1) > self.slots.len() {
            self.grow(nodes);
        }
        let w = words(node);
        let h = hash(w);
        let tag = h & 0xffff_ffff_0000_0000;
        let mask = self.slots.len() - 1;
        let mut i = (h >> self.shift) as usize;
        loop {
            let slot = self.slots[i];
            if slot == EMPTY {
                self.slots[i] = tag | (u64::from(next) + 1);
                self.len += 1;
                return None;
            }
            if slot & 0xffff_ffff_0000_0000 == tag {
                let id = (slot as u32) - 1;
                if words(nodes[id as usize]) == w {
                    return Some(NodeId(id));
                }
            }
            i = (i + 1) & mask;
        }
    }

    /// Double the slots and re-place every entry (hashes recomputed from the nodes).
    fn grow(&mut self, nodes: &[Node]) {
        let old = std::mem::take(&mut self.slots);
        let len = old.len() * 2;
        self.slots = vec![EMPTY; len];
        self.shift = 64 - len.trailing_zeros();
        let mask = len - 1;
        for slot in old.into_iter().filter(|&s| s != EMPTY) {
            let id = (slot as u32) - 1;
            let mut i = (hash(words(nodes[id as usize])) >> self.shift) as usize;
            while self.slots[i] != EMPTY {
                i = (i + 1) & mask;
            }
            self.slots[i] = slot;
        }
    }
}
