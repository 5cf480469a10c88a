//! Element declarations: checking each kind's arguments and laws, and normalizing them
//! into `graph::Element::{laws, modulus, initial}` (a linear argument becomes a law).

use bgc_parser::Diagnostic;
use bgc_parser::ast;

use super::codes;
use super::exprs::{Ctx, Limit, POISON};
use super::flatten::Flattener;
use super::names::or_list;
use crate::graph::{BinOp, BondId, ElementId, ElementKind, Expr, Law, Var};

/// The argument names a kind takes.
pub fn allowed_args(kind: ElementKind) -> &'static [&'static str] {
    use ElementKind::*;
    match kind {
        I => &["m", "p0"],
        C => &["k", "c", "q0"],
        R | MR | GY | MGY => &["r"],
        Se | MSe => &["e"],
        Sf | MSf => &["f"],
        TF | MTF => &["n"],
        Zero | One | De | Df => &[],
    }
}

/// The variables a kind's laws may define.
fn allowed_laws(kind: ElementKind) -> &'static [&'static str] {
    use ElementKind::*;
    match kind {
        I => &["f"],
        C => &["e"],
        R | MR => &["e", "f"],
        Se | MSe => &["e"],
        Sf | MSf => &["f"],
        _ => &[],
    }
}

fn law_form(kind: ElementKind) -> &'static str {
    use ElementKind::*;
    match kind {
        I => "`f = φ(p)`",
        C => "`e = φ(q)`",
        R | MR => "`e = φ(f)` or `f = ψ(e)`",
        Se | MSe => "`e = …`",
        Sf | MSf => "`f = …`",
        _ => "none",
    }
}

/// May the element's arguments and laws read time, signals and other elements?
fn is_driven(kind: ElementKind) -> bool {
    use ElementKind::*;
    matches!(kind, Se | Sf | MSe | MSf | MR | MTF | MGY)
}

/// An element's lowered arguments, one slot per name its kind allows (at most three),
/// so that a model of a million elements needs no map per element.
struct Args<'a> {
    allowed: &'static [&'static str],
    slots: [Option<(Expr, &'a ast::Arg)>; 3],
}

impl<'a> Args<'a> {
    fn new(allowed: &'static [&'static str]) -> Args<'a> {
        Args {
            allowed,
            slots: [None, None, None],
        }
    }

    fn slot(&self, name: &str) -> Option<usize> {
        self.allowed.iter().position(|allowed| *allowed == name)
    }

    fn get(&self, name: &str) -> Option<&(Expr, &'a ast::Arg)> {
        self.slot(name).and_then(|i| self.slots[i].as_ref())
    }

    fn remove(&mut self, name: &str) -> Option<(Expr, &'a ast::Arg)> {
        self.slot(name).and_then(|i| self.slots[i].take())
    }

    /// Store an allowed argument (the caller checked `slot`).
    fn insert(&mut self, slot: usize, value: Expr, arg: &'a ast::Arg) {
        self.slots[slot] = Some((value, arg));
    }
}

impl<'a> Flattener<'a> {
    /// The bond at an element's port 0 (one-ports and junctions), once
    /// `check_structure` has filled `Element::ports`.
    pub fn own_bond(&self, id: ElementId) -> Option<BondId> {
        let element = &self.graph.elements[id.index()];
        match element.kind.ports() {
            Some(2) => None,
            _ => element.ports.first().copied(),
        }
    }

    /// Lower every element's arguments and laws (after all bonds exist).
    pub fn lower_elements(&mut self) {
        for index in 0..self.element_decls.len() {
            let (decl, scope) = self.element_decls[index];
            let first_diag = self.diags.len();
            self.lower_element(ElementId(index as u32), decl, scope);
            self.place_since(first_diag, self.scopes[scope].instance);
        }
    }

