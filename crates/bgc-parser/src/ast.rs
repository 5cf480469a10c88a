//! The spanned, owned syntax tree of one `.bg` file. It mirrors the text and resolves
//! nothing: names are strings with spans, units are unconverted.

mod name;

pub use name::{Name, Segments};

use crate::span::Span;

/// A name as written, with where it was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: Name,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub items: Vec<Item>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Use(Use),
    Fn(FnDef),
    /// `model` or `capsule` (see [`Component::is_capsule`]).
    Component(Component),
}

/// `use a::b::X;` or `use a::b::{X, Y};`
#[derive(Clone, Debug, PartialEq)]
pub struct Use {
    /// The module path: `["stdlib", "vehicle"]` for `use stdlib::vehicle::Strut`.
    pub module: Vec<Ident>,
    /// The imported item names (at least one).
    pub names: Vec<Ident>,
    pub span: Span,
}

/// `fn name(a, b) = expr;`
#[derive(Clone, Debug, PartialEq)]
pub struct FnDef {
    pub doc: Option<String>,
    pub name: Ident,
    pub params: Vec<Ident>,
    pub body: Expr,
    pub span: Span,
}

/// A `model` (closed, simulable) or a `capsule` (reusable, with ports).
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    pub doc: Option<String>,
    pub is_capsule: bool,
    pub name: Ident,
    pub body: Body,
    pub span: Span,
}

/// The statements of a component body, in text order, kept in the runs they were
/// parsed in: a large body is parsed piece by piece (on several threads), and joining
/// the pieces into one vector would copy every statement once more, a second copy of
/// the largest part of the tree (185 MB for 10^5 chain cells). Two bodies are equal
/// when their statements are, however they are cut.
#[derive(Clone, Debug, Default)]
pub struct Body {
    runs: Vec<Vec<Stmt>>,
    /// Where each run starts, counted in statements: `starts[i]` for `runs[i]`.
    starts: Vec<usize>,
    len: usize,
}

impl Body {
    /// Appends a run of statements (an empty run is dropped).
    pub fn push_run(&mut self, run: Vec<Stmt>) {
        if run.is_empty() {
            return;
        }
        self.starts.push(self.len);
        self.len += run.len();
        self.runs.push(run);
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn iter(&self) -> std::iter::Flatten<std::slice::Iter<'_, Vec<Stmt>>> {
        self.runs.iter().flatten()
    }

    /// The statement at `index` (a binary search over the runs).
    pub fn get(&self, index: usize) -> Option<&Stmt> {
        let run = self
            .starts
            .partition_point(|&start| start <= index)
            .checked_sub(1)?;
        self.runs[run].get(index - self.starts[run])
    }
}

impl From<Vec<Stmt>> for Body {
    fn from(run: Vec<Stmt>) -> Body {
        let mut body = Body::default();
        body.push_run(run);
        body
    }
}

impl<'a> IntoIterator for &'a Body {
    type Item = &'a Stmt;
    type IntoIter = std::iter::Flatten<std::slice::Iter<'a, Vec<Stmt>>>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl std::ops::Index<usize> for Body {
    type Output = Stmt;

    fn index(&self, index: usize) -> &Stmt {
        self.get(index).expect("statement index within the body")
    }
}

impl PartialEq for Body {
    fn eq(&self, other: &Body) -> bool {
        self.len == other.len && self.iter().eq(other.iter())
    }
}

/// One statement of a model or capsule body. Every variant but an experiment carries
/// its doc comment (`///` lines just before it), if any. A large body has millions of
/// statements, so the enum is kept small (104 bytes): rare, large parts (a parameter's
/// value, a declaration's doc and laws) are boxed.
#[derive(Clone, Debug, PartialEq)]
pub enum Stmt {
    /// `port a, b;`
    Port {
        doc: Option<String>,
        names: Vec<Ident>,
        span: Span,
    },
    /// `param k = 20 [kN/m];` (`value` is `None` for `param k;`, which an instance must set)
    Param {
        doc: Option<String>,
        name: Ident,
        value: Option<Box<Expr>>,
        span: Span,
    },
    /// `input u = 1;` (default optional)
    Input {
        doc: Option<String>,
        name: Ident,
        default: Option<Box<Expr>>,
        span: Span,
    },
    /// `output travel = spring.q;`
    Output {
        doc: Option<String>,
        name: Ident,
        value: Box<Expr>,
        span: Span,
    },
    /// `experiment { stop = 15 [s]; solver = "bdf"; }`
    Experiment { settings: Vec<Setting>, span: Span },
    /// `KIND name (args) { laws }`
    Decl(Decl),
    /// `a -> b -> c;` or `b7: a -> b;`
    Bonds(BondChain),
}

