//! Phase two: lowering AST expressions to `graph::Expr` in a scope, with units
//! converted, user functions inlined, and each context's limits enforced (a param
//! reads only constants; a plain R only its own variables).

use std::collections::HashMap;

use bgc_parser::ast::{self, ExprKind};
use bgc_parser::{Diagnostic, Span};

use super::codes;
use super::flatten::Flattener;
use super::imports::ItemRef;
use super::names::did_you_mean;
use super::scope::{Entry, ScopeId};
use super::units;
use crate::graph::{ElementId, ElementKind, Expr, Func};

/// Function calls nested (inlined) deeper than this are refused with a diagnostic.
pub const MAX_INLINE_DEPTH: usize = 128;

/// What an expression may read besides numbers, params and `pi`.
#[derive(Clone, Debug)]
pub enum Limit {
    Any,
    /// Constants only; a violation is reported with `code` as "{what} must be constant".
    Constant {
        code: &'static str,
        what: String,
    },
    /// The own variables of a plain (unmodulated) element, and nothing else variable.
    /// The element's name is looked up only for a message.
    Plain {
        kind: ElementKind,
        element: ElementId,
    },
}

/// Where and under which limits one expression is lowered.
#[derive(Debug)]
pub struct Ctx {
    pub scope: ScopeId,
    /// The element whose law or argument this is: bare `e f p q` are its own.
    pub own: Option<ElementId>,
    pub limit: Limit,
    /// One limit violation per expression is enough.
    reported: bool,
}

impl Ctx {
    pub fn new(scope: ScopeId, own: Option<ElementId>, limit: Limit) -> Ctx {
        Ctx {
            scope,
            own,
            limit,
            reported: false,
        }
    }
}

/// The arguments of an inlined user function.
#[derive(Debug)]
struct FnEnv<'a> {
    module: usize,
    name: &'a str,
    bindings: HashMap<&'a str, Expr>,
    depth: usize,
    /// False for a body checked on its own: the functions it calls are checked on
    /// their own too, so they are not inlined (a chain of N would cost N² and give
    /// the nesting error N times; a body calling another twice, 2^depth).
    inline: bool,
}

/// Something variable an expression reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Read {
    Time,
    Signal,
    OwnVar,
    OtherVar,
}

/// A value used after an error has been reported; the graph is not returned then.
pub const POISON: Expr = Expr::Const(f64::NAN);

impl<'a> Flattener<'a> {
    pub fn lower_expr(&mut self, expr: &'a ast::Expr, ctx: &mut Ctx) -> Expr {
        self.lower(expr, ctx, None)
    }

    fn lower(&mut self, expr: &'a ast::Expr, ctx: &mut Ctx, env: Option<&FnEnv<'a>>) -> Expr {
        match &expr.kind {
            ExprKind::Number { value, unit: None } => Expr::Const(*value),
            ExprKind::Number {
                value,
                unit: Some(unit),
            } => match units::to_si(*value, unit) {
                Ok(value) => Expr::Const(value),
                Err(diag) => {
                    self.diags.push(*diag);
                    POISON
                }
            },
            ExprKind::Path(segments) => match env {
                Some(env) => self.lower_fn_name(segments, expr.span, ctx, env),
                None => self.lower_path(segments, expr.span, ctx),
            },
            ExprKind::Unary { op, operand } => {
                Expr::Unary(*op, Box::new(self.lower(operand, ctx, env)))
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let lhs = self.lower(lhs, ctx, env);
                let rhs = self.lower(rhs, ctx, env);
                Expr::Binary(*op, Box::new(lhs), Box::new(rhs))
            }
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => {
                let cond = self.lower(cond, ctx, env);
                let then = self.lower(then, ctx, env);
                let otherwise = self.lower(otherwise, ctx, env);
                Expr::If(Box::new(cond), Box::new(then), Box::new(otherwise))
            }
            ExprKind::Call { func, args } => self.lower_call(func, args, expr.span, ctx, env),
        }
    }

