//! The equation IR: a causal, explicit ODE (plus Newton blocks for algebraic loops)
//! over one shared expression DAG. Pure data; the interpreter and the Rust code
//! generator read only this.
//!
//! Evaluation order for one right-hand-side call at (t, x):
//! 1. `params` were evaluated once at start (in order) into a `p` vector;
//! 2. `steps` run in order, each filling algebraic variables `v`;
//! 3. `derivatives[i]` gives dx_i/dt; `outputs` and `relations` read the same values.
//!
//! `Node::Mode(i)` is the current truth (1.0 or 0.0) of `relations[i]`, and
//! `Node::Held(i)` the integer of `helds[i]` (a `floor` or `ceil`) as of the last event:
//! both change only at events, so the right-hand side is smooth between events.

pub use crate::graph::{BinOp, Func, UnOp};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(pub u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One node of the expression DAG. Children always have smaller ids than parents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Node {
    Const(f64),
    Time,
    /// `params[i]`'s value.
    Param(u32),
    /// `states[i]`.
    State(u32),
    /// Algebraic variable `vars[i]`, computed by an earlier step.
    Var(u32),
    /// Truth of `relations[i]` as last switched (1.0 or 0.0).
    Mode(u32),
    /// `helds[i]`: the integer nearest its argument at the last event (see `Held`).
    Held(u32),
    Unary(UnOp, NodeId),
    /// Arithmetic, `and`/`or` (on 0/1 values) and comparisons evaluated directly
    /// (those under `noevent`, or of constants), giving 1.0 or 0.0.
    Binary(BinOp, NodeId, NodeId),
    /// A one-argument function (`Func::arity() == 1`).
    Call1(Func, NodeId),
    /// A two-argument function (`Func::arity() == 2`).
    Call2(Func, NodeId, NodeId),
    /// `if c != 0 then a else b`.
    If(NodeId, NodeId, NodeId),
}

#[derive(Clone, Debug)]
pub struct System {
    pub name: String,
    pub nodes: Vec<Node>,
    pub params: Vec<Param>,
    pub states: Vec<State>,
    pub vars: Vec<VarInfo>,
    /// Algebraic steps in causal order.
    pub steps: Vec<Step>,
    /// One per state: its time derivative.
    pub derivatives: Vec<NodeId>,
    pub outputs: Vec<Output>,
    pub relations: Vec<Relation>,
    /// The `floor` and `ceil` of values that change during a run, each held between
    /// the events of its two relations.
    pub helds: Vec<Held>,
    /// d derivatives[row] / d states[col], sparse; `None` when not available
    /// (the runtime then differences numerically).
    pub jacobian: Option<Vec<JacEntry>>,
    pub experiment: Experiment,
}

#[derive(Clone, Debug)]
pub struct Param {
    /// `ms`, `front.k`.
    pub name: String,
    /// Reads only `Const`, earlier `Param`s, operators and calls.
    pub value: NodeId,
    /// Top-level model params can be set from the command line.
    pub overridable: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateKind {
    /// p of an I in integral causality.
    Momentum,
    /// q of a C in integral causality.
    Displacement,
    /// ∫e of a De detector.
    DetectorEffort,
    /// ∫f of a Df detector.
    DetectorFlow,
}

#[derive(Clone, Debug)]
pub struct State {
    /// `body.p`, `front.spring.q`.
    pub name: String,
    /// The element it belongs to: `body`, `front.spring`.
    pub element: String,
    pub kind: StateKind,
    /// Initial value; reads only params and constants.
    pub init: NodeId,
}

#[derive(Clone, Debug)]
pub struct VarInfo {
    /// What the variable is: `front.damper.e`, `b7.f`, `front.travel`.
    pub name: String,
}

#[derive(Clone, Debug)]
pub enum Step {
    /// `vars[var] = value`.
    Assign { var: u32, value: NodeId },
    /// Solve `residuals(vars) = 0` for `vars` by Newton iteration, starting from the
    /// last solution; `jacobian` is row-major `n × n` (d residual_i / d var_j).
    /// `vars` are the tearing variables, named in a note at compile time.
    Newton {
        vars: Vec<u32>,
        residuals: Vec<NodeId>,
        jacobian: Vec<NodeId>,
    },
}

#[derive(Clone, Debug)]
pub struct Output {
    pub name: String,
    pub value: NodeId,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

impl CmpOp {
    /// The relation's truth for a guard value `g = lhs - rhs`.
    pub fn holds(self, g: f64) -> bool {
        match self {
            CmpOp::Lt => g < 0.0,
            CmpOp::Le => g <= 0.0,
            CmpOp::Gt => g > 0.0,
            CmpOp::Ge => g >= 0.0,
            CmpOp::Eq => g == 0.0,
            CmpOp::Ne => g != 0.0,
        }
    }

    /// The relation's truth just after its guard crosses zero, rising or falling.
    pub fn after_crossing(self, rising: bool) -> bool {
        match self {
            CmpOp::Lt | CmpOp::Le => !rising,
            CmpOp::Gt | CmpOp::Ge => rising,
            CmpOp::Eq => false,
            CmpOp::Ne => true,
        }
    }
}

/// A relation `lhs op rhs` that switches at events. Its zero-crossing function is
/// `g = lhs - rhs`.
#[derive(Clone, Debug)]
pub struct Relation {
    pub op: CmpOp,
    pub lhs: NodeId,
    pub rhs: NodeId,
    /// For relations of `t` alone that reduce to `t op c`: the node of `c` (reads only
    /// params), so the runtime schedules the event exactly instead of searching.
    pub time: Option<NodeId>,
    /// Where it came from, for messages: `front.damper (law e = …)`.
    pub origin: String,
}

/// `floor(a)` or `ceil(a)` of an `a` that changes during a run, as in Modelica, held
/// between events: `Node::Held` reads `c`, the integer nearest `a` at the last event,
/// and three relations fire where `a` reaches an integer: `c` itself (`mid`) and the
/// integers beside it (`above`, `below`). For floor they are `a >= c`, `a >= c + 1`,
/// `a < c - 1`, and floor(a) = c − 1 + [mid] + [above] − [below]; for ceil `a > c`,
/// `a > c + 1`, `a <= c - 1`, and ceil(a) = c + [mid] + [above] − [below]. At the start
/// and after every event `c` becomes `c + round(a − c)` (the guard of `mid`) and the
/// three modes are read again. `a` going back and forth across `c` switches only `mid`,
/// and `c` stays: the runtime can slide on `a = c` as on any relation.
#[derive(Clone, Copy, Debug)]
pub struct Held {
    /// `Func::Floor` or `Func::Ceil`.
    pub func: Func,
    /// The relation at `c`, whose guard is `a - c`.
    pub mid: u32,
    /// The relation at the integer above `c`.
    pub above: u32,
    /// The relation at the integer below `c`.
    pub below: u32,
}

impl Held {
    /// `c` after an event, from `c` and the guard `a - c` of `mid` there.
    pub fn refreshed(self, c: f64, mid_guard: f64) -> f64 {
        c + mid_guard.round()
    }

    /// The three relations, `mid` first.
    pub fn relations(self) -> [u32; 3] {
        [self.mid, self.above, self.below]
    }
}

#[derive(Clone, Copy, Debug)]
pub struct JacEntry {
    pub row: u32,
    pub col: u32,
    pub value: NodeId,
}

/// The model's `experiment` block. Each numeric setting is a node that reads only
/// constants and params, so it follows `--param` overrides as a derived param does;
/// [`crate::settings`] evaluates it for one set of param values.
#[derive(Clone, Debug, Default)]
pub struct Experiment {
    pub start: Option<NodeId>,
    pub stop: Option<NodeId>,
    pub interval: Option<NodeId>,
    pub solver: Option<String>,
    pub rtol: Option<NodeId>,
    pub atol: Option<NodeId>,
    pub max_step: Option<NodeId>,
}

/// The experiment's settings evaluated for one set of param values; all SI, `None`
/// where the model gives none.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Settings {
    pub start: Option<f64>,
    pub stop: Option<f64>,
    pub interval: Option<f64>,
    pub solver: Option<String>,
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub max_step: Option<f64>,
}
