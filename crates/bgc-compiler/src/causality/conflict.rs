//! Causal conflicts, and the diagnostics that explain them by walking each bond's
//! provenance back to the element whose causality started the chain.

use bgc_parser::Diagnostic;

use super::codes;
use super::scap::{Cause, How, fixed_causality};
use crate::graph::{BondGraph, BondId, Element, ElementId, ElementKind};

/// One place where the causality cannot be made consistent.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Conflict {
    /// Several bonds (`bonds`, in port order) fix the junction's shared variable;
    /// `primary` is the one that arrived last.
    Overdetermined {
        junction: ElementId,
        bonds: Vec<BondId>,
        primary: BondId,
    },
    /// No bond fixes the junction's shared variable.
    Underdetermined { junction: ElementId },
    /// A TF/GY whose two ports carry causalities it cannot relate.
    TwoPort {
        element: ElementId,
        ports: [BondId; 2],
    },
    /// Both ends of `bond` have fixed causalities that clash.
    DoublyFixed {
        bond: BondId,
        first: ElementId,
        second: ElementId,
    },
}

impl Conflict {
    /// The element the conflict is reported at (each is reported once).
    pub fn element(&self) -> ElementId {
        match *self {
            Conflict::Overdetermined { junction, .. } | Conflict::Underdetermined { junction } => {
                junction
            }
            Conflict::TwoPort { element, .. } => element,
            Conflict::DoublyFixed { second, .. } => second,
        }
    }

    /// The bonds at which the conflict happens (drawn in red by the dot view).
    pub fn bonds(&self, graph: &BondGraph) -> Vec<BondId> {
        match self {
            Conflict::Overdetermined { bonds, .. } => bonds.clone(),
            Conflict::Underdetermined { junction } => {
                graph.elements[junction.index()].ports.to_vec()
            }
            Conflict::TwoPort { ports, .. } => ports.to_vec(),
            Conflict::DoublyFixed { bond, .. } => vec![*bond],
        }
    }
}

/// Builds the diagnostic for one conflict from the final provenance of every bond.
pub(super) fn diagnose(
    graph: &BondGraph,
    causes: &[Option<Cause>],
    conflict: &Conflict,
) -> Diagnostic {
    let explain = Explainer { graph, causes };
    let diag = match conflict {
        Conflict::Overdetermined {
            junction,
            bonds,
            primary,
        } => explain.overdetermined(*junction, bonds, *primary),
        Conflict::Underdetermined { junction } => explain.underdetermined(*junction),
        Conflict::TwoPort { element, ports } => explain.two_port(*element, *ports),
        Conflict::DoublyFixed {
            bond,
            first,
            second,
        } => explain.doubly_fixed(*bond, *first, *second),
    };
    // The primary span is the element's or one of its bonds': the instance holding it
    // is the element's, or, for a bond merged through a capsule port, the other end's.
    let ends = conflict
        .bonds(graph)
        .into_iter()
        .flat_map(|b| [graph.bonds[b.index()].from, graph.bonds[b.index()].to]);
    let near = std::iter::once(conflict.element())
        .chain(ends.map(|end| end.element))
        .map(|id| graph.elements[id.index()].instance);
    graph.in_instance(diag, near)
}

struct Explainer<'a> {
    graph: &'a BondGraph,
    causes: &'a [Option<Cause>],
}

