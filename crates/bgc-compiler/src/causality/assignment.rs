//! The result of causality assignment: one causal stroke per bond.

use crate::graph::{BondGraph, BondId, ElementId, bond_side};

/// Which end of a bond a quantity is imposed by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    From,
    To,
}

impl Side {
    /// The other end of the bond.
    pub fn opposite(self) -> Side {
        match self {
            Side::From => Side::To,
            Side::To => Side::From,
        }
    }
}

/// A causal stroke for every bond: `effort_by[b]` is the end that imposes the effort
/// on bond `b` (the causal stroke is drawn at the *other* end, the one that receives
/// the effort); the other end imposes the flow.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Assignment {
    pub effort_by: Vec<Side>,
}

impl Assignment {
    /// True when `element` imposes the effort on `bond` (and so receives the flow).
    /// Panics if the bond does not touch the element (a compiler bug).
    pub fn imposes_effort(&self, graph: &BondGraph, element: ElementId, bond: BondId) -> bool {
        bond_side(graph, element, bond) == self.effort_by[bond.index()]
    }
}
