//! Propagation: assigning a bond, undoing it, and passing causality on through
//! junctions (one strong bond each) and two-ports (TF passes effort through, GY turns
//! it around), with the counters that keep each visit O(1) when nothing changes.

use super::assignment::Side;
use super::conflict::Conflict;
use super::scap::{Cause, How, Scap, effort_side};
use crate::graph::{BondId, ElementId, ElementKind};

impl Scap<'_> {
    /// Assigns an open bond and queues the elements that may pass it on.
    pub(super) fn set(&mut self, bond: BondId, side: Side, cause: Cause) {
        debug_assert!(
            self.effort_by[bond.index()].is_none(),
            "bond {bond:?} assigned twice"
        );
        self.effort_by[bond.index()] = Some(side);
        self.cause[bond.index()] = Some(cause);
        self.trail.push(bond);
        for element in self.ends(bond) {
            if is_junction(self.topo.kind(element)) {
                self.open[element.index()] -= 1;
                if side == self.strong_side(element, bond) {
                    self.strong[element.index()] += 1;
                }
                self.last_set[element.index()] = Some(bond);
            }
            self.queue.push_back(element);
        }
    }

    pub(super) fn unset(&mut self, bond: BondId) {
        let side = self.effort_by[bond.index()]
            .take()
            .expect("undone bond was assigned");
        self.cause[bond.index()] = None;
        for element in self.ends(bond) {
            if is_junction(self.topo.kind(element)) {
                self.open[element.index()] += 1;
                if side == self.strong_side(element, bond) {
                    self.strong[element.index()] -= 1;
                }
            }
        }
    }

    /// The distinct elements at the two ends of a bond.
    fn ends(&self, bond: BondId) -> impl Iterator<Item = ElementId> + use<> {
        let [from, to] = self.topo.ends(bond);
        let to = (to != from).then_some(to);
        std::iter::once(from).chain(to)
    }

    /// The `effort_by` value that makes `bond` fix the shared variable of `junction`:
    /// on a 0-junction the far end imposes the effort, on a 1-junction the far end
    /// imposes the flow (so the junction imposes the effort).
    fn strong_side(&self, junction: ElementId, bond: BondId) -> Side {
        let own = self.topo.side(junction, bond);
        match self.topo.kind(junction) {
            ElementKind::Zero => own.opposite(),
            _ => own,
        }
    }

    pub(super) fn propagate(&mut self) {
        while let Some(element) = self.queue.pop_front() {
            match self.topo.kind(element) {
                ElementKind::Zero | ElementKind::One => self.visit_junction(element),
                ElementKind::TF | ElementKind::MTF => self.visit_two_port(element, true),
                ElementKind::GY | ElementKind::MGY => self.visit_two_port(element, false),
                _ => {}
            }
        }
    }

    fn visit_junction(&mut self, junction: ElementId) {
        let (open, strong) = (self.open[junction.index()], self.strong[junction.index()]);
        let ports = self.topo.ports(junction);
        if strong >= 2 && !self.in_conflict[junction.index()] {
            let bonds: Vec<BondId> = ports
                .iter()
                .copied()
                .filter(|&b| self.is_strong(junction, b))
                .collect();
            let last = self.last_set[junction.index()].filter(|&b| self.is_strong(junction, b));
            let primary = last
                .or(bonds.last().copied())
                .expect("a strong bond exists");
            self.in_conflict[junction.index()] = true;
            self.conflicts.push(Conflict::Overdetermined {
                junction,
                bonds,
                primary,
            });
        }
        if strong >= 1 && open > 0 {
            let from = ports.iter().copied().find(|&b| self.is_strong(junction, b));
            let cause = Cause {
                by: junction,
                how: How::Junction,
                from,
            };
            for &bond in ports {
                if self.effort_by[bond.index()].is_none() {
                    let side = self.strong_side(junction, bond).opposite();
                    self.set(bond, side, cause);
                }
            }
        } else if strong == 0 && open == 1 {
            let bond = ports
                .iter()
                .copied()
                .find(|b| self.effort_by[b.index()].is_none());
            let bond = bond.expect("the open counter matches the ports");
            let from = self.last_set[junction.index()];
            let side = self.strong_side(junction, bond);
            self.set(
                bond,
                side,
                Cause {
                    by: junction,
                    how: How::Junction,
                    from,
                },
            );
        } else if strong == 0 && open == 0 && !self.in_conflict[junction.index()] {
            self.in_conflict[junction.index()] = true;
            self.conflicts.push(Conflict::Underdetermined { junction });
        }
    }

    fn is_strong(&self, junction: ElementId, bond: BondId) -> bool {
        self.effort_by[bond.index()] == Some(self.strong_side(junction, bond))
    }

    /// A TF passes effort through (it imposes effort on exactly one port); a GY
    /// imposes effort on both ports or on neither.
    fn visit_two_port(&mut self, element: ElementId, is_transformer: bool) {
        let &[port1, port2] = self.topo.ports(element) else {
            return;
        };
        let imposes = |scap: &Self, bond: BondId| {
            scap.effort_by[bond.index()].map(|side| side == scap.topo.side(element, bond))
        };
        // For a TF the two ports impose effort oppositely, for a GY alike.
        let partner = |imposes_effort: bool| imposes_effort != is_transformer;
        match (imposes(self, port1), imposes(self, port2)) {
            (Some(a), Some(b)) => {
                if b != partner(a) && !self.in_conflict[element.index()] {
                    self.in_conflict[element.index()] = true;
                    self.conflicts.push(Conflict::TwoPort {
                        element,
                        ports: [port1, port2],
                    });
                }
            }
            (Some(known), None) => self.pass_through(element, port1, port2, partner(known)),
            (None, Some(known)) => self.pass_through(element, port2, port1, partner(known)),
            (None, None) => {}
        }
    }

    fn pass_through(&mut self, element: ElementId, from: BondId, to: BondId, imposes_effort: bool) {
        let side = effort_side(self.topo, element, to, imposes_effort);
        self.set(
            to,
            side,
            Cause {
                by: element,
                how: How::TwoPort,
                from: Some(from),
            },
        );
    }
}

fn is_junction(kind: ElementKind) -> bool {
    matches!(kind, ElementKind::Zero | ElementKind::One)
}
