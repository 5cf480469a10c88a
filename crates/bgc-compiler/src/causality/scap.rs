//! The sequential causality assignment procedure (SCAP): fixed causalities, then
//! storage elements preferring integral causality, then resistors, then whatever is
//! left, propagating through junctions, TF and GY after each choice.
//!
//! Propagation is a worklist over junctions and two-ports. Each junction keeps two
//! counters (bonds still open, bonds fixing its shared variable), so visiting it costs
//! O(1) unless it has something to pass on, and each bond is assigned once per attempt:
//! the whole procedure is linear in the size of the graph. Every assignment records its
//! cause (who forced it, and from which bond), which is the predecessor array the
//! conflict diagnostics walk back along.

use std::collections::VecDeque;

use super::assignment::Side;
use super::conflict::Conflict;
use super::laws::{ResistorLaws, resistor_laws};
use super::topology::Topology;
use crate::graph::{BondGraph, BondId, ElementId, ElementKind};

/// Why a bond got its causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum How {
    /// A source or detector whose causality is fixed.
    Fixed,
    /// A storage element's preferred (integral) causality.
    Storage,
    /// A resistor's chosen causality.
    Resistor,
    /// Chosen arbitrarily on a bond between junctions and two-ports.
    Arbitrary,
    /// Passed on by a junction.
    Junction,
    /// Passed through a TF or GY.
    TwoPort,
}

/// The provenance of one bond's causality: `by` forced it, because of bond `from`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Cause {
    pub by: ElementId,
    pub how: How,
    pub from: Option<BondId>,
}

/// The working state of one run of the procedure.
pub(super) struct Scap<'g> {
    pub(super) graph: &'g BondGraph,
    pub(super) topo: &'g Topology,
    pub(super) effort_by: Vec<Option<Side>>,
    pub(super) cause: Vec<Option<Cause>>,
    /// Per junction: its bonds still without causality.
    pub(super) open: Vec<u32>,
    /// Per junction: its bonds that fix its shared variable (the "strong" bonds).
    pub(super) strong: Vec<u32>,
    /// Per junction: the bond assigned most recently, the cause of what it passes on.
    pub(super) last_set: Vec<Option<BondId>>,
    /// Per element: already part of a recorded conflict (so it is reported once).
    pub(super) in_conflict: Vec<bool>,
    pub(super) queue: VecDeque<ElementId>,
    /// Every assignment in order, so a failed attempt can be undone.
    pub(super) trail: Vec<BondId>,
    pub(super) conflicts: Vec<Conflict>,
    /// Bonds whose causality was chosen rather than forced (phases 3 and 4).
    pub(super) arbitrary: Vec<BondId>,
    /// Every R and MR with its law forms, in declaration order (read once, in phase 3,
    /// and again by the report).
    pub(super) resistors: Vec<(ElementId, ResistorLaws)>,
}

