//! Lowering the statements of a model or capsule body.

use pest::iterators::Pair;

use super::{Ctx, children, expr::lower_expr};
use crate::ast::{Arg, BondChain, Decl, DeclExtras, Law, PortRef, Setting, SettingValue, Stmt};
use crate::diag::Diagnostic;
use crate::grammar::Rule;

pub(super) fn lower_stmt(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Stmt, Diagnostic> {
    let span = ctx.span(&pair);
    let rule = pair.as_rule();
    // Experiments carry no doc in the AST, so their comments are not looked up.
    let doc = if rule == Rule::experiment {
        None
    } else {
        ctx.doc(&pair)
    };
    let stmt = match rule {
        Rule::port_stmt => Stmt::Port {
            doc,
            names: children(pair).map(|p| ctx.ident(&p)).collect(),
            span,
        },
        Rule::param_stmt => {
            let (name, value) = name_and_optional_expr(pair, ctx)?;
            Stmt::Param {
                doc,
                name,
                value: value.map(Box::new),
                span,
            }
        }
        Rule::input_stmt => {
            let (name, default) = name_and_optional_expr(pair, ctx)?;
            Stmt::Input {
                doc,
                name,
                default: default.map(Box::new),
                span,
            }
        }
        Rule::output_stmt => {
            let (name, value) = name_and_optional_expr(pair, ctx)?;
            let value = value.expect("grammar: an output has a value");
            Stmt::Output {
                doc,
                name,
                value: Box::new(value),
                span,
            }
        }
        Rule::experiment => {
            let settings = children(pair)
                .map(|p| lower_setting(p, ctx))
                .collect::<Result<_, _>>()?;
            Stmt::Experiment { settings, span }
        }
        Rule::decl => Stmt::Decl(lower_decl(pair, doc, ctx)?),
        Rule::bonds => Stmt::Bonds(lower_bonds(pair, ctx)),
        rule => unreachable!("grammar yields {rule:?} as a statement"),
    };
    Ok(stmt)
}

/// `param x = e;`, `input u;`, `output y = e;`: a name, then an expression or nothing.
fn name_and_optional_expr(
    pair: Pair<'_, Rule>,
    ctx: &Ctx<'_>,
) -> Result<(crate::ast::Ident, Option<crate::ast::Expr>), Diagnostic> {
    let mut parts = children(pair);
    let name = ctx.ident(&parts.next().expect("grammar: the statement has a name"));
    let value = parts.next().map(|p| lower_expr(p, ctx)).transpose()?;
    Ok((name, value))
}

fn lower_setting(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Setting, Diagnostic> {
    let span = ctx.span(&pair);
    let mut parts = children(pair);
    let name = ctx.ident(&parts.next().expect("grammar: a setting has a name"));
    let value_pair = parts.next().expect("grammar: a setting has a value");
    let value = match value_pair.as_rule() {
        Rule::string => {
            let value_span = ctx.span(&value_pair);
            let body = value_pair
                .into_inner()
                .next()
                .expect("grammar: a string has a body");
            SettingValue::Str {
                value: body.as_str().to_string(),
                span: value_span,
            }
        }
        _ => SettingValue::Expr(lower_expr(value_pair, ctx)?),
    };
    Ok(Setting { name, value, span })
}

fn lower_decl(
    pair: Pair<'_, Rule>,
    doc: Option<String>,
    ctx: &Ctx<'_>,
) -> Result<Decl, Diagnostic> {
    let span = ctx.span(&pair);
    let mut parts = children(pair);
    let kind = ctx.ident(&parts.next().expect("grammar: a declaration has a kind"));
    let name = ctx.ident(&parts.next().expect("grammar: a declaration has a name"));
    let mut args = Vec::new();
    let mut laws = Vec::new();
    for part in parts {
        match part.as_rule() {
            Rule::decl_args => {
                for arg in children(part) {
                    let (name, value, span) = assignment(arg, ctx)?;
                    args.push(Arg { name, value, span });
                }
            }
            Rule::decl_laws => {
                for law in children(part) {
                    let (lhs, rhs, span) = assignment(law, ctx)?;
                    laws.push(Law { lhs, rhs, span });
                }
            }
            rule => unreachable!("grammar yields {rule:?} in a declaration"),
        }
    }
    Ok(Decl {
        kind,
        name,
        args: args.into_boxed_slice(),
        extras: DeclExtras::new(doc, laws),
        span,
    })
}

/// `name = expr` (an argument or a law).
fn assignment(
    pair: Pair<'_, Rule>,
    ctx: &Ctx<'_>,
) -> Result<(crate::ast::Ident, crate::ast::Expr, crate::span::Span), Diagnostic> {
    let span = ctx.span(&pair);
    let mut parts = children(pair);
    let name = ctx.ident(&parts.next().expect("grammar: an assignment has a name"));
    let value = lower_expr(
        parts.next().expect("grammar: an assignment has a value"),
        ctx,
    )?;
    Ok((name, value, span))
}

fn lower_bonds(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> BondChain {
    let span = ctx.span(&pair);
    let mut name = None;
    let mut ends = Vec::new();
    for part in children(pair) {
        match part.as_rule() {
            Rule::ident => name = Some(ctx.ident(&part)),
            Rule::port_ref => {
                let segments = part.into_inner().map(|p| ctx.ident(&p)).collect();
                ends.push(PortRef { segments });
            }
            rule => unreachable!("grammar yields {rule:?} in a bond chain"),
        }
    }
    BondChain { name, ends, span }
}
