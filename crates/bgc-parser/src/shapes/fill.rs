//! Building a statement from its shape's template and one segment's tokens, in one
//! pass: every node is made afresh with its final spans, and every name is allocated
//! once at its exact length from the segment's text (cloning the template and then
//! overwriting its names allocated each name twice).

use super::Token;
use crate::ast::{
    Arg, BondChain, Decl, DeclExtras, Expr, ExprKind, Ident, Law, Name, PortRef, Segments, Setting,
    SettingValue, Stmt, Unit, UnitFactor,
};
use crate::span::{FileId, Span};

/// One segment: its text, its tokens, and where it starts in the file.
pub(super) struct Fill<'a> {
    pub seg: &'a str,
    pub tokens: &'a [Token],
    pub base: u32,
    pub file: FileId,
}

impl Fill<'_> {
    /// The offset in the segment that a template's span code stands for: `2k` is the
    /// start of token k, `2k + 1` its end (see `encode`).
    fn pos(&self, code: u32) -> u32 {
        // A template only meets segments of its own shape, so of its token count.
        let token = self.tokens[(code / 2) as usize];
        if code.is_multiple_of(2) {
            token.start
        } else {
            token.end
        }
    }

    fn span(&self, code: Span) -> Span {
        Span {
            file: self.file,
            start: self.base + self.pos(code.start),
            end: self.base + self.pos(code.end),
        }
    }

    fn ident(&self, ident: &Ident) -> Ident {
        let (start, end) = (self.pos(ident.span.start), self.pos(ident.span.end));
        Ident {
            name: Name::new(&self.seg[start as usize..end as usize]),
            span: Span {
                file: self.file,
                start: self.base + start,
                end: self.base + end,
            },
        }
    }

    fn idents(&self, idents: &[Ident]) -> Vec<Ident> {
        idents.iter().map(|i| self.ident(i)).collect()
    }

    /// A path's segments; the one-segment case (most paths) built directly.
    fn segments(&self, segments: &[Ident]) -> Segments {
        match segments {
            [one] => Segments::one(self.ident(one)),
            many => self.idents(many).into(),
        }
    }

    fn boxed(&self, expr: &Expr) -> Box<Expr> {
        Box::new(self.expr(expr))
    }

    pub(super) fn expr(&self, expr: &Expr) -> Expr {
        let kind = match &expr.kind {
            ExprKind::Number { value, unit } => ExprKind::Number {
                value: *value,
                unit: unit.as_ref().map(|unit| {
                    Box::new(Unit {
                        factors: unit
                            .factors
                            .iter()
                            .map(|f| UnitFactor {
                                name: self.ident(&f.name),
                                power: f.power,
                            })
                            .collect(),
                        span: self.span(unit.span),
                    })
                }),
            },
            ExprKind::Path(segments) => ExprKind::Path(self.segments(segments)),
            ExprKind::Unary { op, operand } => ExprKind::Unary {
                op: *op,
                operand: self.boxed(operand),
            },
            ExprKind::Binary { op, lhs, rhs } => ExprKind::Binary {
                op: *op,
                lhs: self.boxed(lhs),
                rhs: self.boxed(rhs),
            },
            ExprKind::Call { func, args } => ExprKind::Call {
                func: Box::new(self.ident(func)),
                args: args.iter().map(|a| self.expr(a)).collect(),
            },
            ExprKind::If {
                cond,
                then,
                otherwise,
            } => ExprKind::If {
                cond: self.boxed(cond),
                then: self.boxed(then),
                otherwise: self.boxed(otherwise),
            },
        };
        Expr {
            kind,
            span: self.span(expr.span),
        }
    }

    /// The statement for this segment; a template never carries a doc comment
    /// (`encode` refuses those), and neither does a segment of its shape.
    pub(super) fn stmt(&self, stmt: &Stmt) -> Stmt {
        match stmt {
            Stmt::Port { names, span, .. } => Stmt::Port {
                doc: None,
                names: self.idents(names),
                span: self.span(*span),
            },
            Stmt::Param {
                name, value, span, ..
            } => Stmt::Param {
                doc: None,
                name: self.ident(name),
                value: value.as_ref().map(|v| Box::new(self.expr(v))),
                span: self.span(*span),
            },
            Stmt::Input {
                name,
                default,
                span,
                ..
            } => Stmt::Input {
                doc: None,
                name: self.ident(name),
                default: default.as_ref().map(|v| Box::new(self.expr(v))),
                span: self.span(*span),
            },
            Stmt::Output {
                name, value, span, ..
            } => Stmt::Output {
                doc: None,
                name: self.ident(name),
                value: Box::new(self.expr(value)),
                span: self.span(*span),
            },
            Stmt::Experiment { settings, span } => Stmt::Experiment {
                settings: settings.iter().map(|s| self.setting(s)).collect(),
                span: self.span(*span),
            },
            Stmt::Decl(decl) => Stmt::Decl(Decl {
                kind: self.ident(&decl.kind),
                name: self.ident(&decl.name),
                args: decl
                    .args
                    .iter()
                    .map(|a| Arg {
                        name: self.ident(&a.name),
                        value: self.expr(&a.value),
                        span: self.span(a.span),
                    })
                    .collect(),
                extras: DeclExtras::new(
                    None,
                    decl.laws()
                        .iter()
                        .map(|l| Law {
                            lhs: self.ident(&l.lhs),
                            rhs: self.expr(&l.rhs),
                            span: self.span(l.span),
                        })
                        .collect(),
                ),
                span: self.span(decl.span),
            }),
            Stmt::Bonds(chain) => Stmt::Bonds(BondChain {
                name: chain.name.as_ref().map(|n| self.ident(n)),
                ends: chain
                    .ends
                    .iter()
                    .map(|end| PortRef {
                        segments: self.segments(&end.segments),
                    })
                    .collect(),
                span: self.span(chain.span),
            }),
        }
    }

    fn setting(&self, setting: &Setting) -> Setting {
        Setting {
            name: self.ident(&setting.name),
            value: match &setting.value {
                SettingValue::Expr(expr) => SettingValue::Expr(self.expr(expr)),
                // `encode` refuses string settings; kept whole for completeness.
                SettingValue::Str { value, span } => SettingValue::Str {
                    value: value.clone(),
                    span: self.span(*span),
                },
            },
            span: self.span(setting.span),
        }
    }
}
