//! Joining bonds as written (`a -> b -> c`, `x -> tf.1`, `y -> inst.p`) into flat
//! bonds, merging each capsule port's outside bond with its inside bond.

use bgc_parser::Diagnostic;
use bgc_parser::Span;
use bgc_parser::ast::{BondChain, PortRef};

use super::codes;
use super::flatten::Flattener;
use super::names::{did_you_mean, or_list};
use super::scope::{Direction, Entry, LinkId, PortId, ScopeId};
use crate::graph::{Bond, BondId, End};

/// What one end of a written bond reaches.
#[derive(Clone, Copy, Debug)]
enum Endpoint {
    Element(End),
    /// A port of the capsule being flattened.
    Own(PortId),
    /// A port of a direct child instance.
    Child(PortId),
    /// Something already reported as wrong.
    Broken,
}

/// Whether the end is where the bond starts or where it arrives; an unnumbered
/// two-port takes power in at port 1 and gives it out at port 2.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    From,
    To,
}

/// The two ends of a written bond, spelled out only when a message needs them (most
/// bonds never do, and a big model has hundreds of thousands).
type Spelling<'p> = (&'p PortRef, &'p PortRef);

fn spelled(end: &PortRef) -> String {
    end.segments
        .iter()
        .map(|s| s.name.as_str())
        .collect::<Vec<_>>()
        .join(".")
}

impl<'a> Flattener<'a> {
    pub fn connect_chain(
        &mut self,
        scope: ScopeId,
        chain: &'a BondChain,
        first_link: LinkId,
        early: &[Option<Entry>],
    ) {
        if let Some(name) = &chain.name
            && chain.ends.len() > 2
        {
            self.diags.push(
                Diagnostic::error(
                    codes::NAMED_CHAIN,
                    name.span,
                    format!(
                        "the named bond `{}` is a chain of {} bonds",
                        name.name,
                        chain.ends.len() - 1
                    ),
                )
                .with_hint("a name labels one bond: split the chain, e.g. `b: a -> b; b -> c;`"),
            );
        }
        let name = chain
            .name
            .as_ref()
            .map(|n| self.scopes[scope].path(&n.name));
        for (i, pair) in chain.ends.windows(2).enumerate() {
            let from = self.resolve_end(scope, &pair[0], Role::From, early[i]);
            let to = self.resolve_end(scope, &pair[1], Role::To, early[i + 1]);
            self.connect(
                from,
                to,
                first_link + i,
                if i == 0 { name.clone() } else { None },
                (&pair[0], &pair[1]),
            );
        }
    }

    fn resolve_end(
        &mut self,
        scope: ScopeId,
        end: &'a PortRef,
        role: Role,
        early: Option<Entry>,
    ) -> Endpoint {
        let segments = &end.segments;
        let first = &segments[0];
        let Some(entry) = early.or_else(|| self.scopes[scope].get(&first.name)) else {
            let mut diag = Diagnostic::error(
                codes::UNKNOWN_NAME,
                first.span,
                format!("unknown name `{}`", first.name),
            );
            if let Some(hint) = did_you_mean(&first.name, self.scopes[scope].name_list()) {
                diag = diag.with_hint(hint);
            }
            self.diags.push(diag);
            return Endpoint::Broken;
        };
        match entry {
            Entry::Broken => Endpoint::Broken,
            Entry::Element(id) => {
                let kind = self.graph.elements[id.index()].kind;
                let two_port = kind.ports() == Some(2);
                match (segments.len(), two_port) {
                    (1, false) => Endpoint::Element(End {
                        element: id,
                        port: 0,
                    }),
                    (1, true) => Endpoint::Element(End {
                        element: id,
                        port: if role == Role::To { 1 } else { 2 },
                    }),
                    (2, true) if segments[1].name == "1" || segments[1].name == "2" => {
                        let port = if segments[1].name == "1" { 1 } else { 2 };
                        Endpoint::Element(End { element: id, port })
                    }
                    _ => {
                        let name = &first.name;
                        let hint = if two_port {
                            format!(
                                "the ports of {} `{name}` are `{name}.1` and `{name}.2`",
                                kind.as_str()
                            )
                        } else {
                            format!("bond it by its name alone: `{name}`")
                        };
                        self.diags.push(
                            Diagnostic::error(
                                codes::INVALID_BOND_END,
                                end.span(),
                                format!(
                                    "{} `{}` has no port `{}`",
                                    kind.noun(),
                                    first.name,
                                    spelled_tail(end)
                                ),
                            )
                            .with_hint(hint),
                        );
                        Endpoint::Broken
                    }
                }
            }
            Entry::Port(port) if segments.len() == 1 => Endpoint::Own(port as usize),
            Entry::Instance(child) => self.resolve_child_port(child as usize, end),
            other => {
                self.diags.push(Diagnostic::error(
                    codes::INVALID_BOND_END,
                    end.span(),
                    format!(
                        "`{}` is {}; only elements, junctions and capsule ports can be bonded",
                        spelled(end),
                        other.describe()
                    ),
                ));
                Endpoint::Broken
            }
        }
    }

