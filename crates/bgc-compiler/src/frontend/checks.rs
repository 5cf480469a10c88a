//! Structural checks on the flat graph: every port bonded exactly once (junctions at
//! least once), and warnings for bonds drawn against an element's usual orientation.

use bgc_parser::Diagnostic;

use super::codes;
use super::flatten::Flattener;
use crate::graph::{BondId, ElementKind};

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
    /// Check bond counts and fill `Element::ports` from the bonds collected per port.
    pub fn check_structure(&mut self) {
        for index in 0..self.graph.elements.len() {
            let kind = self.graph.elements[index].kind;
            let bonds = std::mem::take(&mut self.element_bonds[index].by_port);
            let name = self.graph.elements[index].name.clone();
            let span = self.graph.elements[index].span;
            if self
                .excused
                .contains(&crate::graph::ElementId(index as u32))
            {
                self.graph.elements[index].ports = bonds.iter().flatten().copied().collect();
                self.element_bonds[index].by_port = bonds;
                continue;
            }
            let ports: Vec<BondId> = match kind.ports() {
                None => {
                    if bonds[0].is_empty() {
                        self.diags.push(
                            Diagnostic::error(
                                codes::UNBONDED_JUNCTION,
                                span,
                                format!("junction `{name}` has no bonds"),
                            )
                            .with_hint("bond it, or remove it"),
                        );
                    }
                    bonds[0].clone()
                }
                Some(1) => {
                    match bonds[0].len() {
                        1 => {}
                        0 => self.diags.push(
                            Diagnostic::error(
                                codes::ONE_PORT_BONDS,
                                span,
                                format!("`{name}` is not bonded"),
                            )
                            .with_hint(format!("bond it to a junction: `j -> {}`", short(&name))),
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
                            for bond in &bonds[0] {
                                diag = diag.with_secondary(
                                    self.graph.bonds[bond.index()].span,
                                    "bonded here",
                                );
                            }
                            self.diags.push(diag);
                        }
                    }
                    bonds[0].clone()
                }
                Some(_) => {
                    for port in [1usize, 2] {
                        let count = bonds[port].len();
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
                                    short(&name)
                                )),
                            );
                        }
                    }
                    bonds[1].iter().chain(&bonds[2]).copied().collect()
                }
            };
            self.element_bonds[index].by_port = bonds;
            self.graph.elements[index].ports = ports;
        }
    }

    /// Warn for each bond drawn against the usual orientation (the law is kept).
    pub fn check_orientation(&mut self) {
        for bond in &self.graph.bonds {
            for (end, is_into) in [(bond.from, false), (bond.to, true)] {
                let element = &self.graph.elements[end.element.index()];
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
        }
    }
}

fn short(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}
