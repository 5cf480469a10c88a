//! The hash-consing table of the DAG's compound nodes and constants: open addressing
//! with linear probing over 64-bit slots, each holding 32 bits of the node's hash and
//! its id. A lookup that finds nothing (the usual case while a model is being built)
//! touches one cache line and no node; a general-purpose map would also fetch a
//! separate control byte and a 24-byte entry, and at 10^6 nodes each is a cache miss.
//!
//! A compound node's first slot is not random: it lies in a window placed by its
//! newest child (the largest child id, scaled to the table), offset within the window
//! by the hash. Nodes are made next to the nodes they read, so successive lookups fall
//! in nearby slots, which stay in cache, instead of all over a table of many
//! megabytes. The window is wide (`WINDOW` slots), so that even many nodes sharing one
//! newest child (a value broadcast to a whole model) keep short probe sequences.

use crate::ode::{Node, NodeId};

/// An empty slot (ids are stored plus one).
const EMPTY: u64 = 0;

/// log2 of the width of the window a node's newest child gives it.
const WINDOW_BITS: u32 = 12;

pub struct InternTable {
    slots: Vec<u64>,
    len: usize,
    /// `64 - log2(slots.len())`: the hash's top bits pick the first slot of nodes
    /// without children.
    shift: u32,
    /// Slots per node id, in 1/65536ths: the table is sized for about as many ids.
    scale: u64,
    /// The id count the table was sized for (the scale is kept to it as it grows).
    ids: u64,
}

impl Default for InternTable {
    fn default() -> InternTable {
        InternTable::with_capacity(0, 0)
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
        Node::Held(i) => (pack(11, 0, i), 0),
        Node::Unary(op, a) => (pack(6, op as u64, a.0), 0),
        Node::Binary(op, a, b) => (pack(7, op as u64, a.0), u64::from(b.0)),
        Node::Call1(f, a) => (pack(8, f as u64, a.0), 0),
        Node::Call2(f, a, b) => (pack(9, f as u64, a.0), u64::from(b.0)),
        Node::If(c, a, b) => (pack(10, 0, c.0), pair(a, b)),
    }
}

/// The newest (largest) child of a compound node.
fn newest_child(node: Node) -> Option<u32> {
    match node {
        Node::Unary(_, a) | Node::Call1(_, a) => Some(a.0),
        Node::Binary(_, a, b) | Node::Call2(_, a, b) => Some(a.0.max(b.0)),
        Node::If(c, a, b) => Some(c.0.max(a.0).max(b.0)),
        _ => None,
    }
}

fn hash(w: (u64, u64)) -> u64 {
    let h = (w.0.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ w.1).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h ^ (h >> 31)
}

impl InternTable {
    /// A table with room for `entries` nodes before it grows, in a DAG of about `ids`
    /// nodes (leaves included).
    pub fn with_capacity(entries: usize, ids: usize) -> InternTable {
        let slots = (entries + entries / 3 + 1)
            .next_power_of_two()
            .max(1 << WINDOW_BITS);
        let ids = ids.max(1) as u64;
        InternTable {
            slots: vec![EMPTY; slots],
            len: 0,
            shift: 64 - slots.trailing_zeros(),
            scale: ((slots as u64) << 16) / ids,
            ids,
        }
    }

    /// The first slot to probe for `node` with hash `h`.
    fn first_slot(&self, node: Node, h: u64) -> usize {
        let mask = self.slots.len() - 1;
        match newest_child(node) {
            Some(child) => {
                let base = (u64::from(child) * self.scale) >> 16;
                (base as usize).wrapping_add((h >> (64 - WINDOW_BITS)) as usize) & mask
            }
            None => (h >> self.shift) as usize,
        }
    }

    /// The id of the node in `nodes` equal to `node`, or `None` after recording that
    /// `node` gets id `next` (the caller then pushes it).
    #[inline]
    pub fn find_or_insert(&mut self, nodes: &[Node], node: Node, next: u32) -> Option<NodeId> {
        // Grow at three quarters full: linear probes stay short (and within a few
        // cache lines) up to there.
        if 4 * (self.len + 1) > 3 * self.slots.len() {
            self.grow(nodes);
        }
        let w = words(node);
        let h = hash(w);
        let tag = h & 0xffff_ffff_0000_0000;
        let mask = self.slots.len() - 1;
        let mut i = self.first_slot(node, h);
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
    #[cold]
    #[inline(never)]
    fn grow(&mut self, nodes: &[Node]) {
        let old = std::mem::take(&mut self.slots);
        let len = old.len() * 2;
        self.slots = vec![EMPTY; len];
        self.shift = 64 - len.trailing_zeros();
        self.scale = ((len as u64) << 16) / self.ids;
        let mask = len - 1;
        for slot in old.into_iter().filter(|&s| s != EMPTY) {
            let id = (slot as u32) - 1;
            let node = nodes[id as usize];
            let mut i = self.first_slot(node, hash(words(node)));
            while self.slots[i] != EMPTY {
                i = (i + 1) & mask;
            }
            self.slots[i] = slot;
        }
    }
}