    fn lower_element(&mut self, id: ElementId, decl: &'a ast::Decl, scope: usize) {
        let kind = self.graph.elements[id.index()].kind;
        let limit = if is_driven(kind) {
            Limit::Any
        } else {
            Limit::Plain { kind, element: id }
        };
        let allowed = allowed_args(kind);
        let mut args = Args::new(allowed);
        for arg in &decl.args {
            let arg_name = arg.name.name.as_str();
            let Some(slot) = args.slot(arg_name) else {
                let expected = if allowed.is_empty() {
                    "it takes no arguments".to_string()
                } else {
                    format!("expected {}", or_list(allowed))
                };
                self.diags.push(Diagnostic::error(
                    codes::UNKNOWN_ARGUMENT,
                    arg.name.span,
                    format!("{} has no argument `{arg_name}`; {expected}", kind.noun()),
                ));
                continue;
            };
            if let Some((_, first)) = args.get(arg_name) {
                let first = first.name.span;
                self.diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_ARGUMENT,
                        arg.name.span,
                        format!("argument `{arg_name}` is given twice"),
                    )
                    .with_secondary(first, "first given here"),
                );
                continue;
            }
            let arg_limit = if arg_name == "p0" || arg_name == "q0" {
                let name = &self.graph.elements[id.index()].name;
                Limit::Constant {
                    code: codes::NOT_CONSTANT_INITIAL,
                    what: format!("the initial value `{arg_name}` of `{name}`"),
                }
            } else {
                limit.clone()
            };
            let mut ctx = Ctx::new(scope, Some(id), arg_limit);
            let value = self.lower_expr(&arg.value, &mut ctx);
            args.insert(slot, value, arg);
        }
        // Exactly as many as written (a linear argument adds one below): a first push
        // would reserve four, three of them never used in 10^5 elements.
        let mut laws: Vec<Law> = Vec::with_capacity(decl.laws().len());
        let law_vars = allowed_laws(kind);
        for law in decl.laws() {
            let lhs = law.lhs.name.as_str();
            if !law_vars.contains(&lhs) {
                let message = if law_vars.is_empty() {
                    format!("{} takes no laws", kind.noun())
                } else {
                    format!(
                        "a law of {} defines {}, not `{lhs}`",
                        kind.as_str(),
                        law_form(kind)
                    )
                };
                self.diags
                    .push(Diagnostic::error(codes::INVALID_LAW, law.lhs.span, message));
                continue;
            }
            let var = if lhs == "e" { Var::E } else { Var::F };
            if let Some(first) = laws.iter().find(|l| l.lhs == var) {
                let first = first.span;
                self.diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_ARGUMENT,
                        law.span,
                        format!("`{lhs}` is defined by two laws"),
                    )
                    .with_secondary(first, "first law"),
                );
                continue;
            }
            let mut ctx = Ctx::new(scope, Some(id), limit.clone());
            let rhs = self.lower_expr(&law.rhs, &mut ctx);
            laws.push(Law {
                lhs: var,
                rhs,
                span: law.span,
            });
        }
        self.normalize(id, kind, decl, args, laws);
    }

    /// Turn the linear arguments into laws/modulus/initial, checking what is missing
    /// or given twice over.
    fn normalize(
        &mut self,
        id: ElementId,
        kind: ElementKind,
        decl: &'a ast::Decl,
        mut args: Args<'a>,
        mut laws: Vec<Law>,
    ) {
        use ElementKind::*;
        let own_bond = self.own_bond(id);
        let flow = own_bond.map_or(POISON, Expr::Flow);
        let state = Expr::State(id);
        let initial = args
            .remove("p0")
            .or_else(|| args.remove("q0"))
            .map(|(value, _)| value);
        if kind == C
            && let (Some((_, k)), Some((_, c))) = (args.get("k"), args.get("c"))
        {
            self.diags.push(
                Diagnostic::error(
                    codes::CONFLICTING_ARGUMENTS,
                    c.name.span,
                    "give a C either a stiffness `k` or a compliance `c`, not both",
                )
                .with_secondary(k.name.span, "stiffness given here"),
            );
            args.remove("c");
        }
        let mut modulus = None;
        let linear: Option<(Var, Expr, &ast::Arg)> = match kind {
            I => args
                .remove("m")
                .map(|(m, arg)| (Var::F, div(state.clone(), m), arg)),
            C => match (args.remove("k"), args.remove("c")) {
                (Some((k, arg)), _) => Some((Var::E, mul(k, state.clone()), arg)),
                (None, Some((c, arg))) => Some((Var::E, div(state.clone(), c), arg)),
                (None, None) => None,
            },
            R | MR => args
                .remove("r")
                .map(|(r, arg)| (Var::E, mul(r, flow.clone()), arg)),
            Se | MSe => args.remove("e").map(|(e, arg)| (Var::E, e, arg)),
            Sf | MSf => args.remove("f").map(|(f, arg)| (Var::F, f, arg)),
            TF | MTF | GY | MGY => {
                let key = if matches!(kind, TF | MTF) { "n" } else { "r" };
                match args.remove(key) {
                    Some((value, _)) => modulus = Some(value),
                    None => self.push_missing(decl, kind, &format!("a modulus `{key}`")),
                }
                None
            }
            Zero | One | De | Df => None,
        };
        match (linear, laws.first()) {
            (Some((_, _, arg)), Some(law)) => {
                self.diags.push(
                    Diagnostic::error(
                        codes::CONFLICTING_ARGUMENTS,
                        law.span,
                        format!(
                            "`{}` has both the linear argument `{}` and a law",
                            decl.name.name, arg.name.name
                        ),
                    )
                    .with_secondary(arg.name.span, "linear argument given here")
                    .with_hint("keep one of the two"),
                );
            }
            (Some((lhs, rhs, arg)), None) => {
                laws.reserve_exact(1);
                laws.push(Law {
                    lhs,
                    rhs,
                    span: arg.span,
                });
            }
            (None, Some(_)) => {}
            (None, None) => {
                let needed = match kind {
                    I => Some("a mass `m`"),
                    C => Some("a stiffness `k` or compliance `c`"),
                    R | MR => Some("a resistance `r`"),
                    Se | MSe => Some("an effort `e`"),
                    Sf | MSf => Some("a flow `f`"),
                    _ => None,
                };
                // A rejected law was already reported; "needs a law" would repeat it.
                if let Some(needed) = needed
                    && decl.laws().is_empty()
                {
                    self.push_missing(decl, kind, needed);
                }
            }
        }
        let element = &mut self.graph.elements[id.index()];
        // Exact capacity (see above), so the slice keeps the allocation as it is.
        element.laws = laws.into_boxed_slice();
        element.modulus = modulus.map(Box::new);
        element.initial = initial.map(Box::new);
    }

    fn push_missing(&mut self, decl: &ast::Decl, kind: ElementKind, needed: &str) {
        let laws = allowed_laws(kind);
        let hint = if laws.is_empty() {
            format!(
                "e.g. `{} {} ({} = 2);`",
                kind.as_str(),
                decl.name.name,
                allowed_args(kind)[0]
            )
        } else {
            format!("give {needed} as an argument, or a law {}", law_form(kind))
        };
        self.diags.push(
            Diagnostic::error(
                codes::MISSING_LAW,
                decl.name.span,
                format!("{} `{}` needs {needed}", kind.as_str(), decl.name.name),
            )
            .with_hint(hint),
        );
    }
}

fn mul(a: Expr, b: Expr) -> Expr {
    Expr::Binary(BinOp::Mul, Box::new(a), Box::new(b))
}

fn div(a: Expr, b: Expr) -> Expr {
    Expr::Binary(BinOp::Div, Box::new(a), Box::new(b))
}
