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

/// A dense memo indexed by node id, for passes over (nearly) a whole DAG. Its pass
/// number lets one table serve many independent passes without clearing it: an entry
/// counts only when it was written in the current pass.
#[derive(Default)]
pub struct DenseMemo {
    values: Vec<u32>,
    stamps: Vec<u32>,
    pass: u32,
}

impl DenseMemo {
    /// A memo with room for `nodes` ids (it grows when asked about more).
    pub fn with_capacity(nodes: usize) -> DenseMemo {
        DenseMemo {
            values: vec![NONE; nodes],
            stamps: vec![0; nodes],
            pass: 0,
        }
    }

    /// Forget every entry (in constant time).
    pub fn next_pass(&mut self) {
        match self.pass.checked_add(1) {
            Some(next) => self.pass = next,
            None => {
                self.values.fill(NONE);
                self.stamps.fill(0);
                self.pass = 0;
            }
        }
    }
}

impl Memo for DenseMemo {
    fn get(&self, id: NodeId) -> Option<NodeId> {
        let i = id.index();
        (self.stamps.get(i) == Some(&self.pass) && self.values[i] != NONE)
            .then(|| NodeId(self.values[i]))
    }
    fn insert(&mut self, id: NodeId, value: NodeId) {
        let i = id.index();
        if self.values.len() <= i {
            let len = (i + 1).max(2 * self.values.len());
            self.values.resize(len, NONE);
            self.stamps.resize(len, 0);
        }
        self.values[i] = value.0;
        self.stamps[i] = self.pass;
    }
}