/// One `name = value` line of an `experiment` block.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub name: Ident,
    pub value: SettingValue,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SettingValue {
    Expr(Expr),
    Str { value: String, span: Span },
}

/// `KIND name (arg = expr, ...) { law; law }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Decl {
    /// `0`, `1`, a built-in kind (`I`, `MSe`, …) or a capsule name, as written.
    pub kind: Ident,
    pub name: Ident,
    /// A boxed slice, not a `Vec`: 8 bytes less in every statement, and no
    /// allocation for a declaration without arguments.
    pub args: Box<[Arg]>,
    /// The doc comment and laws, which few declarations have: `None` when neither is
    /// there, so a plain declaration carries one pointer for them, not 48 bytes.
    pub extras: Option<Box<DeclExtras>>,
    pub span: Span,
}

/// What a declaration rarely has (see [`Decl::extras`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DeclExtras {
    pub doc: Option<String>,
    pub laws: Vec<Law>,
}

impl DeclExtras {
    /// The extras of a declaration with this doc and these laws: `None` for neither.
    pub fn new(doc: Option<String>, laws: Vec<Law>) -> Option<Box<DeclExtras>> {
        if doc.is_none() && laws.is_empty() {
            return None;
        }
        Some(Box::new(DeclExtras { doc, laws }))
    }
}

impl Decl {
    pub fn doc(&self) -> Option<&String> {
        self.extras.as_ref()?.doc.as_ref()
    }

    /// The laws in braces (empty when there are none).
    pub fn laws(&self) -> &[Law] {
        self.extras.as_ref().map_or(&[], |extras| &extras.laws)
    }
}

/// `name = expr` inside a declaration's parentheses.
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `e = expr` inside a declaration's braces: the left side is one variable name.
#[derive(Clone, Debug, PartialEq)]
pub struct Law {
    pub lhs: Ident,
    pub rhs: Expr,
    pub span: Span,
}

/// `[name:] a -> b -> c;` — `ends.len() >= 2`; bond i runs from `ends[i]` to `ends[i+1]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BondChain {
    pub name: Option<Ident>,
    pub ends: Vec<PortRef>,
    pub span: Span,
}

/// `x`, `inst.port` or `tf.1`: segments as written (numbers kept as text), at least
/// one. Its span is worked out from theirs, not stored: the grammar allows nothing
/// between a reference's segments but dots, and 16 bytes less per end is 17 MB at
/// 10^5 cells (1.1 million ends).
#[derive(Clone, Debug, PartialEq)]
pub struct PortRef {
    pub segments: Segments,
}

impl PortRef {
    /// From the start of the first segment to the end of the last.
    pub fn span(&self) -> Span {
        let (Some(first), Some(last)) = (self.segments.first(), self.segments.last()) else {
            unreachable!("a port reference has at least one segment")
        };
        first.span.to(last.span)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

/// The kinds of expression node. Each parameter, argument and law holds one, so
/// the rare large parts (a unit, a call's function name and arguments) are boxed and
/// the node is 32 bytes, a path's size (an [`Expr`] 48). A call's arguments are a
/// boxed slice, not a `Vec`: with a `Vec` the call takes 32 bytes beside the path's
/// niche and the node grows to 40.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// `16 [kN/m]`; `unit` is `None` for a plain number.
    Number {
        value: f64,
        unit: Option<Box<Unit>>,
    },
    /// A name or dotted path: `t`, `pi`, `ms`, `body.f`, `front.spring.q`.
    Path(Segments),
    Unary {
        op: UnOp,
        operand: Box<Expr>,
    },
    Binary {
        op: BinOp,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `sin(x)`, `noevent(a > b)`, `bump(t, h, l, v, t0)`.
    Call {
        func: Box<Ident>,
        args: Box<[Expr]>,
    },
    If {
        cond: Box<Expr>,
        then: Box<Expr>,
        otherwise: Box<Expr>,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnOp {
    Neg,
    Not,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
}

/// A unit in brackets, as written: `[N*s/m]` is `N^1 s^1 m^-1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub factors: Vec<UnitFactor>,
    pub span: Span,
}

/// One named factor of a unit with its signed integer power (`/` negates).
/// The name `1` stands for a dimensionless numerator, as in `[1/s]`.
#[derive(Clone, Debug, PartialEq)]
pub struct UnitFactor {
    pub name: Ident,
    pub power: i32,
}
