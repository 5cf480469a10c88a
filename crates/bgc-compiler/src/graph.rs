//! The flat bond graph: every capsule expanded, every name resolved to an id, every
//! parameter and signal kept symbolic, every element and bond keeping its span.
//!
//! Made by `flatten`; read by `causality`, `equations` and the dot printer. It holds no
//! strings that are looked up later: names are for messages and output only.

use bgc_parser::Span;

mod instances;
mod ports;

pub use ports::Ports;

macro_rules! id {
    ($($name:ident),*) => {$(
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);
        impl $name {
            pub fn index(self) -> usize { self.0 as usize }
        }
    )*};
}
id!(ElementId, BondId, ParamId, SignalId, InstanceId);

#[derive(Clone, Debug)]
pub struct BondGraph {
    /// The model's name.
    pub name: String,
    /// In dependency order: a param's expression reads only params before it.
    pub params: Vec<Param>,
    pub elements: Vec<Element>,
    pub bonds: Vec<Bond>,
    /// Capsule inputs and outputs and model outputs, each a named expression.
    pub signals: Vec<Signal>,
    /// The model's `output` lines, in order (each a signal).
    pub outputs: Vec<SignalId>,
    /// Capsule instances, for clustering in the dot view and for messages.
    pub instances: Vec<Instance>,
    pub experiment: Experiment,
    pub span: Span,
}

/// A parameter after flattening. Top-level model params are `overridable`
/// (`--param ms=300`); capsule params become derived params named by path
/// (`front.k`) whose expression reads the instance's argument.
#[derive(Clone, Debug)]
pub struct Param {
    /// Hierarchical name: `ms`, `front.k`.
    pub name: String,
    /// A constant expression: only `Const`, `Param` of earlier params, operators and calls.
    pub value: Expr,
    pub overridable: bool,
    pub doc: Option<String>,
    pub span: Span,
    /// The capsule instance that declared it, if any.
    pub instance: Option<InstanceId>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ElementKind {
    Zero,
    One,
    I,
    C,
    R,
    Se,
    Sf,
    TF,
    GY,
    MSe,
    MSf,
    MR,
    MTF,
    MGY,
    De,
    Df,
}

impl ElementKind {
    /// The number of ports; `None` for junctions (any number, at least one).
    pub fn ports(self) -> Option<usize> {
        use ElementKind::*;
        match self {
            Zero | One => None,
            TF | GY | MTF | MGY => Some(2),
            _ => Some(1),
        }
    }

    /// The kind as a message names it: `0-junction`, `1-junction`, else as written
    /// (`I`, `TF`), since a bare digit reads as a number ("0 `j` has no state").
    pub fn noun(self) -> &'static str {
        match self {
            ElementKind::Zero => "0-junction",
            ElementKind::One => "1-junction",
            kind => kind.as_str(),
        }
    }

    /// The kind as written in `.bg` text.
    pub fn as_str(self) -> &'static str {
        use ElementKind::*;
        match self {
            Zero => "0",
            One => "1",
            I => "I",
            C => "C",
            R => "R",
            Se => "Se",
            Sf => "Sf",
            TF => "TF",
            GY => "GY",
            MSe => "MSe",
            MSf => "MSf",
            MR => "MR",
            MTF => "MTF",
            MGY => "MGY",
            De => "De",
            Df => "Df",
        }
    }
}

/// One element or junction of the flat graph. 96 bytes, where it was 184: a model of
/// 10^5 cells holds 6 * 10^5 of them, and at that size the pages they fill cost as
/// much time as the instructions that fill them. The rarely given parts are boxed.
#[derive(Clone, Debug)]
pub struct Element {
    /// Hierarchical name: `body`, `front.spring`.
    pub name: Box<str>,
    pub kind: ElementKind,
    /// Constitutive laws, normalized: a linear argument becomes a law
    /// (`I (m = ms)` is `f = p / ms`; `Se (e = 9.81)` is `e = 9.81`). Empty for
    /// junctions, TF/GY (see `modulus`) and detectors. An R may hold one law of
    /// each form (`e = φ(f)` and `f = ψ(e)`).
    pub laws: Box<[Law]>,
    /// The modulus `n` of a TF/MTF or `r` of a GY/MGY.
    pub modulus: Option<Box<Expr>>,
    /// Initial value of the state (`p0` of I, `q0` of C), if given.
    pub initial: Option<Box<Expr>>,
    /// The bonds at this element. For 2-ports, `ports[0]` is port 1 and `ports[1]`
    /// is port 2. For junctions, in declaration order of the bonds.
    pub ports: Ports,
    /// The capsule instance that declared it, if any.
    pub instance: Option<InstanceId>,
    /// The doc comment, if any (rare): boxed twice so that an element without one
    /// pays 8 bytes for it, not 16.
    #[allow(clippy::box_collection)]
    pub doc: Option<Box<String>>,
    pub span: Span,
}

