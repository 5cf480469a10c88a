//! Names and dotted signal paths in expressions: `k`, `t`, `pi`, own `e f p q` inside
//! a law, `x.e`/`x.f`/`x.p`/`x.q`, `j.e` of a 0-junction, `b7.f` of a named bond,
//! `inst.out`, and probes into instances (`front.spring.q`).

use bgc_parser::ast;
use bgc_parser::{Diagnostic, Span};

use super::codes;
use super::exprs::{Ctx, POISON, Read};
use super::flatten::Flattener;
use super::names::{did_you_mean, or_list};
use super::scope::{Entry, ScopeId};
use crate::graph::{BondId, ElementId, ElementKind, Expr, Var};

/// By bytes: every bare name in a law or argument is tried here first, and a name's
/// bytes need no UTF-8 check (see `ast::Name::as_bytes`).
fn parse_var(name: &(impl AsRef<[u8]> + ?Sized)) -> Option<Var> {
    match name.as_ref() {
        b"e" => Some(Var::E),
        b"f" => Some(Var::F),
        b"p" => Some(Var::P),
        b"q" => Some(Var::Q),
        _ => None,
    }
}

/// The variables `x.…` offers for an element of `kind`.
pub fn readable_vars(kind: ElementKind) -> &'static [&'static str] {
    use ElementKind::*;
    match kind {
        Zero => &["e"],
        One => &["f"],
        I | De => &["e", "f", "p"],
        C | Df => &["e", "f", "q"],
        TF | GY | MTF | MGY => &[],
        R | Se | Sf | MSe | MSf | MR => &["e", "f"],
    }
}

impl<'a> Flattener<'a> {
    pub fn lower_path(&mut self, segments: &'a [ast::Ident], span: Span, ctx: &mut Ctx) -> Expr {
        let first = &segments[0];
        if segments.len() == 1 {
            if let Some(own) = ctx.own
                && let Some(var) = parse_var(&first.name)
                && !self.names_a_missing_state(own, var, first, ctx.scope)
            {
                self.warn_shadowed(own, var, first, ctx.scope);
                return self.element_var(own, var, span, ctx, true);
            }
            if let Some(entry) = self.scopes[ctx.scope].get(&first.name) {
                return self.lower_local(entry, &first.name, span, ctx);
            }
            match first.name.as_str() {
                "t" => {
                    self.check_read(ctx, span, Read::Time, "time `t`");
                    return Expr::Time;
                }
                "pi" => return Expr::Const(std::f64::consts::PI),
                _ => {}
            }
            let scope = &self.scopes[ctx.scope];
            let candidates = scope.name_list().chain(["t", "pi"]);
            let mut diag = Diagnostic::error(
                codes::UNKNOWN_NAME,
                span,
                format!("unknown name `{}`", first.name),
            );
            if let Some(hint) = did_you_mean(&first.name, candidates) {
                diag = diag.with_hint(hint);
            }
            self.diags.push(diag);
            return POISON;
        }
        self.lower_dotted(segments, span, ctx)
    }

    /// Walk instance names down to the entity the last segment (or the one before
    /// it, for a variable) names.
    fn lower_dotted(&mut self, segments: &'a [ast::Ident], span: Span, ctx: &mut Ctx) -> Expr {
        let mut scope: ScopeId = ctx.scope;
        let shown = segments
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>()
            .join(".");
        for (i, segment) in segments.iter().enumerate() {
            let is_last = i + 1 == segments.len();
            let Some(entry) = self.scopes[scope].get(&segment.name) else {
                let where_ = if i == 0 {
                    String::new()
                } else {
                    format!(" in `{}`", self.scopes[scope].component.name.name)
                };
                let mut diag = Diagnostic::error(
                    codes::UNKNOWN_NAME,
                    segment.span,
                    format!("unknown name `{}`{where_}", segment.name),
                );
                if let Some(hint) = did_you_mean(&segment.name, self.scopes[scope].name_list()) {
                    diag = diag.with_hint(hint);
                }
                self.diags.push(diag);
                return POISON;
            };
            if is_last {
                // A param, input or output of an instance: `front.k`, `front.travel`.
                return self.lower_local(entry, &shown, span, ctx);
            }
            let rest = &segments[i + 1..];
            match entry {
                Entry::Instance(child) => scope = child as usize,
                Entry::Broken => return POISON,
                Entry::Element(_) | Entry::Bond(_) | Entry::Port(_) if rest.len() == 1 => {
                    let var_name = &rest[0].name;
                    let Some(var) = parse_var(var_name) else {
                        return self.bad_var(entry, &shown, var_name, span);
                    };
                    return match entry {
                        Entry::Element(id) => {
                            let own = ctx.own == Some(id);
                            self.element_var(id, var, span, ctx, own)
                        }
                        _ => self.bond_var(entry, var, &shown, span, ctx),
                    };
                }
                other => {
                    self.diags.push(Diagnostic::error(
                        codes::INVALID_SIGNAL,
                        span,
                        format!(
                            "`{}` is {}; `{shown}` names nothing in it",
                            segment.name,
                            other.describe()
                        ),
                    ));
                    return POISON;
                }
            }
        }
        unreachable!("the loop returns at the last segment")
    }