    /// Report a read the context does not allow (once per expression).
    pub fn check_read(&mut self, ctx: &mut Ctx, span: Span, read: Read, what: &str) {
        if ctx.reported {
            return;
        }
        let diag = match &ctx.limit {
            Limit::Any => return,
            Limit::Constant {
                code,
                what: subject,
            } => Diagnostic::error(
                code,
                span,
                format!("{subject} must be constant, but reads {what}"),
            )
            .with_hint("constants are built from numbers, parameters, `pi` and functions of those"),
            Limit::Plain { .. } if read == Read::OwnVar => return,
            Limit::Plain { kind, element } => {
                let name = &self.graph.elements[element.index()].name;
                let kind_name = kind.as_str();
                let diag = Diagnostic::error(
                    codes::NEEDS_MODULATED_KIND,
                    span,
                    format!("{kind_name} `{name}` is not modulated, but reads {what}"),
                );
                match kind {
                    ElementKind::I | ElementKind::C => diag.with_hint(format!(
                        "{kind_name} has no modulated (M…) form: its law may read only its own variables"
                    )),
                    _ => diag.with_hint(format!("use `M{kind_name}` for an element driven by signals or time")),
                }
            }
        };
        ctx.reported = true;
        self.diags.push(diag);
    }

    /// The body of function `index` of `module` lowered once on its own, each
    /// parameter bound to a placeholder: what a call of it would report about its own
    /// text, for `bgc check` of a function that nothing calls. The functions it calls
    /// are checked for existence and arity, not inlined. It reads no scope (a body
    /// reads only its parameters, `t` and `pi`), so none need exist.
    pub fn check_fn_alone(&mut self, module: usize, index: usize) {
        if self.recursive_fns.contains(&(module, index)) {
            // Reported once for its cycle (R012), and never inlined.
            return;
        }
        let def = self.modules.fn_def(module, index);
        let env = FnEnv {
            module,
            name: &def.name.name,
            bindings: def
                .params
                .iter()
                .map(|p| (p.name.as_str(), POISON))
                .collect(),
            depth: 1,
            inline: false,
        };
        let mut ctx = Ctx::new(0, None, Limit::Any);
        self.lower(&def.body, &mut ctx, Some(&env));
    }

    fn lower_fn_name(
        &mut self,
        segments: &'a [ast::Ident],
        span: Span,
        ctx: &mut Ctx,
        env: &FnEnv<'a>,
    ) -> Expr {
        if let [name] = segments {
            if let Some(value) = env.bindings.get(name.name.as_str()) {
                return value.clone();
            }
            match name.name.as_str() {
                "pi" => return Expr::Const(std::f64::consts::PI),
                "t" => {
                    self.check_read(ctx, span, Read::Time, "time `t`");
                    return Expr::Time;
                }
                _ => {}
            }
        }
        let shown: Vec<&str> = segments.iter().map(|s| s.name.as_str()).collect();
        let mut diag = Diagnostic::error(
            codes::UNKNOWN_NAME,
            span,
            format!(
                "unknown name `{}` in function `{}`",
                shown.join("."),
                env.name
            ),
        )
        .with_note("a function body reads only its own parameters, `t` and `pi`");
        if let Some(hint) = did_you_mean(&shown.join("."), env.bindings.keys().copied()) {
            diag = diag.with_hint(hint);
        }
        self.diags.push(diag);
        POISON
    }

