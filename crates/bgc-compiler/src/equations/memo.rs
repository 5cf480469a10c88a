//! Memo tables for the node-by-node passes (rebuild, differentiation): a hash map
//! where few nodes are visited, a dense table where a pass visits a whole DAG.

use super::dag::FastMap;
use crate::ode::NodeId;

/// What a pass remembers: the result it computed for a node.
pub trait Memo {
    fn get(&self, id: NodeId) -> Option<NodeId>;
    fn insert(&mut self, id: NodeId, value: NodeId);
}

impl Memo for FastMap<NodeId, NodeId> {
    fn get(&self, id: NodeId) -> Option<NodeId> {
        FastMap::get(self, &id).copied()
    }
    fn insert(&mut self, id: NodeId, value: NodeId) {
        FastMap::insert(self, id, value);
    }
}

const NONE: u32 = u32::MAX;

/// A dense memo for one pass over a DAG (`assemble`'s translation): just the values,
/// 4 bytes a node where [`DenseMemo`] needs 8 (at 10^5 cells the first DAG has
/// 2.2·10^6 nodes, and every page of the table is written once to initialise it).
pub struct OnePassMemo {
    values: Vec<u32>,
}

impl OnePassMemo {
    /// A memo for the node ids `0..nodes` (it grows when asked about more).
    pub fn with_capacity(nodes: usize) -> OnePassMemo {
        OnePassMemo {
            values: vec![NONE; nodes],
        }
    }
}

impl Memo for OnePassMemo {
    #[inline]
    fn get(&self, id: NodeId) -> Option<NodeId> {
        match self.values.get(id.index()) {
            Some(&value) if value != NONE => Some(NodeId(value)),
            _ => None,
        }
    }
    #[inline]
    fn insert(&mut self, id: NodeId, value: NodeId) {
        let i = id.index();
        if self.values.len() <= i {
            let len = (i + 1).max(2 * self.values.len());
            self.values.resize(len, NONE);
        }
        self.values[i] = value.0;
    }
}

/// A dense memo indexed by node id, for passes over (nearly) a whole DAG. Its pass
/// number lets one table serve many independent passes without clearing it: an entry
/// counts only when it was written in the current pass. Each entry keeps its pass
/// stamp beside its value, so a lookup touches one cache line, not two.
#[derive(Default)]
pub struct DenseMemo {
    /// Per node id: (the pass that wrote it, the value).
    entries: Vec<(u32, u32)>,
    pass: u32,
}

impl DenseMemo {
    /// A memo with room for `nodes` ids (it grows when asked about more).
    pub fn with_capacity(nodes: usize) -> DenseMemo {
        DenseMemo {
            entries: vec![(0, NONE); nodes],
            pass: 0,
        }
    }

    /// Forget every entry (in constant time).
    pub fn next_pass(&mut self) {
        match self.pass.checked_add(1) {
            Some(next) => self.pass = next,
            None => {
                self.entries.fill((0, NONE));
                self.pass = 0;
            }
        }
    }
}

impl Memo for DenseMemo {
    fn get(&self, id: NodeId) -> Option<NodeId> {
        match self.entries.get(id.index()) {
            Some(&(stamp, value)) if stamp == self.pass && value != NONE => Some(NodeId(value)),
            _ => None,
        }
    }
    fn insert(&mut self, id: NodeId, value: NodeId) {
        let i = id.index();
        if self.entries.len() <= i {
            let len = (i + 1).max(2 * self.entries.len());
            self.entries.resize(len, (0, NONE));
        }
        self.entries[i] = (self.pass, value.0);
    }
}