    fn resolve_child_port(&mut self, child: ScopeId, end: &PortRef) -> Endpoint {
        let segments = &end.segments;
        let child_scope = &self.scopes[child];
        let capsule = child_scope.component.name.name.clone();
        let port_names: Vec<String> = child_scope
            .ports
            .iter()
            .map(|p| {
                self.ports[*p]
                    .path
                    .rsplit('.')
                    .next()
                    .unwrap_or_default()
                    .to_string()
            })
            .collect();
        match segments.len() {
            1 if child_scope.ports.len() == 1 => return Endpoint::Child(child_scope.ports[0]),
            2 => {
                if let Some(Entry::Port(port)) = child_scope.get(&segments[1].name) {
                    return Endpoint::Child(port as usize);
                }
            }
            _ => {}
        }
        let instance = &segments[0].name;
        let message = match segments.len() {
            1 => format!(
                "`{instance}` ({capsule}) has {} ports; name the one to bond",
                port_names.len()
            ),
            2 => format!("capsule `{capsule}` has no port `{}`", segments[1].name),
            _ => format!(
                "`{}` reaches inside `{instance}`; bonds join only the ports of a direct instance",
                spelled(end)
            ),
        };
        let mut diag = Diagnostic::error(codes::INVALID_BOND_END, end.span(), message);
        if !port_names.is_empty() {
            let options: Vec<String> = port_names
                .iter()
                .map(|p| format!("{instance}.{p}"))
                .collect();
            diag = diag.with_hint(format!("its ports are {}", or_list(&options)));
        }
        self.diags.push(diag);
        Endpoint::Broken
    }

    fn connect(
        &mut self,
        from: Endpoint,
        to: Endpoint,
        link: LinkId,
        name: Option<String>,
        spelling: Spelling<'_>,
    ) {
        let span = self.links[link].span;
        match (from, to) {
            (Endpoint::Broken, other) | (other, Endpoint::Broken) => self.mark_bonded(other, span),
            (Endpoint::Element(a), Endpoint::Element(b)) => {
                self.create_bond(a, b, span, name, [link])
            }
            (Endpoint::Own(p), Endpoint::Own(q)) => {
                self.diags.push(Diagnostic::error(
                    codes::INVALID_BOND_END,
                    span,
                    "a bond cannot join two ports of the same capsule directly",
                ));
                self.mark_bonded(Endpoint::Own(p), span);
                self.mark_bonded(Endpoint::Own(q), span);
            }
            (Endpoint::Own(p), other) => {
                self.bind_own_port(p, Direction::Enter, other, link, spelling)
            }
            (other, Endpoint::Own(p)) => {
                self.bind_own_port(p, Direction::Leave, other, link, spelling)
            }
            (Endpoint::Element(a), Endpoint::Child(c)) => {
                match self.take_child_port(c, Direction::Enter, link, spelling) {
                    Some((inner, links)) => self.create_bond(a, inner, span, name, links),
                    // Already reported (here or inside the capsule).
                    None => self.mark_bonded(Endpoint::Element(a), span),
                }
            }
            (Endpoint::Child(c), Endpoint::Element(b)) => {
                match self.take_child_port(c, Direction::Leave, link, spelling) {
                    Some((inner, links)) => self.create_bond(inner, b, span, name, links),
                    None => self.mark_bonded(Endpoint::Element(b), span),
                }
            }
            (Endpoint::Child(c), Endpoint::Child(d)) => {
                let out = self.take_child_port(c, Direction::Leave, link, spelling);
                let into = self.take_child_port(d, Direction::Enter, link, spelling);
                if let (Some((a, mut links)), Some((b, more))) = (out, into) {
                    links.extend(more.into_iter().skip(1));
                    self.create_bond(a, b, span, name, links);
                }
            }
        }
    }

