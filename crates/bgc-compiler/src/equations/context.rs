//! The working state of equation generation: the unknowns (every bond's effort and
//! flow, every signal, dependent storage and time derivatives), their defining
//! expressions in a first DAG, the states and the relations met so far.
//!
//! In this first DAG `Node::Var(u)` stands for unknown `u`, not for an algebraic
//! variable of the result: `assemble` rebuilds the final DAG once the order is known.

use bgc_parser::{Diagnostic, Span};

use super::codes;
use super::dag::{Dag, FastMap};
use crate::causality::Assignment;
use crate::graph::{
    BinOp, BondGraph, BondId, ElementId, ElementKind, Expr, Func, InstanceId, SignalId, UnOp,
};
use crate::ode::{self, CmpOp, Node, NodeId, StateKind};

/// How an unknown is determined.
#[derive(Clone, Copy, Debug)]
pub enum Def {
    /// `u = value`.
    Explicit(NodeId),
    /// `residual(u, …) = 0`, solved for `u` numerically (a law with no inverse).
    Implicit(NodeId),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnknownKind {
    Effort(BondId),
    Flow(BondId),
    Signal(SignalId),
    /// The p or q of a storage element in differential causality.
    DependentState(ElementId),
    /// The time derivative of another unknown.
    Derivative(u32),
}

/// What defines an unknown, for messages: an element's law or a signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Not defined yet.
    Nothing,
    Element(ElementId),
    Signal(SignalId),
}

/// An unknown carries no name: names are formed from its kind only when a variable is
/// emitted or a message is written ([`Ctx::name`]), not once per bond up front.
#[derive(Clone, Debug)]
pub struct Unknown {
    pub kind: UnknownKind,
    /// The element (or signal) whose law defines it, for traces and messages.
    pub origin: Origin,
    pub def: Option<Def>,
    /// Named by the user (a named bond or a signal): kept as a variable when not trivial.
    pub named: bool,
    /// Efforts and flows of R elements are the preferred tearing variables.
    pub of_resistor: bool,
}

impl Unknown {
    pub fn new(kind: UnknownKind, origin: Origin, named: bool) -> Unknown {
        Unknown {
            kind,
            origin,
            def: None,
            named,
            of_resistor: false,
        }
    }
}

/// Where an element's `p`/`q` comes from.
#[derive(Clone, Copy, Debug)]
pub enum StateRef {
    /// A true state of the system (index into `states`).
    Integral(u32),
    /// A storage element in differential causality: its p/q is unknown `u`.
    Dependent(u32),
}

#[derive(Clone, Debug)]
pub struct StateDraft {
    pub element: ElementId,
    pub name: String,
    pub kind: StateKind,
    /// The unknown that is the state's time derivative (an effort or flow).
    pub derivative: u32,
}

#[derive(Clone, Debug)]
pub struct RelationDraft {
    pub op: CmpOp,
    pub lhs: NodeId,
    pub rhs: NodeId,
    pub origin: String,
}

pub struct Ctx<'g> {
    pub graph: &'g BondGraph,
    pub assignment: &'g Assignment,
    pub dag: Dag,
    pub unknowns: Vec<Unknown>,
    pub states: Vec<StateDraft>,
    pub state_of: Vec<Option<StateRef>>,
    pub relations: Vec<RelationDraft>,
    /// The held `floor`s and `ceil`s met so far; their value nodes by function and
    /// argument.
    pub helds: Vec<ode::Held>,
    held_index: FastMap<(bool, NodeId), NodeId>,
    /// Keyed by the operator's discriminant (`CmpOp` has no `Hash`) and both sides.
    relation_index: FastMap<(u8, NodeId, NodeId), u32>,
    /// Unknown → the unknown that is its time derivative.
    pub derivative_of: FastMap<u32, u32>,
    pub diags: Vec<Diagnostic>,
    /// An R law without a symbolic inverse is announced as solved numerically (E004)
    /// when its law is lowered; if the loop stage then finds the law affine and solves
    /// it symbolically, the warning at this index in `diags` is replaced by the one
    /// kept here (keyed by the unknown the law defines).
    pub numeric_laws: FastMap<u32, (usize, Diagnostic)>,
    /// By node id: 0 not yet known, 1 varies, 2 constant (ids are dense).
    constant_memo: Vec<u8>,
}