    fn lower_call(
        &mut self,
        func: &'a ast::Ident,
        args: &'a [ast::Expr],
        span: Span,
        ctx: &mut Ctx,
        env: Option<&FnEnv<'a>>,
    ) -> Expr {
        let name = func.name.as_str();
        if name == "noevent" {
            if args.len() != 1 {
                self.push_arity(func, 1, args.len());
                return POISON;
            }
            return Expr::NoEvent(Box::new(self.lower(&args[0], ctx, env)));
        }
        if let Some(builtin) = Func::from_name(name) {
            if args.len() != builtin.arity() {
                self.push_arity(func, builtin.arity(), args.len());
                return POISON;
            }
            let lowered = args.iter().map(|a| self.lower(a, ctx, env)).collect();
            return Expr::Call(builtin, lowered);
        }
        let module = env.map_or_else(|| self.scopes[ctx.scope].module, |env| env.module);
        match self.modules.item(module, name) {
            Some(ItemRef::Fn {
                module: fmodule,
                index,
            }) => {
                if self.recursive_fns.contains(&(fmodule, index)) {
                    return POISON;
                }
                let def = self.modules.fn_def(fmodule, index);
                if args.len() != def.params.len() {
                    self.push_arity(func, def.params.len(), args.len());
                    return POISON;
                }
                if env.is_some_and(|env| !env.inline) {
                    for arg in args {
                        self.lower(arg, ctx, env);
                    }
                    return POISON;
                }
                let depth = env.map_or(0, |env| env.depth) + 1;
                if depth > MAX_INLINE_DEPTH {
                    self.diags.push(Diagnostic::error(
                        codes::NESTING_TOO_DEEP,
                        span,
                        format!(
                            "function calls are nested more than {MAX_INLINE_DEPTH} levels deep"
                        ),
                    ));
                    return POISON;
                }
                let mut bindings = HashMap::new();
                for (param, arg) in def.params.iter().zip(args) {
                    bindings.insert(param.name.as_str(), self.lower(arg, ctx, env));
                }
                let inner = FnEnv {
                    module: fmodule,
                    name: &def.name.name,
                    bindings,
                    depth,
                    inline: true,
                };
                self.lower(&def.body, ctx, Some(&inner))
            }
            Some(ItemRef::Broken) => POISON,
            Some(ItemRef::Component { .. }) => {
                self.diags.push(Diagnostic::error(
                    codes::WRONG_ITEM_KIND,
                    func.span,
                    format!("`{name}` is a capsule or model, not a function"),
                ));
                POISON
            }
            None => {
                let user: Vec<&str> = self.modules.modules[module]
                    .items
                    .iter()
                    .filter(|(_, (item, _))| matches!(item, ItemRef::Fn { .. }))
                    .map(|(n, _)| n.as_str())
                    .collect();
                let candidates = Func::ALL
                    .iter()
                    .map(|f| f.name())
                    .chain(["noevent"])
                    .chain(user);
                let mut diag = Diagnostic::error(
                    codes::UNKNOWN_FUNCTION,
                    func.span,
                    format!("unknown function `{name}`"),
                );
                if let Some(hint) = did_you_mean(name, candidates) {
                    diag = diag.with_hint(hint);
                }
                self.diags.push(diag);
                POISON
            }
        }
    }

    fn push_arity(&mut self, func: &ast::Ident, expected: usize, given: usize) {
        let plural = if expected == 1 { "" } else { "s" };
        let verb = if given == 1 { "was" } else { "were" };
        self.diags.push(Diagnostic::error(
            codes::FUNCTION_ARITY,
            func.span,
            format!(
                "`{}` takes {expected} argument{plural}, but {given} {verb} given",
                func.name
            ),
        ));
    }

    /// A bare name of the current scope that denotes a value.
    /// `name` is shown in messages only, so it is taken as anything printable: an
    /// identifier's `Name` is not turned into a `str` (a UTF-8 check) for each read.
    pub fn lower_local(
        &mut self,
        entry: Entry,
        name: &(impl std::fmt::Display + ?Sized),
        span: Span,
        ctx: &mut Ctx,
    ) -> Expr {
        match entry {
            Entry::Param(id) => Expr::Param(id),
            Entry::Input(id) | Entry::Output(id) => {
                self.check_read(ctx, span, Read::Signal, &format!("the signal `{name}`"));
                Expr::Signal(id)
            }
            Entry::Broken => POISON,
            other => {
                let hint = match other {
                    Entry::Element(_) | Entry::Bond(_) | Entry::Port(_) => {
                        format!("read one of its variables, e.g. `{name}.e` or `{name}.f`")
                    }
                    _ => format!("read one of its outputs, e.g. `{name}.<output>`"),
                };
                self.diags.push(
                    Diagnostic::error(
                        codes::NOT_A_VALUE,
                        span,
                        format!("`{name}` is {}, not a value", other.describe()),
                    )
                    .with_hint(hint),
                );
                POISON
            }
        }
    }
}