    /// After an error at one end, the other end still counts as bonded, so it does
    /// not draw a second, misleading "not bonded" error.
    fn mark_bonded(&mut self, end: Endpoint, span: Span) {
        match end {
            Endpoint::Own(p) => {
                self.ports[p].inside_bond.get_or_insert(span);
            }
            Endpoint::Child(c) => {
                self.ports[c].outside_bond.get_or_insert(span);
            }
            Endpoint::Element(end) => {
                self.excused.insert(end.element);
            }
            Endpoint::Broken => {}
        }
    }

    /// Record the inside bond of one of this capsule's own ports.
    fn bind_own_port(
        &mut self,
        port: PortId,
        direction: Direction,
        other: Endpoint,
        link: LinkId,
        spelling: Spelling<'_>,
    ) {
        let span = self.links[link].span;
        if let Some(first) = self.ports[port].inside_bond {
            let path = self.ports[port].path.clone();
            self.diags.push(
                Diagnostic::error(
                    codes::PORT_INSIDE_BONDS,
                    span,
                    format!("port `{}` has more than one inside bond", short(&path)),
                )
                .with_secondary(first, "first inside bond")
                .with_hint("join the bonds at a junction: `p -> j; j -> a; j -> b;`"),
            );
            self.mark_bonded(other, span);
            return;
        }
        self.ports[port].inside_bond = Some(span);
        self.ports[port].direction = Some(direction);
        let reached = match other {
            Endpoint::Element(end) => Some((end, vec![link])),
            Endpoint::Child(c) => self.take_child_port(c, direction, link, spelling),
            Endpoint::Own(_) | Endpoint::Broken => None,
        };
        if let Some((inner, links)) = reached {
            self.ports[port].inner = Some(inner);
            self.ports[port].links = links;
        }
    }

    /// Claim a child's port for one outside bond running in `direction` (`Enter`:
    /// the bond points into the port). Returns the element end it reaches and the
    /// links the merged bond stands for (this one first).
    fn take_child_port(
        &mut self,
        port: PortId,
        direction: Direction,
        link: LinkId,
        spelling: Spelling<'_>,
    ) -> Option<(End, Vec<LinkId>)> {
        let span = self.links[link].span;
        let slot = &mut self.ports[port];
        if let Some(first) = slot.outside_bond {
            let message = format!(
                "port `{}`{} is bonded more than once",
                slot.as_written(),
                slot.nested_instance()
            );
            self.diags.push(
                Diagnostic::error(codes::PORT_OUTSIDE_BONDS, span, message)
                    .with_secondary(first, "first bonded here")
                    .with_hint("join the bonds at a junction first"),
            );
            return None;
        }
        slot.outside_bond = Some(span);
        let actual = slot.direction?;
        if actual != direction {
            if let Some(inner) = slot.inner {
                // The merged bond is not made, so the inner element's count would
                // only repeat this error.
                self.excused.insert(inner.element);
            }
            let what = match actual {
                Direction::Enter => "enters",
                Direction::Leave => "leaves",
            };
            let message = format!(
                "power {what} the capsule at `{}`{}, but this bond runs the other way",
                slot.as_written(),
                slot.nested_instance()
            );
            self.diags.push(
                Diagnostic::error(codes::REVERSED_PORT_BOND, span, message).with_hint(format!(
                    "write `{} -> {}`",
                    spelled(spelling.1),
                    spelled(spelling.0)
                )),
            );
            return None;
        }
        let inner = slot.inner?;
        let mut links = vec![link];
        links.extend(slot.links.iter().copied());
        Some((inner, links))
    }

    pub(super) fn create_bond(
        &mut self,
        from: End,
        to: End,
        span: Span,
        name: Option<String>,
        links: impl IntoIterator<Item = LinkId>,
    ) {
        if from.element == to.element {
            let element = &self.graph.elements[from.element.index()].name;
            self.diags.push(Diagnostic::error(
                codes::SELF_BOND,
                span,
                format!("this bond runs from `{element}` to itself"),
            ));
            return;
        }
        let id = BondId(self.graph.bonds.len() as u32);
        self.graph.bonds.push(Bond {
            name: name.map(String::into_boxed_str),
            from,
            to,
            span,
        });
        for link in links {
            self.links[link].bond = Some(id);
        }
    }
}

fn spelled_tail(end: &PortRef) -> String {
    end.segments[1..]
        .iter()
        .map(|s| s.name.as_str())
        .collect::<Vec<_>>()
        .join(".")
}

fn short(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}
