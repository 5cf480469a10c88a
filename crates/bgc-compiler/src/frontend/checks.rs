//! Structural checks on the flat graph: every port bonded exactly once (junctions at
//! least once), and warnings for bonds drawn against an element's usual orientation.

use bgc_parser::{Diagnostic, Span};

use super::codes;
use super::flatten::Flattener;
use crate::graph::{BondId, Element, ElementKind, Ports};

/// Which way the usual bond orientation points at a one-port kind.
fn usual_into(kind: ElementKind) -> Option<bool> {
    use ElementKind::*;
    match kind {
        I | C | R | MR | De | Df => Some(true),
        Se | Sf | MSe | MSf => Some(false),
        _ => None,
    }
}

impl Flattener<'_> {
    /// Check bond counts and fill `Element::ports` from the bonds at each port, in
    /// the order they were joined in (bond order: a bond never joins an element to
    /// itself). Unnumbered ends go straight into the element's inline ports; only
    /// numbered ones (two-ports) wait in a side table, where a table of every end
    /// and its bucket offsets took 14 MB at 10^5 cells.
    pub fn check_structure(&mut self) {
        let numbered = self.gather_ports();
        let mut next = 0;
        for index in 0..self.graph.elements.len() {
            let first = next;
            while numbered
                .get(next)
                .is_some_and(|end| end.0 as usize == index)
            {
                next += 1;
            }
            let at = &numbered[first..next];
            let on = |port: u8| {
                at.iter()
                    .filter(move |(_, p, _)| *p == port)
                    .map(|(_, _, b)| *b)
            };
            let mut own: Ports = std::mem::take(&mut self.graph.elements[index].ports);
            let element = &self.graph.elements[index];
            let (kind, name, span) = (element.kind, &element.name, element.span);
            let first_diag = self.diags.len();
            let instance = element.instance;
            if !self.excused.is_empty()
                && self
                    .excused
                    .contains(&crate::graph::ElementId(index as u32))
            {
                own.extend(on(1).chain(on(2)));
                self.graph.elements[index].ports = own;
                continue;
            }
            let ports: Ports = match kind.ports() {
                None => {
                    if own.is_empty() {
                        self.diags.push(
                            Diagnostic::error(
                                codes::UNBONDED_JUNCTION,
                                span,
                                format!("junction `{name}` has no bonds"),
                            )
                            .with_hint("bond it, or remove it"),
                        );
                    }
                    own
                }
                Some(1) => {
                    match own.len() {
                        1 => {}
                        0 => self.diags.push(
                            Diagnostic::error(
                                codes::ONE_PORT_BONDS,
                                span,
                                format!("`{name}` is not bonded"),
                            )
                            .with_hint(format!("bond it to a junction: `j -> {}`", short(name))),
                        ),
                        n => {
                            let mut diag = Diagnostic::error(
                                codes::ONE_PORT_BONDS,
                                span,
                                format!(
                                    "{} `{name}` is a one-port, but has {n} bonds",
                                    kind.as_str()
                                ),
                            )
                            .with_hint("bond it once, to a junction that joins the others");
                            for bond in own.iter() {
                                diag = diag.with_secondary(
                                    self.graph.bonds[bond.index()].span,
                                    "bonded here",
                                );
                            }
                            self.diags.push(diag);
                        }
                    }
                    own
                }
                Some(_) => {
                    for (port, count) in [(1usize, on(1).count()), (2, on(2).count())] {
                        if count != 1 {
                            let what = if count == 0 {
                                "not bonded".to_string()
                            } else {
                                format!("bonded {count} times")
                            };
                            self.diags.push(
                                Diagnostic::error(
                                    codes::TWO_PORT_BONDS,
                                    span,
                                    format!("port {port} of {} `{name}` is {what}", kind.as_str()),
                                )
                                .with_hint(format!(
                                    "bond `{0}.1` once and `{0}.2` once",
                                    short(name)
                                )),
                            );
                        }
                    }
                    on(1).chain(on(2)).collect()
                }
            };
            self.graph.elements[index].ports = ports;
            self.place_since(first_diag, instance);
        }
    }

    /// Warn for each bond drawn against the usual orientation (the law is kept).
    pub fn check_orientation(&mut self) {
        for bond in &self.graph.bonds {
            let first_diag = self.diags.len();
            for (end, is_into) in [(bond.from, false), (bond.to, true)] {
                let element = &self.graph.elements[end.element.index()];
                if element.kind.ports() == Some(2) {
                    self.diags
                        .extend(two_port_orientation(bond.span, element, end.port, is_into));
                    continue;
                }
                let Some(usual) = usual_into(element.kind) else {
                    continue;
                };
                if usual != is_into {
                    let (expected, actual) = if usual {
                        ("into", "out of")
                    } else {
                        ("out of", "into")
                    };
                    self.diags.push(
                        Diagnostic::warning(
                            codes::ORIENTATION,
                            bond.span,
                            format!(
                                "this bond points {actual} {} `{}`; the usual orientation is {expected} it",
                                element.kind.as_str(),
                                element.name
                            ),
                        )
                        .with_note("the law is kept as written, so the element's power sign flips"),
                    );
                }
            }
            let ends =
                [bond.from, bond.to].map(|end| self.graph.elements[end.element.index()].instance);
            for diag in &mut self.diags[first_diag..] {
                self.graph.place(diag, ends);
            }
        }
    }
}

/// A TF/GY (or modulated one) takes power in at port 1 and gives it out at port 2;
/// its law reads the bonds as drawn, so a bond drawn the other way at one port
/// makes the element create or destroy power. Silently accepting that hid a sign
/// error, so it gets the same warning as a one-port drawn backwards.
fn two_port_orientation(
    span: Span,
    element: &Element,
    port: u8,
    is_into: bool,
) -> Option<Diagnostic> {
    let usual = port == 1;
    if usual == is_into {
        return None;
    }
    let (expected, actual) = if usual {
        ("into", "out of")
    } else {
        ("out of", "into")
    };
    let kind = element.kind.as_str();
    let name = short(&element.name);
    Some(
        Diagnostic::warning(
            codes::ORIENTATION,
            span,
            format!(
                "this bond points {actual} port {port} of {kind} `{}`; the usual orientation is {expected} it",
                element.name
            ),
        )
        .with_note(
            "the law is kept as written, so the power at this port flips sign (with one port flipped, the element no longer conserves power)",
        )
        .with_hint(format!("power enters at `{name}.1` and leaves at `{name}.2`")),
    )
}

impl Flattener<'_> {
    /// Push every port-0 end (one-ports, junctions) onto its element's ports in bond
    /// order, and return the numbered ends as (element, port, bond) sorted by element;
    /// the sort is stable, so each element's ends stay in bond order.
    fn gather_ports(&mut self) -> Vec<(u32, u8, BondId)> {
        let graph = &mut self.graph;
        let mut numbered = Vec::new();
        for (id, bond) in graph.bonds.iter().enumerate() {
            let id = BondId(id as u32);
            for end in [bond.from, bond.to] {
                if end.port == 0 {
                    graph.elements[end.element.index()].ports.push(id);
                } else {
                    numbered.push((end.element.0, end.port, id));
                }
            }
        }
        numbered.sort_by_key(|&(element, _, _)| element);
        numbered
    }
}

fn short(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}