/// Which of an element's own variables a law defines or an expression reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Var {
    E,
    F,
    P,
    Q,
}

/// `lhs = rhs` inside an element. In `rhs`, the element's own `e`/`f` appear as
/// `Expr::Effort(b)`/`Expr::Flow(b)` of its bond and `p`/`q` as `Expr::State(el)`.
#[derive(Clone, Debug)]
pub struct Law {
    pub lhs: Var,
    pub rhs: Expr,
    pub span: Span,
}

/// One end of a bond.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct End {
    pub element: ElementId,
    /// 1 or 2 for two-port elements, 0 for one-ports and junctions.
    pub port: u8,
}

/// A bond; positive power flows from `from` to `to`.
#[derive(Clone, Debug)]
pub struct Bond {
    /// Given for named bonds (`b7: a -> b`), hierarchical (`front.b7`).
    pub name: Option<Box<str>>,
    pub from: End,
    pub to: End,
    pub span: Span,
}

/// A named expression: a capsule input (`front.u`), a capsule output
/// (`front.travel`) or a model output (`heave`).
#[derive(Clone, Debug)]
pub struct Signal {
    pub name: String,
    pub kind: SignalKind,
    pub value: Expr,
    pub doc: Option<String>,
    pub span: Span,
    /// The capsule instance that declared it, if any.
    pub instance: Option<InstanceId>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    Input,
    Output,
}

#[derive(Clone, Debug)]
pub struct Instance {
    /// `front`, `front.damper`.
    pub path: String,
    pub capsule: String,
    pub parent: Option<InstanceId>,
    /// The instance's name in its declaration (`Inertia wheel (…)`: `wheel`).
    pub span: Span,
    /// The capsule's text (`capsule Inertia { … }`): a diagnostic whose span lies in it
    /// was raised inside this instance (see [`BondGraph::in_instance`]).
    pub body: Span,
}

/// The `experiment { … }` block, converted to SI and checked; absent settings are None.
/// Numeric settings stay expressions of constants and params (evaluated only after
/// `--param` overrides, as derived params are).
#[derive(Clone, Debug, Default)]
pub struct Experiment {
    pub start: Option<Expr>,
    pub stop: Option<Expr>,
    pub interval: Option<Expr>,
    /// As written: "dopri5", "rosenbrock23", "radau5", "rk4", "bdf", "auto", …
    pub solver: Option<String>,
    pub rtol: Option<Expr>,
    pub atol: Option<Expr>,
    pub max_step: Option<Expr>,
}

/// A resolved expression. Tree-shaped here; `equations` turns it into a shared DAG.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Const(f64),
    Time,
    Param(ParamId),
    Signal(SignalId),
    /// The effort of a bond (for a 0-junction's `j.e`, any of its bonds).
    Effort(BondId),
    /// The flow of a bond (for a 1-junction's `j.f`, any of its bonds).
    Flow(BondId),
    /// The state of an I/C (`p`/`q`) or the pseudo-state of a detector.
    State(ElementId),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
    If(Box<Expr>, Box<Expr>, Box<Expr>),
    /// `noevent(rel)`: relations inside are evaluated directly, with no event.
    NoEvent(Box<Expr>),
}

pub use bgc_parser::ast::{BinOp, UnOp};

/// Built-in functions of LANGUAGE.md §5. User functions are inlined by `flatten`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Atan2,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Log,
    Log10,
    Sqrt,
    Abs,
    Sign,
    Min,
    Max,
    Floor,
    Ceil,
    Hypot,
}

