//! Lowering expressions (with pest's `PrattParser`) and units.
//!
//! Precedence, loosest first: `if c then a else b` (prefix), `or`, `and`, `not`
//! (prefix), comparisons, `+ -`, `* /`, unary `-`, `^` (right-associative). So `-x^2`
//! is `-(x^2)`, `2^-1` is `2^(-1)` and `2^3^2` is `2^9`. Comparisons associate to the
//! left like the arithmetic operators.
//!
//! Units: `[a*b/c*d]` is a·b·d/c, that is `/` negates the power of the one factor
//! right after it (as in `[N*s/m]`, `[m/s^2]`); `[m/s/s]` is m·s⁻².

use std::sync::LazyLock;

use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};

use super::{Ctx, children};
use crate::ast::{BinOp, Expr, ExprKind, Ident, UnOp, Unit, UnitFactor};
use crate::codes;
use crate::diag::Diagnostic;
use crate::grammar::Rule;
use crate::span::Span;

static PRATT: LazyLock<PrattParser<Rule>> = LazyLock::new(|| {
    PrattParser::new()
        .op(Op::prefix(Rule::if_head))
        .op(Op::infix(Rule::or, Assoc::Left))
        .op(Op::infix(Rule::and, Assoc::Left))
        .op(Op::prefix(Rule::not))
        .op(Op::infix(Rule::lt, Assoc::Left)
            | Op::infix(Rule::le, Assoc::Left)
            | Op::infix(Rule::gt, Assoc::Left)
            | Op::infix(Rule::ge, Assoc::Left)
            | Op::infix(Rule::eq, Assoc::Left)
            | Op::infix(Rule::ne, Assoc::Left))
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
        .op(Op::prefix(Rule::neg))
        .op(Op::infix(Rule::pow, Assoc::Right))
});

/// An expression with the depth of its tree, checked against [`codes::MAX_EXPR_DEPTH`].
struct Lowered {
    expr: Expr,
    depth: usize,
}

