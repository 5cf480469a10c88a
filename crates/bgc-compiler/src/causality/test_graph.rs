//! A small builder of flat bond graphs for unit tests (until models can come from
//! text), and a plain-text rendering of diagnostics for golden comparisons.
//!
//! Spans are synthetic: element `i` spans `i..i+1`, bond `i` spans `BOND_BASE+i..`, so
//! the renderer can name what a label points at.

use bgc_parser::{Diagnostic, FileId, Span};

use crate::graph::{
    BinOp, Bond, BondGraph, BondId, Element, ElementId, ElementKind, End, Experiment, Expr,
    Instance, InstanceId, Law, Var,
};

const BOND_BASE: usize = 100_000;

pub(crate) struct TestGraph {
    pub graph: BondGraph,
}

impl TestGraph {
    pub fn new(name: &str) -> TestGraph {
        TestGraph {
            graph: BondGraph {
                name: name.to_owned(),
                params: Vec::new(),
                elements: Vec::new(),
                bonds: Vec::new(),
                signals: Vec::new(),
                outputs: Vec::new(),
                instances: Vec::new(),
                experiment: Experiment::default(),
                span: Span::new(FileId(0), 0, 0),
            },
        }
    }

    /// Adds an element; R gets the linear law `e = 2·f` once it is bonded.
    pub fn add(&mut self, kind: ElementKind, name: &str) -> ElementId {
        let id = ElementId(self.graph.elements.len() as u32);
        self.graph.elements.push(Element {
            name: name.into(),
            kind,
            laws: Box::default(),
            modulus: None,
            initial: None,
            ports: Default::default(),
            instance: None,
            doc: None,
            span: Span::new(FileId(0), id.index(), id.index() + 1),
        });
        id
    }

    /// Adds an element declared inside capsule instance `instance`.
    pub fn add_in(&mut self, instance: InstanceId, kind: ElementKind, name: &str) -> ElementId {
        let id = self.add(kind, name);
        self.graph.elements[id.index()].instance = Some(instance);
        id
    }

    pub fn instance(&mut self, path: &str, parent: Option<InstanceId>) -> InstanceId {
        let id = InstanceId(self.graph.instances.len() as u32);
        let span = Span::new(FileId(0), 0, 0);
        self.graph.instances.push(Instance {
            path: path.to_owned(),
            capsule: "Cap".to_owned(),
            parent,
            span,
            body: span,
        });
        id
    }

    /// Bonds `from -> to`; a two-port's ports are numbered in the order it is bonded.
    pub fn bond(&mut self, from: ElementId, to: ElementId) -> BondId {
        let id = BondId(self.graph.bonds.len() as u32);
        let from_end = self.end(from, id);
        let to_end = self.end(to, id);
        let span = Span::new(
            FileId(0),
            BOND_BASE + id.index(),
            BOND_BASE + id.index() + 1,
        );
        self.graph.bonds.push(Bond {
            name: None,
            from: from_end,
            to: to_end,
            span,
        });
        for element in [from, to] {
            let el = &self.graph.elements[element.index()];
            if matches!(el.kind, ElementKind::R | ElementKind::MR) && el.laws.is_empty() {
                self.law(element, Var::E, true);
            }
        }
        id
    }

    pub fn named_bond(&mut self, name: &str, from: ElementId, to: ElementId) -> BondId {
        let id = self.bond(from, to);
        self.graph.bonds[id.index()].name = Some(name.into());
        id
    }

    /// Replaces the element's laws by one law `lhs = …` of its (first) bond, linear
    /// (`2·x`) or not (`x·|x|`).
    pub fn law(&mut self, element: ElementId, lhs: Var, linear: bool) {
        let bond = self.graph.elements[element.index()].ports[0];
        let own = match lhs {
            Var::E => Expr::Flow(bond),
            _ => Expr::Effort(bond),
        };
        let rhs = if linear {
            Expr::Binary(BinOp::Mul, Box::new(Expr::Const(2.0)), Box::new(own))
        } else {
            let abs = Expr::Call(crate::graph::Func::Abs, vec![own.clone()]);
            Expr::Binary(BinOp::Mul, Box::new(own), Box::new(abs))
        };
        let span = self.graph.elements[element.index()].span;
        self.graph.elements[element.index()].laws = Box::new([Law { lhs, rhs, span }]);
    }

    fn end(&mut self, element: ElementId, bond: BondId) -> End {
        let el = &mut self.graph.elements[element.index()];
        el.ports.push(bond);
        let port = if el.kind.ports() == Some(2) {
            el.ports.len() as u8
        } else {
            0
        };
        End { element, port }
    }

    pub fn id(&self, name: &str) -> ElementId {
        let index = self.graph.elements.iter().position(|e| *e.name == *name);
        ElementId(index.unwrap_or_else(|| panic!("no element `{name}`")) as u32)
    }

    /// Renders diagnostics as plain text, naming what each span points at.
    pub fn render(&self, diagnostics: &[Diagnostic]) -> String {
        let mut out = String::new();
        for diag in diagnostics {
            out += &format!("{:?} {}: {}\n", diag.severity, diag.code, diag.message);
            out += &format!(
                "  at {}: {}\n",
                self.place(diag.primary.span),
                diag.primary.message
            );
            for label in &diag.secondary {
                out += &format!("  also {}: {}\n", self.place(label.span), label.message);
            }
            for note in &diag.notes {
                out += &format!("  note: {note}\n");
            }
            if let Some(hint) = &diag.hint {
                out += &format!("  hint: {hint}\n");
            }
        }
        out
    }

    fn place(&self, span: Span) -> String {
        let start = span.start as usize;
        if start >= BOND_BASE {
            let bond = &self.graph.bonds[start - BOND_BASE];
            let name = |end: End| self.graph.elements[end.element.index()].name.to_string();
            format!("bond {} -> {}", name(bond.from), name(bond.to))
        } else {
            format!("element {}", self.graph.elements[start].name)
        }
    }
}