impl Explainer<'_> {
    fn overdetermined(&self, junction: ElementId, bonds: &[BondId], primary: BondId) -> Diagnostic {
        let (quantity, _) = shared_variable(self.element(junction).kind);
        let j = self.name(junction);
        let mut diag = Diagnostic::error(
            codes::OVERDETERMINED_JUNCTION,
            self.bond_span(primary),
            format!(
                "causal conflict: {} elements fix the {quantity} of {j}",
                count_word(bonds.len())
            ),
        )
        .with_label(format!("fixes the {quantity} of {j} a second time"));
        let first = bonds.iter().copied().filter(|&b| b != primary);
        for (position, bond) in first.chain([primary]).enumerate() {
            let verb = if position == 0 {
                "fixes".to_owned()
            } else {
                "also tries to fix".to_owned()
            };
            let origin = self.origin(bond);
            let what = if position == 0 {
                format!("the {quantity} of {j}")
            } else {
                "it".to_owned()
            };
            diag = diag.with_note(format!(
                "{} {verb} {what}{}",
                self.name(origin),
                self.through(bond)
            ));
        }
        diag = self.with_chain_labels(diag, bonds, Some(primary));
        let origins: Vec<ElementId> = bonds.iter().map(|&b| self.origin(b)).collect();
        diag = self.with_detector_notes(diag, &origins);
        let hint = match self.element(junction).kind {
            ElementKind::One => {
                "make one of them an effort source, or put a compliance (C) between them on a 0-junction"
            }
            _ => {
                "make one of them a flow source, or put an inertia (I) between them on a 1-junction"
            }
        };
        diag.with_hint(hint)
    }

    fn underdetermined(&self, junction: ElementId) -> Diagnostic {
        let kind = self.element(junction).kind;
        let (quantity, other) = shared_variable(kind);
        let j = self.name(junction);
        let ports = &self.element(junction).ports;
        let span = self.element(junction).span;
        let mut diag = Diagnostic::error(
            codes::UNDERDETERMINED_JUNCTION,
            span,
            format!("causal conflict: nothing fixes the {quantity} of {j}"),
        )
        .with_label(format!(
            "every bond here imposes its {other} on the junction"
        ));
        for &bond in ports {
            let origin = self.origin(bond);
            diag = diag.with_note(format!(
                "{} imposes the {other} on {j}{}",
                self.name(origin),
                self.through(bond)
            ));
        }
        diag = self.with_chain_labels(diag, ports, None);
        let origins: Vec<ElementId> = ports.iter().map(|&b| self.origin(b)).collect();
        diag = self.with_detector_notes(diag, &origins);
        let hint = match kind {
            ElementKind::One => {
                "add an inertia (I) on this 1-junction, or make one of the effort sources a flow source"
            }
            _ => {
                "add a compliance (C) on this 0-junction, or make one of the flow sources an effort source"
            }
        };
        diag.with_hint(hint)
    }

    fn two_port(&self, element: ElementId, ports: [BondId; 2]) -> Diagnostic {
        let kind = self.element(element).kind;
        let name = self.name(element);
        let is_transformer = matches!(kind, ElementKind::TF | ElementKind::MTF);
        let message = if is_transformer {
            format!(
                "causal conflict at {name}: a transformer passes effort straight through, but both of its ports are fixed from outside"
            )
        } else {
            format!(
                "causal conflict at {name}: a gyrator imposes effort on both ports or on neither, but its ports disagree"
            )
        };
        let mut diag =
            Diagnostic::error(codes::TWO_PORT_CONFLICT, self.bond_span(ports[1]), message)
                .with_label("port 2's causality clashes with port 1's");
        for (number, bond) in ports.iter().enumerate() {
            let origin = self.origin(*bond);
            diag = diag.with_note(format!(
                "port {} gets its causality from {}{}",
                number + 1,
                self.name(origin),
                self.through(*bond)
            ));
        }
        diag = self.with_chain_labels(diag, &ports, Some(ports[1]));
        let origins = ports.map(|b| self.origin(b));
        diag = self.with_detector_notes(diag, &origins);
        diag.with_hint("put a storage element (I on a 1-junction, C on a 0-junction) on one side to decouple them")
    }

    fn doubly_fixed(&self, bond: BondId, first: ElementId, second: ElementId) -> Diagnostic {
        let quantity = match fixed_causality(self.element(second).kind) {
            Some(true) => "effort",
            _ => "flow",
        };
        let (a, b) = (self.name(first), self.name(second));
        let diag = Diagnostic::error(
            codes::DOUBLY_FIXED_BOND,
            self.bond_span(bond),
            format!("causal conflict: {a} and {b} both fix the {quantity} of this bond"),
        )
        .with_label(format!("{quantity} fixed at both ends"))
        .with_secondary(self.element(first).span, format!("{a} fixes its causality"))
        .with_secondary(self.element(second).span, format!("{b} fixes the opposite"));
        self.with_detector_notes(diag, &[first, second])
            .with_hint("connect them through a junction with a storage element (I or C) that can take the difference")
    }

    /// Secondary labels on every bond of every chain leading to `bonds` (except the
    /// primary bond itself), each saying who passed the causality on; deduplicated.
    fn with_chain_labels(
        &self,
        mut diag: Diagnostic,
        bonds: &[BondId],
        primary: Option<BondId>,
    ) -> Diagnostic {
        let mut seen: Vec<BondId> = primary.into_iter().collect();
        for &start in bonds {
            for bond in self.chain(start) {
                if seen.contains(&bond) {
                    continue;
                }
                seen.push(bond);
                diag = diag.with_secondary(self.bond_span(bond), self.label(bond));
            }
        }
        diag
    }

    fn with_detector_notes(&self, mut diag: Diagnostic, origins: &[ElementId]) -> Diagnostic {
        let mut seen = Vec::new();
        for &origin in origins {
            if seen.contains(&origin) {
                continue;
            }
            seen.push(origin);
            let name = self.name(origin);
            match self.element(origin).kind {
                ElementKind::De => {
                    diag = diag.with_note(format!(
                        "{name} is an effort detector: it draws no flow, so the graph must give it its effort"
                    ))
                }
                ElementKind::Df => {
                    diag = diag.with_note(format!(
                        "{name} is a flow detector: it takes no effort, so the graph must give it its flow"
                    ))
                }
                _ => {}
            }
        }
        diag
    }

    /// `bond`, the bond it got its causality from, and so on back to the origin.
    fn chain(&self, bond: BondId) -> Vec<BondId> {
        let mut chain = vec![bond];
        let mut current = bond;
        while let Some(previous) = self.causes[current.index()].and_then(|cause| cause.from) {
            chain.push(previous);
            current = previous;
        }
        chain
    }

    /// The element that started the chain ending at `bond`.
    fn origin(&self, bond: BondId) -> ElementId {
        let last = *self.chain(bond).last().expect("a chain holds its own bond");
        self.cause(last).by
    }

    /// " through `x` (TF), 0-junction `j`" (origin first), or nothing for a direct cause.
    fn through(&self, bond: BondId) -> String {
        let chain = self.chain(bond);
        let passers: Vec<String> = chain[..chain.len() - 1]
            .iter()
            .rev()
            .map(|&b| self.name(self.cause(b).by))
            .collect();
        if passers.is_empty() {
            String::new()
        } else {
            format!(" through {}", passers.join(", "))
        }
    }

    fn label(&self, bond: BondId) -> String {
        let cause = self.cause(bond);
        let by = self.name(cause.by);
        match cause.how {
            How::Fixed => format!("causality fixed by {by}"),
            How::Storage => format!("integral causality chosen for {by}"),
            How::Resistor => format!("causality chosen for {by}"),
            How::Arbitrary => "causality chosen here".to_owned(),
            How::Junction => format!("passed on by {by}"),
            How::TwoPort => format!("passed through {by}"),
        }
    }

    fn cause(&self, bond: BondId) -> Cause {
        self.causes[bond.index()].expect("a bond in a conflict has a causality")
    }

    fn element(&self, id: ElementId) -> &Element {
        &self.graph.elements[id.index()]
    }

    fn bond_span(&self, bond: BondId) -> bgc_parser::Span {
        self.graph.bonds[bond.index()].span
    }

    /// "`road` (Sf)", or "1-junction `hub`".
    fn name(&self, id: ElementId) -> String {
        describe(self.element(id))
    }
}

/// An element as messages name it: "`road` (Sf)", or "1-junction `hub`".
fn describe(element: &Element) -> String {
    match element.kind {
        ElementKind::Zero | ElementKind::One => {
            format!("{} `{}`", element.kind.noun(), element.name)
        }
        kind => format!("`{}` ({})", element.name, kind.as_str()),
    }
}

/// The variable a junction shares among its bonds, and the one its bonds sum.
fn shared_variable(kind: ElementKind) -> (&'static str, &'static str) {
    match kind {
        ElementKind::One => ("flow", "effort"),
        _ => ("effort", "flow"),
    }
}

fn count_word(n: usize) -> &'static str {
    match n {
        2 => "two",
        3 => "three",
        4 => "four",
        _ => "several",
    }
}