impl<'g> Ctx<'g> {
    pub fn new(graph: &'g BondGraph, assignment: &'g Assignment) -> Ctx<'g> {
        let mut unknowns = Vec::with_capacity(2 * graph.bonds.len() + graph.signals.len());
        for (i, bond) in graph.bonds.iter().enumerate() {
            let b = BondId(i as u32);
            let named = bond.name.is_some();
            unknowns.push(Unknown::new(UnknownKind::Effort(b), Origin::Nothing, named));
            unknowns.push(Unknown::new(UnknownKind::Flow(b), Origin::Nothing, named));
        }
        for i in 0..graph.signals.len() {
            let s = SignalId(i as u32);
            unknowns.push(Unknown::new(
                UnknownKind::Signal(s),
                Origin::Signal(s),
                true,
            ));
        }
        // About two first-DAG nodes per unknown in bond graphs (a var and its
        // definition); every unknown is read as a `Var` somewhere.
        let mut dag = Dag::with_capacity(2 * unknowns.len());
        dag.reserve_vars(unknowns.len());
        Ctx {
            graph,
            assignment,
            dag,
            unknowns,
            states: Vec::new(),
            state_of: vec![None; graph.elements.len()],
            relations: Vec::new(),
            helds: Vec::new(),
            held_index: FastMap::default(),
            relation_index: FastMap::default(),
            derivative_of: FastMap::default(),
            diags: Vec::new(),
            numeric_laws: FastMap::default(),
            constant_memo: Vec::new(),
        }
    }

    pub fn effort(b: BondId) -> u32 {
        2 * b.0
    }

    pub fn flow(b: BondId) -> u32 {
        2 * b.0 + 1
    }

    pub fn signal(&self, s: SignalId) -> u32 {
        2 * self.graph.bonds.len() as u32 + s.0
    }

    pub fn var(&mut self, unknown: u32) -> NodeId {
        self.dag.intern(Node::Var(unknown))
    }

    /// Append a new unknown and return its index.
    pub fn push_unknown(&mut self, unknown: Unknown) -> u32 {
        self.unknowns.push(unknown);
        (self.unknowns.len() - 1) as u32
    }

    /// Give unknown `u` its definition. Two definitions mean the strokes are
    /// inconsistent, which causality must not produce: that is a compiler bug.
    pub fn define(&mut self, u: u32, def: Def, origin: Origin) {
        if self.unknowns[u as usize].def.is_some() {
            panic!(
                "unknown {} defined twice (second by {origin:?})",
                self.name(u)
            );
        }
        let unknown = &mut self.unknowns[u as usize];
        unknown.def = Some(def);
        unknown.origin = origin;
    }

    /// The name of unknown `u` in the result and in messages: `front.damper.e`,
    /// `b7.f`, `front.travel`, `m2.p`, `der(m2.p)`.
    pub fn name(&self, u: u32) -> String {
        let mut name = String::with_capacity(24);
        self.push_name(u, &mut name);
        name
    }

    fn push_name(&self, u: u32, name: &mut String) {
        let graph = self.graph;
        match self.unknowns[u as usize].kind {
            UnknownKind::Effort(b) => {
                push_bond_name(graph, b, name);
                name.push_str(".e");
            }
            UnknownKind::Flow(b) => {
                push_bond_name(graph, b, name);
                name.push_str(".f");
            }
            UnknownKind::Signal(s) => name.push_str(&graph.signals[s.index()].name),
            UnknownKind::DependentState(el) => {
                let element = &graph.elements[el.index()];
                name.push_str(&element.name);
                name.push('.');
                name.push_str(state_letter(element.kind));
            }
            UnknownKind::Derivative(v) => {
                name.push_str("der(");
                self.push_name(v, name);
                name.push(')');
            }
        }
    }

    /// The span of what defines unknown `u` (the element; the whole model for a
    /// signal, or an unknown not yet defined).
    pub fn origin_span(&self, u: u32) -> Span {
        match self.unknowns[u as usize].origin {
            Origin::Element(el) => self.graph.elements[el.index()].span,
            Origin::Signal(_) | Origin::Nothing => self.graph.span,
        }
    }

    /// The capsule instance of the element that defines unknown `u`, if any.
    pub fn origin_instance(&self, u: u32) -> Option<InstanceId> {
        match self.unknowns[u as usize].origin {
            Origin::Element(el) => self.graph.elements[el.index()].instance,
            Origin::Signal(s) => self.graph.signals[s.index()].instance,
            Origin::Nothing => None,
        }
    }

    /// Lower a resolved expression into the first DAG. Relations outside `noevent`
    /// become modes; `origin` names them in messages.
    pub fn lower(&mut self, expr: &Expr, origin: &str, span: Span) -> NodeId {
        self.lower_in(expr, origin, span, false)
    }

    fn lower_in(&mut self, expr: &Expr, origin: &str, span: Span, direct: bool) -> NodeId {
        match expr {
            Expr::Const(c) => self.dag.num(*c),
            Expr::Time => self.dag.intern(Node::Time),
            Expr::Param(p) => self.dag.intern(Node::Param(p.0)),
            Expr::Signal(s) => {
                let u = self.signal(*s);
                self.var(u)
            }
            Expr::Effort(b) => self.var(Ctx::effort(*b)),
            Expr::Flow(b) => self.var(Ctx::flow(*b)),
            Expr::State(el) => self.lower_state(*el, span),
            Expr::Unary(op, a) => {
                let a = self.lower_in(a, origin, span, direct);
                self.dag.unary(*op, a)
            }
            Expr::Binary(op, a, b) => {
                let l = self.lower_in(a, origin, span, direct);
                let r = self.lower_in(b, origin, span, direct);
                match comparison(*op) {
                    Some(cmp) if !direct && (!self.is_constant(l) || !self.is_constant(r)) => {
                        self.relation(cmp, l, r, origin)
                    }
                    _ => self.dag.binary(*op, l, r),
                }
            }
            Expr::Call(f, args) => {
                let args: Vec<NodeId> = args
                    .iter()
                    .map(|a| self.lower_in(a, origin, span, direct))
                    .collect();
                match args.as_slice() {
                    [a] if *f == Func::Sign && !direct && !self.is_constant(*a) => {
                        self.sign_with_events(*a, origin)
                    }
                    [a] if matches!(f, Func::Floor | Func::Ceil)
                        && !direct
                        && !self.is_constant(*a) =>
                    {
                        self.held_with_events(*f, *a, origin)
                    }
                    [a] => self.dag.call1(*f, *a),
                    [a, b] => self.dag.call2(*f, *a, *b),
                    _ => panic!(
                        "call of {} with {} arguments reached equations",
                        f.name(),
                        args.len()
                    ),
                }
            }
            Expr::If(c, a, b) => {
                let c = self.lower_in(c, origin, span, direct);
                let a = self.lower_in(a, origin, span, direct);
                let b = self.lower_in(b, origin, span, direct);
                self.dag.if_(c, a, b)
            }
            Expr::NoEvent(inner) => self.lower_in(inner, origin, span, true),
        }
    }

    fn lower_state(&mut self, el: ElementId, span: Span) -> NodeId {
        match self.state_of[el.index()] {
            Some(StateRef::Integral(i)) => self.dag.intern(Node::State(i)),
            Some(StateRef::Dependent(u)) => self.var(u),
            None => {
                let element = &self.graph.elements[el.index()];
                let message = format!(
                    "`{}` is a {} element: it has no state to read",
                    element.name,
                    element.kind.noun()
                );
                let d = Diagnostic::error(codes::UNDEFINED_QUANTITY, span, message);
                self.diags.push(d);
                self.dag.zero()
            }
        }
    }

    /// `sign(a)` as `if a > 0 then 1 else if a < 0 then -1 else 0` over two modes: the
    /// jump at a = 0 is an event like any relation's, so a Coulomb law
    /// `e = fc*sign(f)` switches there (and slides) instead of forcing the integrator
    /// to resolve the discontinuity step by ever smaller step.
    fn sign_with_events(&mut self, a: NodeId, origin: &str) -> NodeId {
        let zero = self.dag.zero();
        let positive = self.relation(CmpOp::Gt, a, zero, origin);
        let negative = self.relation(CmpOp::Lt, a, zero, origin);
        let one = self.dag.one();
        let minus_one = self.dag.num(-1.0);
        let otherwise = self.dag.if_(negative, minus_one, zero);
        self.dag.if_(positive, one, otherwise)
    }

    /// `floor(a)` or `ceil(a)` held between events (`ode::Held`): an integer `c`, set
    /// at events to the integer nearest `a`, and three relations where `a` reaches `c`
    /// or the integer beside it, as in Modelica: the staircase steps at events, so the
    /// integrator never steps across a jump. The value is read from the modes
    /// (floor(a) = c − 1 + [a >= c] + [a >= c + 1] − [a < c − 1]), so a staircase that
    /// pushes `a` back where it steps switches `a >= c` alone, as a relay does, and
    /// slides on it (Filippov) as `sign` does. Identical calls share one.
    fn held_with_events(&mut self, f: Func, a: NodeId, origin: &str) -> NodeId {
        let key = (f == Func::Ceil, a);
        if let Some(&value) = self.held_index.get(&key) {
            return value;
        }
        let i = self.helds.len() as u32;
        let c = self.dag.intern(Node::Held(i));
        let one = self.dag.one();
        let up = self.dag.add(c, one);
        let down = self.dag.sub(c, one);
        let (mid, above, below, base) = if f == Func::Ceil {
            // ceil(a) = c + [a > c] + [a > c + 1] − [a <= c − 1].
            (
                self.relation(CmpOp::Gt, a, c, origin),
                self.relation(CmpOp::Gt, a, up, origin),
                self.relation(CmpOp::Le, a, down, origin),
                c,
            )
        } else {
            // floor(a) = c − 1 + [a >= c] + [a >= c + 1] − [a < c − 1].
            (
                self.relation(CmpOp::Ge, a, c, origin),
                self.relation(CmpOp::Ge, a, up, origin),
                self.relation(CmpOp::Lt, a, down, origin),
                down,
            )
        };
        let steps = self.dag.add(mid, above);
        let raised = self.dag.add(base, steps);
        let value = self.dag.sub(raised, below);
        let index = |mode: NodeId| match self.dag.node(mode) {
            Node::Mode(r) => r,
            _ => unreachable!("a relation is a mode node"),
        };
        self.helds.push(ode::Held {
            func: f,
            mid: index(mid),
            above: index(above),
            below: index(below),
        });
        self.held_index.insert(key, value);
        value
    }

    /// The mode node of relation `lhs op rhs`, sharing identical relations.
    fn relation(&mut self, op: CmpOp, lhs: NodeId, rhs: NodeId, origin: &str) -> NodeId {
        let key = (op as u8, lhs, rhs);
        let index = match self.relation_index.get(&key) {
            Some(&i) => i,
            None => {
                let i = self.relations.len() as u32;
                self.relations.push(RelationDraft {
                    op,
                    lhs,
                    rhs,
                    origin: origin.to_string(),
                });
                self.relation_index.insert(key, i);
                i
            }
        };
        self.dag.intern(Node::Mode(index))
    }

    /// True when the node reads only constants and params (its value never changes
    /// during a run).
    pub fn is_constant(&mut self, id: NodeId) -> bool {
        match self.constant_memo.get(id.index()) {
            Some(1) => return false,
            Some(2) => return true,
            _ => {}
        }
        let node = self.dag.node(id);
        let constant = match node {
            Node::Const(_) | Node::Param(_) => true,
            Node::Time | Node::State(_) | Node::Var(_) | Node::Mode(_) | Node::Held(_) => false,
            _ => super::dag::children(node).all(|c| self.is_constant(c)),
        };
        if self.constant_memo.len() <= id.index() {
            self.constant_memo
                .resize(self.dag.nodes.len().max(id.index() + 1), 0);
        }
        self.constant_memo[id.index()] = if constant { 2 } else { 1 };
        constant
    }
}