    fn bad_var(&mut self, entry: Entry, shown: &str, var_name: &str, span: Span) -> Expr {
        let options: Vec<&str> = match entry {
            Entry::Element(id) => readable_vars(self.graph.elements[id.index()].kind).to_vec(),
            _ => vec!["e", "f"],
        };
        let mut diag = Diagnostic::error(
            codes::INVALID_SIGNAL,
            span,
            format!("`{shown}`: no variable `{var_name}`"),
        );
        if !options.is_empty() {
            diag = diag.with_hint(format!("expected {}", or_list(&options)));
        }
        self.diags.push(diag);
        POISON
    }

    /// `e`/`f` of a named bond or a port's merged bond.
    fn bond_var(&mut self, entry: Entry, var: Var, shown: &str, span: Span, ctx: &mut Ctx) -> Expr {
        let bond = match entry {
            Entry::Bond(link) => self.links[link as usize].bond,
            Entry::Port(port) => self.ports[port as usize]
                .links
                .first()
                .and_then(|l| self.links[*l].bond),
            _ => None,
        };
        let expr = match (var, bond) {
            (Var::E, Some(b)) => Expr::Effort(b),
            (Var::F, Some(b)) => Expr::Flow(b),
            (Var::E | Var::F, None) => POISON,
            (Var::P | Var::Q, _) => {
                self.diags.push(
                    Diagnostic::error(
                        codes::INVALID_SIGNAL,
                        span,
                        format!("`{shown}`: a bond has no state"),
                    )
                    .with_hint("read the `.p` or `.q` of the storage element instead"),
                );
                return POISON;
            }
        };
        self.check_read(ctx, span, Read::OtherVar, &format!("`{shown}`"));
        expr
    }

    /// `x.e`, `x.f`, `x.p`, `x.q` of an element (`own`: a bare name inside its law).
    fn element_var(
        &mut self,
        id: ElementId,
        var: Var,
        span: Span,
        ctx: &mut Ctx,
        own: bool,
    ) -> Expr {
        let element = &self.graph.elements[id.index()];
        let kind = element.kind;
        let name = element.name.clone();
        let shown = if own {
            var_str(var).to_string()
        } else {
            format!("{}.{}", short(&name), var_str(var))
        };
        let first_bond: Option<BondId> = self.own_bond(id);
        use ElementKind::*;
        let expr = match (kind, var) {
            (TF | GY | MTF | MGY, Var::E | Var::F) => {
                return self.invalid(
                    span,
                    format!(
                        "{} `{name}` has two bonds, so `{shown}` is ambiguous",
                        kind.as_str()
                    ),
                    "name the bond (`b: x -> y;`) and read `b.e` or `b.f`",
                );
            }
            (Zero, Var::F) => {
                return self.invalid(
                    span,
                    format!("the bonds of 0-junction `{name}` carry different flows"),
                    "name one of its bonds (`b: j -> x;`) and read `b.f`",
                );
            }
            (One, Var::E) => {
                return self.invalid(
                    span,
                    format!("the bonds of 1-junction `{name}` carry different efforts"),
                    "name one of its bonds (`b: j -> x;`) and read `b.e`",
                );
            }
            (_, Var::E) => first_bond.map_or(POISON, Expr::Effort),
            (_, Var::F) => first_bond.map_or(POISON, Expr::Flow),
            (I | De, Var::P) | (C | Df, Var::Q) => Expr::State(id),
            (I, Var::Q) => {
                return self.invalid(
                    span,
                    format!("I `{name}` stores momentum `p`, not `q`"),
                    "its flow is `.f` (for a mass, the velocity); its state is `.p`",
                );
            }
            (C, Var::P) => {
                return self.invalid(
                    span,
                    format!("C `{name}` stores displacement `q`, not `p`"),
                    "its effort is `.e` (for a spring, the force); its state is `.q`",
                );
            }
            (_, Var::P | Var::Q) => {
                let state = if kind == De {
                    " (its state is `.p`)"
                } else if kind == Df {
                    " (its state is `.q`)"
                } else {
                    ""
                };
                return self.invalid(
                    span,
                    format!(
                        "{} `{name}` has no state `{}`{state}",
                        kind.noun(),
                        var_str(var)
                    ),
                    "only I, C, De and Df have states",
                );
            }
        };
        // Junction variables are read through their bonds: the bond id differs from
        // `own`'s, so a junction read is always another element's variable.
        let read = if own { Read::OwnVar } else { Read::OtherVar };
        self.check_read(ctx, span, read, &format!("`{shown}`"));
        expr
    }