impl<'g> Scap<'g> {
    pub fn new(graph: &'g BondGraph, topo: &'g Topology) -> Scap<'g> {
        let n_elements = graph.elements.len();
        let mut open = vec![0; n_elements];
        for b in 0..graph.bonds.len() {
            let [from, to] = topo.ends(BondId(b as u32));
            open[from.index()] += 1;
            if to != from {
                open[to.index()] += 1;
            }
        }
        Scap {
            graph,
            topo,
            effort_by: vec![None; graph.bonds.len()],
            cause: vec![None; graph.bonds.len()],
            open,
            strong: vec![0; n_elements],
            last_set: vec![None; n_elements],
            in_conflict: vec![false; n_elements],
            queue: VecDeque::new(),
            trail: Vec::with_capacity(graph.bonds.len()),
            conflicts: Vec::new(),
            arbitrary: Vec::new(),
            resistors: Vec::new(),
        }
    }

    /// Runs the four phases in order.
    pub fn run(&mut self) {
        self.fix_sources();
        self.choose_storage();
        self.choose_resistors();
        self.choose_remaining();
    }

    /// Phase 1: sources and detectors. All are set before any propagation, so two
    /// sources meeting at a junction show up as a conflict *of that junction*.
    fn fix_sources(&mut self) {
        for index in 0..self.topo.kinds.len() {
            let id = ElementId(index as u32);
            let Some(imposes_effort) = fixed_causality(self.topo.kinds[index]) else {
                continue;
            };
            let Some(bond) = self.topo.first_port(id) else {
                continue;
            };
            let side = effort_side(self.topo, id, bond, imposes_effort);
            match self.effort_by[bond.index()] {
                None => self.set(
                    bond,
                    side,
                    Cause {
                        by: id,
                        how: How::Fixed,
                        from: None,
                    },
                ),
                Some(existing) if existing != side => {
                    let first = self.cause[bond.index()].map_or(id, |cause| cause.by);
                    self.conflicts.push(Conflict::DoublyFixed {
                        bond,
                        first,
                        second: id,
                    });
                }
                Some(_) => {}
            }
        }
        self.propagate();
    }

    /// Phase 2: I receives effort, C receives flow, in declaration order; one that
    /// propagation has already decided keeps what it got (derivative causality).
    fn choose_storage(&mut self) {
        for index in 0..self.topo.kinds.len() {
            let id = ElementId(index as u32);
            let imposes_effort = match self.topo.kinds[index] {
                ElementKind::I => false,
                ElementKind::C => true,
                _ => continue,
            };
            let Some(bond) = self.topo.first_port(id) else {
                continue;
            };
            if self.effort_by[bond.index()].is_none() {
                let side = effort_side(self.topo, id, bond, imposes_effort);
                self.attempt(
                    bond,
                    side,
                    Cause {
                        by: id,
                        how: How::Storage,
                        from: None,
                    },
                );
            }
        }
    }

    /// Phase 3: resistors still open. Those with a single nonlinear law form go first,
    /// in the causality of that form; then the rest (either causality is fine).
    fn choose_resistors(&mut self) {
        let graph = self.graph;
        // Only the resistors' own records are read (for their laws).
        let resistors: Vec<(ElementId, ResistorLaws)> = (self.topo.kinds.iter())
            .enumerate()
            .filter(|&(_, &kind)| matches!(kind, ElementKind::R | ElementKind::MR))
            .map(|(index, _)| {
                (
                    ElementId(index as u32),
                    resistor_laws(&graph.elements[index]),
                )
            })
            .collect();
        let preferred = resistors.iter().filter(|(_, laws)| laws.is_preferred());
        let free = resistors.iter().filter(|(_, laws)| !laws.is_preferred());
        for &(id, laws) in preferred.chain(free) {
            let Some(bond) = self.topo.first_port(id) else {
                continue;
            };
            if self.effort_by[bond.index()].is_none() {
                let side = effort_side(self.topo, id, bond, laws.prefers_imposing_effort());
                self.arbitrary.push(bond);
                self.attempt(
                    bond,
                    side,
                    Cause {
                        by: id,
                        how: How::Resistor,
                        from: None,
                    },
                );
            }
        }
        self.resistors = resistors;
    }

    /// Phase 4: bonds between junctions and two-ports that nothing decided (a
    /// zero-order causal loop): the lowest open bond gets effort imposed by its `from`
    /// end. The cursor only moves forward, so this phase is linear too.
    fn choose_remaining(&mut self) {
        for index in 0..self.graph.bonds.len() {
            if self.effort_by[index].is_none() {
                let bond = BondId(index as u32);
                let [by, _] = self.topo.ends(bond);
                self.arbitrary.push(bond);
                self.attempt(
                    bond,
                    Side::From,
                    Cause {
                        by,
                        how: How::Arbitrary,
                        from: None,
                    },
                );
            }
        }
    }

    /// Tries a choice; if its propagation runs into a conflict, undoes it and tries the
    /// opposite. If both fail, the preferred choice stays, with its conflicts.
    fn attempt(&mut self, bond: BondId, side: Side, cause: Cause) {
        let mark = (self.trail.len(), self.conflicts.len());
        for try_side in [side, side.opposite()] {
            self.set(bond, try_side, cause);
            self.propagate();
            if self.conflicts.len() == mark.1 {
                return;
            }
            self.undo_to(mark);
        }
        self.set(bond, side, cause);
        self.propagate();
    }

    fn undo_to(&mut self, (trail_len, conflicts_len): (usize, usize)) {
        while self.trail.len() > trail_len {
            let bond = self.trail.pop().expect("trail is longer than the mark");
            self.unset(bond);
        }
        for conflict in self.conflicts.drain(conflicts_len..) {
            self.in_conflict[conflict.element().index()] = false;
        }
        self.queue.clear();
    }
}

/// `Some(true)` for elements that always impose effort (Se, MSe, and Df, whose effort
/// is zero), `Some(false)` for those that always impose flow (Sf, MSf, and De, whose
/// flow is zero), `None` for the rest.
pub(super) fn fixed_causality(kind: ElementKind) -> Option<bool> {
    match kind {
        ElementKind::Se | ElementKind::MSe | ElementKind::Df => Some(true),
        ElementKind::Sf | ElementKind::MSf | ElementKind::De => Some(false),
        _ => None,
    }
}

/// The `effort_by` value for `bond` when `element` does (or does not) impose its effort.
pub(super) fn effort_side(
    topo: &Topology,
    element: ElementId,
    bond: BondId,
    imposes_effort: bool,
) -> Side {
    let own = topo.side(element, bond);
    if imposes_effort { own } else { own.opposite() }
}
