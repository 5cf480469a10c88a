//! The graph's shape in compact arrays (element kinds, ports, bond ends), read once
//! from the flat graph: propagation and the phases touch these instead of the
//! `Element`s and `Bond`s, which at 10^5 cells are over 100 MB of names, laws and
//! spans — every visit there is a cache miss, and each phase's scan of the elements
//! a pass over all of it.

use super::assignment::Side;
use crate::graph::{BondGraph, BondId, ElementId, ElementKind};

pub(super) struct Topology {
    pub kinds: Vec<ElementKind>,
    /// Element `i`'s bonds are `ports[port_start[i]..port_start[i + 1]]`, in order.
    port_start: Vec<u32>,
    ports: Vec<BondId>,
    /// Per bond: the elements at its `from` and `to` ends.
    ends: Vec<[ElementId; 2]>,
}

impl Topology {
    pub fn new(graph: &BondGraph) -> Topology {
        let mut kinds = Vec::with_capacity(graph.elements.len());
        let mut port_start = Vec::with_capacity(graph.elements.len() + 1);
        let mut ports = Vec::with_capacity(2 * graph.bonds.len());
        port_start.push(0);
        for element in &graph.elements {
            kinds.push(element.kind);
            ports.extend_from_slice(&element.ports);
            let end = u32::try_from(ports.len()).expect("more than 2^32 ports");
            port_start.push(end);
        }
        let ends = graph
            .bonds
            .iter()
            .map(|bond| [bond.from.element, bond.to.element])
            .collect();
        Topology {
            kinds,
            port_start,
            ports,
            ends,
        }
    }

    pub fn kind(&self, element: ElementId) -> ElementKind {
        self.kinds[element.index()]
    }

    pub fn ports(&self, element: ElementId) -> &[BondId] {
        let i = element.index();
        &self.ports[self.port_start[i] as usize..self.port_start[i + 1] as usize]
    }

    pub fn first_port(&self, element: ElementId) -> Option<BondId> {
        self.ports(element).first().copied()
    }

    /// The elements at the `from` and `to` ends of a bond.
    pub fn ends(&self, bond: BondId) -> [ElementId; 2] {
        self.ends[bond.index()]
    }

    /// [`crate::graph::bond_side`] on the compact arrays: the side of `bond` at which
    /// `element` sits (panics, as it does, if the bond does not touch it).
    pub fn side(&self, element: ElementId, bond: BondId) -> Side {
        let [from, to] = self.ends(bond);
        if from == element {
            Side::From
        } else if to == element {
            Side::To
        } else {
            panic!("bond {bond:?} does not touch element {element:?}")
        }
    }
}