    /// Whether a bare `p` or `q` in the law or argument of an element without that
    /// state (an Se, an R, …) names a value of the scope instead: the element has no
    /// such variable of its own, so the only reading that means anything is the
    /// value. `Se pump (e = p)` with `param p = 10 [bar]` was refused ("Se `pump`
    /// has no state `p`", after a warning that `p` was that missing state).
    fn names_a_missing_state(
        &self,
        own: ElementId,
        var: Var,
        name: &ast::Ident,
        scope: ScopeId,
    ) -> bool {
        let kind = self.graph.elements[own.index()].kind;
        matches!(var, Var::P | Var::Q)
            && !readable_vars(kind).contains(&var_str(var))
            && matches!(
                self.scopes[scope].get(&name.name),
                Some(Entry::Param(_) | Entry::Input(_) | Entry::Output(_))
            )
    }

    /// A bare `e f p q` in an element's law or argument is its own variable; warn
    /// when a value of the scope has that name, since the user may have meant it.
    fn warn_shadowed(&mut self, own: ElementId, var: Var, name: &ast::Ident, scope: ScopeId) {
        let what = match self.scopes[scope].get(&name.name) {
            Some(Entry::Param(_)) => "parameter",
            Some(Entry::Input(_)) => "input",
            Some(Entry::Output(_)) => "output",
            _ => return,
        };
        let element = short(&self.graph.elements[own.index()].name);
        let var_name = var_str(var);
        let meaning = match var {
            Var::E => "effort",
            Var::F => "flow",
            Var::P | Var::Q => "state",
        };
        self.diags.push(
            Diagnostic::warning(
                codes::SHADOWED_NAME,
                name.span,
                format!(
                    "`{var_name}` here is the {meaning} `{element}.{var_name}`, not the {what} `{var_name}`"
                ),
            )
            .with_note("in an element's law or argument, a bare `e`, `f`, `p` or `q` is the element's own variable")
            .with_hint(format!(
                "rename the {what} (e.g. `{}`) to read it here",
                self.free_name(scope, var_name, what)
            )),
        );
    }

    /// A name to suggest for a value named like an element variable: not `p0`/`q0`
    /// (the initial-state arguments, which a bare `p0` would not read either), and not
    /// one the scope already has: `p_set` for a parameter, `p_in` for an input,
    /// `p_out` for an output, numbered on a clash.
    fn free_name(&self, scope: ScopeId, var_name: &str, what: &str) -> String {
        let suffix = match what {
            "parameter" => "set",
            "input" => "in",
            _ => "out",
        };
        let base = format!("{var_name}_{suffix}");
        let taken = |name: &str| self.scopes[scope].get(name).is_some();
        if !taken(&base) {
            return base;
        }
        (2..)
            .map(|n| format!("{base}{n}"))
            .find(|name| !taken(name))
            .expect("a scope holds finitely many names")
    }

    fn invalid(&mut self, span: Span, message: String, hint: &str) -> Expr {
        self.diags
            .push(Diagnostic::error(codes::INVALID_SIGNAL, span, message).with_hint(hint));
        POISON
    }
}

fn var_str(var: Var) -> &'static str {
    match var {
        Var::E => "e",
        Var::F => "f",
        Var::P => "p",
        Var::Q => "q",
    }
}

fn short(path: &str) -> &str {
    path.rsplit('.').next().unwrap_or(path)
}