impl Func {
    pub const ALL: [Func; 21] = [
        Func::Sin,
        Func::Cos,
        Func::Tan,
        Func::Asin,
        Func::Acos,
        Func::Atan,
        Func::Atan2,
        Func::Sinh,
        Func::Cosh,
        Func::Tanh,
        Func::Exp,
        Func::Log,
        Func::Log10,
        Func::Sqrt,
        Func::Abs,
        Func::Sign,
        Func::Min,
        Func::Max,
        Func::Floor,
        Func::Ceil,
        Func::Hypot,
    ];

    pub fn name(self) -> &'static str {
        use Func::*;
        match self {
            Sin => "sin",
            Cos => "cos",
            Tan => "tan",
            Asin => "asin",
            Acos => "acos",
            Atan => "atan",
            Atan2 => "atan2",
            Sinh => "sinh",
            Cosh => "cosh",
            Tanh => "tanh",
            Exp => "exp",
            Log => "log",
            Log10 => "log10",
            Sqrt => "sqrt",
            Abs => "abs",
            Sign => "sign",
            Min => "min",
            Max => "max",
            Floor => "floor",
            Ceil => "ceil",
            Hypot => "hypot",
        }
    }

    pub fn from_name(name: &str) -> Option<Func> {
        Func::ALL.into_iter().find(|f| f.name() == name)
    }

    pub fn arity(self) -> usize {
        match self {
            Func::Atan2 | Func::Min | Func::Max | Func::Hypot => 2,
            _ => 1,
        }
    }

    /// Evaluate; `sign(0) = 0`.
    pub fn eval(self, a: &[f64]) -> f64 {
        use Func::*;
        let x = a[0];
        match self {
            Sin => x.sin(),
            Cos => x.cos(),
            Tan => x.tan(),
            Asin => x.asin(),
            Acos => x.acos(),
            Atan => x.atan(),
            Atan2 => x.atan2(a[1]),
            Sinh => x.sinh(),
            Cosh => x.cosh(),
            Tanh => x.tanh(),
            Exp => x.exp(),
            Log => x.ln(),
            Log10 => x.log10(),
            Sqrt => x.sqrt(),
            Abs => x.abs(),
            Sign => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            Min => x.min(a[1]),
            Max => x.max(a[1]),
            Floor => x.floor(),
            Ceil => x.ceil(),
            Hypot => x.hypot(a[1]),
        }
    }
}

/// The side of `bond` at which `element` sits. Panics if the bond does not touch it
/// (a compiler bug); for a bond from an element to itself (rejected by the checks)
/// `From` is returned.
pub fn bond_side(graph: &BondGraph, element: ElementId, bond: BondId) -> crate::causality::Side {
    let b = &graph.bonds[bond.index()];
    if b.from.element == element {
        crate::causality::Side::From
    } else if b.to.element == element {
        crate::causality::Side::To
    } else {
        panic!("bond {bond:?} does not touch element {element:?}")
    }
}

impl Expr {
    /// Calls `visit` on each direct operand, in order (leaves have none).
    pub fn for_each_child(&self, mut visit: impl FnMut(&Expr)) {
        match self {
            Expr::Const(_)
            | Expr::Time
            | Expr::Param(_)
            | Expr::Signal(_)
            | Expr::Effort(_)
            | Expr::Flow(_)
            | Expr::State(_) => {}
            Expr::Unary(_, a) | Expr::NoEvent(a) => visit(a),
            Expr::Binary(_, a, b) => {
                visit(a);
                visit(b);
            }
            Expr::Call(_, args) => args.iter().for_each(visit),
            Expr::If(c, a, b) => {
                visit(c);
                visit(a);
                visit(b);
            }
        }
    }

    /// Like [`Expr::for_each_child`], with mutable operands.
    pub fn for_each_child_mut(&mut self, mut visit: impl FnMut(&mut Expr)) {
        match self {
            Expr::Const(_)
            | Expr::Time
            | Expr::Param(_)
            | Expr::Signal(_)
            | Expr::Effort(_)
            | Expr::Flow(_)
            | Expr::State(_) => {}
            Expr::Unary(_, a) | Expr::NoEvent(a) => visit(a),
            Expr::Binary(_, a, b) => {
                visit(a);
                visit(b);
            }
            Expr::Call(_, args) => args.iter_mut().for_each(visit),
            Expr::If(c, a, b) => {
                visit(c);
                visit(a);
                visit(b);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_element_is_96_bytes() {
        assert_eq!(std::mem::size_of::<super::Element>(), 96);
    }
}