/// Lowers an `expr` pair.
pub(super) fn lower_expr(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Expr, Diagnostic> {
    lower(pair, ctx).map(|lowered| lowered.expr)
}

fn lower(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Lowered, Diagnostic> {
    PRATT
        .map_primary(|primary| lower_primary(primary, ctx))
        .map_prefix(|op, operand| lower_prefix(op, operand, ctx))
        .map_infix(|lhs, op, rhs| {
            let (lhs, rhs) = (lhs?, rhs?);
            let op = match op.as_rule() {
                Rule::or => BinOp::Or,
                Rule::and => BinOp::And,
                Rule::lt => BinOp::Lt,
                Rule::le => BinOp::Le,
                Rule::gt => BinOp::Gt,
                Rule::ge => BinOp::Ge,
                Rule::eq => BinOp::Eq,
                Rule::ne => BinOp::Ne,
                Rule::add => BinOp::Add,
                Rule::sub => BinOp::Sub,
                Rule::mul => BinOp::Mul,
                Rule::div => BinOp::Div,
                Rule::pow => BinOp::Pow,
                rule => unreachable!("grammar yields {rule:?} as an infix operator"),
            };
            let span = lhs.expr.span.to(rhs.expr.span);
            let depth = 1 + lhs.depth.max(rhs.depth);
            let kind = ExprKind::Binary {
                op,
                lhs: Box::new(lhs.expr),
                rhs: Box::new(rhs.expr),
            };
            node(kind, span, depth)
        })
        .parse(pair.into_inner())
}

fn node(kind: ExprKind, span: Span, depth: usize) -> Result<Lowered, Diagnostic> {
    if depth > codes::MAX_EXPR_DEPTH {
        return Err(Diagnostic::error(
            codes::EXPR_TOO_DEEP,
            span,
            format!(
                "expression too deeply nested: its operator tree exceeds {} levels",
                codes::MAX_EXPR_DEPTH
            ),
        )
        .with_hint("split long operator chains with intermediate `param`s, `output`s or `fn`s"));
    }
    Ok(Lowered {
        expr: Expr { kind, span },
        depth,
    })
}

/// `operand` is still a `Result` so that an error in an `if` condition, which comes
/// first in the text, is reported before one in its `else` branch.
fn lower_prefix(
    op: Pair<'_, Rule>,
    operand: Result<Lowered, Diagnostic>,
    ctx: &Ctx<'_>,
) -> Result<Lowered, Diagnostic> {
    let op_span = ctx.span(&op);
    match op.as_rule() {
        Rule::neg | Rule::not => {
            let operand = operand?;
            let span = op_span.to(operand.expr.span);
            let op = if op.as_rule() == Rule::neg {
                UnOp::Neg
            } else {
                UnOp::Not
            };
            let kind = ExprKind::Unary {
                op,
                operand: Box::new(operand.expr),
            };
            node(kind, span, operand.depth + 1)
        }
        Rule::if_head => {
            let mut parts = children(op);
            let cond = lower(parts.next().expect("grammar: `if` has a condition"), ctx)?;
            let then = lower(
                parts.next().expect("grammar: `if` has a `then` branch"),
                ctx,
            )?;
            let operand = operand?;
            let span = op_span.to(operand.expr.span);
            let depth = 1 + cond.depth.max(then.depth).max(operand.depth);
            let kind = ExprKind::If {
                cond: Box::new(cond.expr),
                then: Box::new(then.expr),
                otherwise: Box::new(operand.expr),
            };
            node(kind, span, depth)
        }
        rule => unreachable!("grammar yields {rule:?} as a prefix operator"),
    }
}

fn lower_primary(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Lowered, Diagnostic> {
    let span = ctx.span(&pair);
    match pair.as_rule() {
        Rule::quantity => {
            let mut parts = children(pair);
            let number = parts
                .next()
                .expect("grammar: a quantity starts with a number");
            let value = lower_number(&number, ctx)?;
            let unit = parts
                .next()
                .map(|unit| lower_unit(unit, ctx).map(Box::new))
                .transpose()?;
            node(ExprKind::Number { value, unit }, span, 1)
        }
        Rule::path => {
            let segments = pair.into_inner().map(|p| ctx.ident(&p)).collect();
            node(ExprKind::Path(segments), span, 1)
        }
        Rule::call => {
            let mut parts = children(pair);
            let func = ctx.ident(&parts.next().expect("grammar: a call names its function"));
            let mut depth = 0;
            let mut args = Vec::new();
            for arg in parts {
                let arg = lower(arg, ctx)?;
                depth = depth.max(arg.depth);
                args.push(arg.expr);
            }
            node(
                ExprKind::Call {
                    func: Box::new(func),
                    args: args.into_boxed_slice(),
                },
                span,
                depth + 1,
            )
        }
        Rule::paren => {
            // The parentheses widen the span but add no node.
            let inner = children(pair)
                .next()
                .expect("grammar: parentheses hold an expression");
            let mut lowered = lower(inner, ctx)?;
            lowered.expr.span = span;
            Ok(lowered)
        }
        rule => unreachable!("grammar yields {rule:?} as a primary expression"),
    }
}

fn lower_number(pair: &Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<f64, Diagnostic> {
    let text = pair.as_str();
    match text.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(Diagnostic::error(
            codes::NUMBER_OUT_OF_RANGE,
            ctx.span(pair),
            format!("number `{text}` is too large for a 64-bit float"),
        )
        .with_hint("the largest finite value is about 1.8e308")),
    }
}

fn lower_unit(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Unit, Diagnostic> {
    let span = ctx.span(&pair);
    let mut factors = Vec::new();
    let mut divide = false;
    for part in children(pair) {
        match part.as_rule() {
            Rule::unit_mul => divide = false,
            Rule::unit_div => divide = true,
            Rule::unit_factor => {
                factors.push(lower_unit_factor(part, divide, ctx)?);
                divide = false;
            }
            rule => unreachable!("grammar yields {rule:?} in a unit"),
        }
    }
    Ok(Unit { factors, span })
}

fn lower_unit_factor(
    pair: Pair<'_, Rule>,
    divide: bool,
    ctx: &Ctx<'_>,
) -> Result<UnitFactor, Diagnostic> {
    let span = ctx.span(&pair);
    let mut parts = pair.into_inner();
    let name: Ident = ctx.ident(&parts.next().expect("grammar: a unit factor has a name"));
    let power = match parts.next() {
        Some(power) => power.as_str().parse::<i32>().ok(),
        None => Some(1),
    };
    let power = power.and_then(|p| if divide { p.checked_neg() } else { Some(p) });
    let Some(power) = power else {
        return Err(Diagnostic::error(
            codes::UNIT_POWER_OUT_OF_RANGE,
            span,
            format!(
                "the power of unit `{}` does not fit in a 32-bit integer",
                name.name
            ),
        ));
    };
    Ok(UnitFactor { name, power })
}