/// The event operator of a comparison, `None` for arithmetic and logic.
pub fn comparison(op: BinOp) -> Option<CmpOp> {
    Some(match op {
        BinOp::Lt => CmpOp::Lt,
        BinOp::Le => CmpOp::Le,
        BinOp::Gt => CmpOp::Gt,
        BinOp::Ge => CmpOp::Ge,
        BinOp::Eq => CmpOp::Eq,
        BinOp::Ne => CmpOp::Ne,
        _ => return None,
    })
}

/// The letter of a storage element's (or detector's) state: `p` or `q`.
pub fn state_letter(kind: ElementKind) -> &'static str {
    match kind {
        ElementKind::I | ElementKind::De => "p",
        _ => "q",
    }
}

/// `-x` as an expression, for the symbolic inversions.
pub fn negate(e: Expr) -> Expr {
    Expr::Unary(UnOp::Neg, Box::new(e))
}

/// The readable name of a bond: its own name, else the element at its end that is
/// not a junction (`front.damper`, `lever.2`), else `from->to`.
fn push_bond_name(graph: &BondGraph, b: BondId, name: &mut String) {
    let bond = &graph.bonds[b.index()];
    if let Some(own) = &bond.name {
        name.push_str(own);
        return;
    }
    for end in [bond.to, bond.from] {
        let element = &graph.elements[end.element.index()];
        match element.kind.ports() {
            Some(1) => {
                name.push_str(&element.name);
                return;
            }
            Some(_) => {
                use std::fmt::Write as _;
                let _ = write!(name, "{}.{}", element.name, end.port);
                return;
            }
            None => {}
        }
    }
    name.push_str(&graph.elements[bond.from.element.index()].name);
    name.push_str("->");
    name.push_str(&graph.elements[bond.to.element.index()].name);
}
