//! Lowering pest's parse tree into the owned, spanned [`ast`](crate::ast): items here,
//! statements in `lower/stmt.rs`, expressions and units in `lower/expr.rs`.
//!
//! This is the only module (with `grammar.rs`) that sees `Rule` and `Pair`. The grammar
//! already guarantees the shape of every pair, so a shape mismatch here is a bug in
//! this crate and panics; a user's mistake that the grammar accepts (a number out of
//! range, an over-long operator chain) becomes a diagnostic.

mod expr;
mod stmt;

use pest::iterators::Pair;

use crate::ast::{Body, Component, File, FnDef, Ident, Item, Name, Stmt, Use};
use crate::diag::Diagnostic;
use crate::docs::Docs;
use crate::grammar::{self, Rule};
use crate::span::{FileId, Span};
use crate::split::PieceKind;

/// What every lowering function needs: where the text came from, and its doc comments.
#[derive(Debug)]
pub(crate) struct Ctx<'a> {
    pub file: FileId,
    pub docs: &'a Docs<'a>,
    /// Where the parsed text starts in the file: a piece's pairs count from its start.
    pub offset: usize,
}

impl Ctx<'_> {
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let span = pair.as_span();
        Span::new(
            self.file,
            self.offset + span.start(),
            self.offset + span.end(),
        )
    }

    fn ident(&self, pair: &Pair<'_, Rule>) -> Ident {
        Ident {
            name: Name::new(pair.as_str()),
            span: self.span(pair),
        }
    }

    /// The `///` comment just before `pair`, if any.
    fn doc(&self, pair: &Pair<'_, Rule>) -> Option<String> {
        self.docs.before(self.offset + pair.as_span().start())
    }
}

/// Lowers the pair of the `file` rule.
pub(crate) fn lower_file(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<File, Diagnostic> {
    let span = ctx.span(&pair);
    let mut items = Vec::new();
    for item in pair.into_inner() {
        items.extend(lower_item(item, ctx)?);
    }
    Ok(File { items, span })
}

/// The children of `pair` that carry meaning: keywords are dropped (punctuation is
/// silent in the grammar the tree comes from).
fn children<'i>(pair: Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> {
    pair.into_inner().filter(|p| !is_token(p.as_rule()))
}

fn is_token(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::kw_use
            | Rule::kw_fn
            | Rule::kw_model
            | Rule::kw_capsule
            | Rule::kw_port
            | Rule::kw_param
            | Rule::kw_input
            | Rule::kw_output
            | Rule::kw_experiment
            | Rule::kw_if
            | Rule::kw_then
            | Rule::kw_else
    )
}

/// A piece of a file (see `split.rs`), lowered on its own.
#[derive(Debug)]
pub(crate) enum PieceAst {
    Items(Vec<Item>),
    /// A component's head: all of it but its body and its end.
    Head(Component),
    Stmts(Vec<Stmt>),
    /// A component's `}`: where the component ends.
    Tail(usize),
}

/// Parses and lowers one piece of `text`, at `ctx.offset`. `None` if it does not
/// parse or lower; the caller then parses the whole file for the exact diagnostic.
pub(crate) fn lower_piece(kind: PieceKind, text: &str, ctx: &Ctx<'_>) -> Option<PieceAst> {
    let pair = grammar::parse_piece(kind, text)?;
    let inner = pair.into_inner();
    Some(match kind {
        PieceKind::Items => {
            let mut items = Vec::new();
            for item in inner {
                match lower_item(item, ctx) {
                    Ok(Some(item)) => items.push(item),
                    Ok(None) => {}
                    Err(_) => return None,
                }
            }
            PieceAst::Items(items)
        }
        PieceKind::Head => {
            let mut parts = inner.filter(|p| p.as_rule() != Rule::EOI);
            let keyword = parts
                .next()
                .expect("grammar: a head starts with its keyword");
            let start = ctx.span(&keyword).start as usize;
            let doc = ctx.doc(&keyword);
            let name = ctx.ident(&parts.next().expect("grammar: a component has a name"));
            PieceAst::Head(Component {
                doc,
                is_capsule: keyword.as_rule() == Rule::kw_capsule,
                name,
                body: Body::default(),
                span: Span::new(ctx.file, start, start),
            })
        }
        PieceKind::Stmts => {
            let stmts = inner
                .filter(|p| p.as_rule() != Rule::EOI)
                .map(|p| stmt::lower_stmt(p, ctx))
                .collect::<Result<_, _>>()
                .ok()?;
            PieceAst::Stmts(stmts)
        }
        PieceKind::Tail => PieceAst::Tail(ctx.offset + 1),
    })
}

/// Lowers one pair of the `item` rule (`None` for the end of input).
fn lower_item(item: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Option<Item>, Diagnostic> {
    Ok(Some(match item.as_rule() {
        Rule::use_item => Item::Use(lower_use(item, ctx)),
        Rule::fn_item => Item::Fn(lower_fn(item, ctx)?),
        Rule::component => Item::Component(lower_component(item, ctx)?),
        Rule::EOI => return Ok(None),
        rule => unreachable!("grammar yields {rule:?} as an item"),
    }))
}

fn lower_use(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Use {
    let span = ctx.span(&pair);
    let mut parts = children(pair);
    let module_pair = parts.next().expect("grammar: `use` has a module path");
    let module = children(module_pair).map(|p| ctx.ident(&p)).collect();
    let names_pair = parts.next().expect("grammar: `use` names an item");
    let names = match names_pair.as_rule() {
        Rule::use_list => children(names_pair).map(|p| ctx.ident(&p)).collect(),
        _ => vec![ctx.ident(&names_pair)],
    };
    Use {
        module,
        names,
        span,
    }
}

fn lower_fn(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<FnDef, Diagnostic> {
    let span = ctx.span(&pair);
    let doc = ctx.doc(&pair);
    let mut parts = children(pair);
    let name = ctx.ident(&parts.next().expect("grammar: `fn` has a name"));
    let params_pair = parts.next().expect("grammar: `fn` has parameters");
    let params = children(params_pair).map(|p| ctx.ident(&p)).collect();
    let body = expr::lower_expr(parts.next().expect("grammar: `fn` has a body"), ctx)?;
    Ok(FnDef {
        doc,
        name,
        params,
        body,
        span,
    })
}

fn lower_component(pair: Pair<'_, Rule>, ctx: &Ctx<'_>) -> Result<Component, Diagnostic> {
    let span = ctx.span(&pair);
    let doc = ctx.doc(&pair);
    let mut inner = pair.into_inner();
    let keyword = inner
        .next()
        .expect("grammar: a component starts with its keyword");
    let is_capsule = keyword.as_rule() == Rule::kw_capsule;
    let mut parts = inner.filter(|p| !is_token(p.as_rule()));
    let name = ctx.ident(&parts.next().expect("grammar: a component has a name"));
    let body = parts
        .map(|p| stmt::lower_stmt(p, ctx))
        .collect::<Result<Vec<_>, _>>()?
        .into();
    Ok(Component {
        doc,
        is_capsule,
        name,
        body,
        span,
    })
}
