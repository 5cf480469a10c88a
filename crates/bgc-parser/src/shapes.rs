//! Parsing each distinct statement *shape* once: big models repeat a few statements
//! (`1 v17;`, `I m17 (m = m);`, `v16 -> s17 -> v17;`) thousands of times with only
//! the names changed, and pest costs the same on every copy.
//!
//! A run of statements (a `Stmts` piece, see `split.rs`) is cut at every `;` outside
//! brackets, braces and parentheses, and each segment is lexed. Its shape is the token
//! sequence with each identifier replaced by a placeholder; keywords, numbers,
//! punctuation and whether a token follows whitespace are kept as written. Two texts of
//! the same shape differ only inside identifiers, which the grammar treats alike (it
//! only ever asks whether a word is a keyword), so they parse to the same tree. The
//! first segment of a shape is parsed by pest and lowered as usual, and its statements
//! are kept with every span turned into "start or end of token k"; every later one is
//! that template with spans and names read off its own tokens.
//!
//! Anything the lexer is not sure of (comments, which carry doc comments by position;
//! strings; non-ASCII text; long segments) goes through pest, and so does a template
//! whose spans do not all fall on token boundaries.

mod fill;
mod key_hash;

use std::collections::HashMap;

use fill::Fill;
use key_hash::KeyHash;

use crate::ast::{Expr, ExprKind, Ident, Setting, SettingValue, Stmt};
use crate::classes;
use crate::lower::{self, Ctx, PieceAst};
use crate::span::Span;
use crate::split::PieceKind;

/// Longer segments are rare and unlikely to repeat: they skip the cache.
const MAX_SEGMENT: usize = 256;
/// A file whose statements never repeat stops filling the cache here.
const MAX_SHAPES: usize = 4096;

/// The templates seen so far on one thread, by shape.
#[derive(Default)]
pub(crate) struct ShapeCache {
    templates: HashMap<Box<[u8]>, Vec<Stmt>, KeyHash>,
    /// Segments built from a template (read by the tests).
    pub(crate) hits: usize,
}

/// One token of a segment, relative to the segment's start.
#[derive(Clone, Copy, Debug)]
struct Token {
    start: u32,
    end: u32,
}

/// The statements of `text` (a `Stmts` piece at `ctx.offset`), or `None` if some part
/// does not parse or lower.
pub(crate) fn lower_stmts(text: &str, ctx: &Ctx<'_>, cache: &mut ShapeCache) -> Option<Vec<Stmt>> {
    // Nearly every statement ends in `;` (one with laws holds one or more): room for
    // that many, so the run is rarely regrown (each regrowth copies every statement so
    // far) and, kept as it is in the body, wastes little.
    let semicolons = text.bytes().filter(|&b| b == b';').count();
    let mut out = Vec::with_capacity(semicolons + 1);
    let mut lexer = Lexer::default();
    // Segments that cannot be cached since the last one that could: parsed together.
    let mut run_start: Option<usize> = None;
    let mut start = 0;
    while start < text.len() {
        let (end, simple) = lexer.segment(text, start);
        let cacheable = simple && end - start <= MAX_SEGMENT;
        // One hash per segment: the template, if its shape is known.
        let template = if cacheable {
            cache.templates.get(lexer.key.as_slice())
        } else {
            None
        };
        if template.is_some() || (cacheable && cache.templates.len() < MAX_SHAPES) {
            if let Some(from) = run_start.take() {
                out.extend(parse(text, from..start, ctx)?);
            }
            if let Some(template) = template {
                cache.hits += 1;
                let fill = Fill {
                    seg: &text[start..end],
                    tokens: &lexer.tokens,
                    base: (ctx.offset + start) as u32,
                    file: ctx.file,
                };
                out.extend(template.iter().map(|stmt| fill.stmt(stmt)));
            } else {
                // A new shape: pest parses it alone, and it becomes the template.
                let stmts = parse(text, start..end, ctx)?;
                let base = (ctx.offset + start) as u32;
                if let Some(template) = encode(&stmts, &text[start..end], &lexer.tokens, base) {
                    cache
                        .templates
                        .insert(lexer.key.as_slice().into(), template);
                }
                out.extend(stmts);
            }
        } else {
            run_start.get_or_insert(start);
        }
        start = end;
    }
    if let Some(from) = run_start {
        out.extend(parse(text, from..text.len(), ctx)?);
    }
    Some(out)
}

/// `text[range]` parsed by pest and lowered.
fn parse(text: &str, range: std::ops::Range<usize>, ctx: &Ctx<'_>) -> Option<Vec<Stmt>> {
    let run_ctx = Ctx {
        file: ctx.file,
        docs: ctx.docs,
        offset: ctx.offset + range.start,
    };
    match lower::lower_piece(PieceKind::Stmts, &text[range], &run_ctx)? {
        PieceAst::Stmts(stmts) => Some(stmts),
        _ => None,
    }
}

/// `stmts` (parsed from `seg`, which starts at file offset `base`) with each span
/// boundary written as `2k` (start of token k) or `2k + 1` (its end); `None` if some
/// boundary is not on a token, a name is not its span's text, or a doc is attached.
fn encode(stmts: &[Stmt], seg: &str, tokens: &[Token], base: u32) -> Option<Vec<Stmt>> {
    let code = |pos: u32| -> Option<u32> {
        let rel = pos.checked_sub(base)?;
        let k = tokens.partition_point(|t| t.end < rel);
        let token = tokens.get(k)?;
        if token.start == rel {
            Some(2 * k as u32)
        } else if token.end == rel {
            Some(2 * k as u32 + 1)
        } else {
            None
        }
    };
    let mut ok = true;
    let mut template = stmts.to_vec();
    for stmt in &mut template {
        ok &= stmt_doc(stmt).is_none();
        walk_stmt(stmt, &mut |span, name| {
            let (Some(start), Some(end)) = (code(span.start), code(span.end)) else {
                ok = false;
                return;
            };
            if let Some(name) = name
                && seg.get(
                    span.start.wrapping_sub(base) as usize..span.end.wrapping_sub(base) as usize,
                ) != Some(name)
            {
                ok = false;
            }
            span.start = start;
            span.end = end;
        });
    }
    ok.then_some(template)
}

fn stmt_doc(stmt: &Stmt) -> Option<&String> {
    match stmt {
        Stmt::Port { doc, .. }
        | Stmt::Param { doc, .. }
        | Stmt::Input { doc, .. }
        | Stmt::Output { doc, .. } => doc.as_ref(),
        Stmt::Decl(decl) => decl.doc(),
        Stmt::Experiment { .. } | Stmt::Bonds(_) => None,
    }
}

/// Calls `f` on every span of `stmt`, with the name when the span is an identifier's.
/// A string setting cannot be rebuilt from tokens; its span is handed over with an
/// empty name so that `encode` rejects it (no identifier's text is empty).
fn walk_stmt(stmt: &mut Stmt, f: &mut impl FnMut(&mut Span, Option<&str>)) {
    match stmt {
        Stmt::Port { names, span, .. } => {
            names.iter_mut().for_each(|n| ident(n, f));
            f(span, None);
        }
        Stmt::Param {
            name, value, span, ..
        }
        | Stmt::Input {
            name,
            default: value,
            span,
            ..
        } => {
            ident(name, f);
            if let Some(value) = value {
                walk_expr(value, f);
            }
            f(span, None);
        }
        Stmt::Output {
            name, value, span, ..
        } => {
            ident(name, f);
            walk_expr(value, f);
            f(span, None);
        }
        Stmt::Experiment { settings, span } => {
            for Setting { name, value, span } in settings {
                ident(name, f);
                match value {
                    SettingValue::Expr(expr) => walk_expr(expr, f),
                    SettingValue::Str { span, .. } => f(span, Some("")),
                }
                f(span, None);
            }
            f(span, None);
        }
        Stmt::Decl(decl) => {
            ident(&mut decl.kind, f);
            ident(&mut decl.name, f);
            for arg in &mut decl.args {
                ident(&mut arg.name, f);
                walk_expr(&mut arg.value, f);
                f(&mut arg.span, None);
            }
            let laws = decl.extras.iter_mut().flat_map(|extras| &mut extras.laws);
            for law in laws {
                ident(&mut law.lhs, f);
                walk_expr(&mut law.rhs, f);
                f(&mut law.span, None);
            }
            f(&mut decl.span, None);
        }
        Stmt::Bonds(chain) => {
            if let Some(name) = &mut chain.name {
                ident(name, f);
            }
            for end in &mut chain.ends {
                end.segments.iter_mut().for_each(|s| ident(s, f));
            }
            f(&mut chain.span, None);
        }
    }
}

fn ident(ident: &mut Ident, f: &mut impl FnMut(&mut Span, Option<&str>)) {
    f(&mut ident.span, Some(ident.name.as_str()));
}

fn walk_expr(expr: &mut Expr, f: &mut impl FnMut(&mut Span, Option<&str>)) {
    match &mut expr.kind {
        ExprKind::Number { unit, .. } => {
            if let Some(unit) = unit {
                unit.factors.iter_mut().for_each(|u| ident(&mut u.name, f));
                f(&mut unit.span, None);
            }
        }
        ExprKind::Path(segments) => segments.iter_mut().for_each(|s| ident(s, f)),
        ExprKind::Unary { operand, .. } => walk_expr(operand, f),
        ExprKind::Binary { lhs, rhs, .. } => {
            walk_expr(lhs, f);
            walk_expr(rhs, f);
        }
        ExprKind::Call { func, args } => {
            ident(func, f);
            args.iter_mut().for_each(|a| walk_expr(a, f));
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            walk_expr(cond, f);
            walk_expr(then, f);
            walk_expr(otherwise, f);
        }
    }
    f(&mut expr.span, None);
}

/// Whether `word` is one of the words `grammar.pest`'s `keyword` rule matches: kept
/// literally in a shape, since a keyword where a name could stand changes the parse.
/// A `match` (by length, then bytes) rather than a scan of a list: it runs per word.
fn is_keyword(word: &[u8]) -> bool {
    matches!(
        word,
        b"and"
            | b"capsule"
            | b"else"
            | b"experiment"
            | b"fn"
            | b"if"
            | b"input"
            | b"model"
            | b"not"
            | b"or"
            | b"output"
            | b"param"
            | b"port"
            | b"then"
            | b"use"
    )
}

/// In a shape key: an identifier, the end of a token, whitespace before a token.
const KEY_IDENT: u8 = 0x01;
const KEY_END: u8 = 0x00;
const KEY_SPACE: u8 = b' ';

/// The lexer's buffers, reused from one segment to the next.
#[derive(Default)]
struct Lexer {
    key: Vec<u8>,
    tokens: Vec<Token>,
}

impl Lexer {
    /// Lexes the segment starting at `start`: up to just after the next `;` outside
    /// all brackets, or the end of `text`. Returns its end and whether it is simple
    /// enough to cache; if so `key` and `tokens` describe it.
    fn segment(&mut self, text: &str, start: usize) -> (usize, bool) {
        self.key.clear();
        self.tokens.clear();
        let bytes = text.as_bytes();
        let mut simple = true;
        let mut depth = 0usize;
        let mut space = false;
        let mut i = start;
        while i < bytes.len() {
            let b = bytes[i];
            let from = i;
            match b {
                b' ' | b'\t' | b'\r' | b'\n' => {
                    space = true;
                    i += 1;
                    continue;
                }
                // Comments and strings are skipped as `split.rs` skips them; the
                // segment then goes to pest.
                b'/' if bytes.get(i + 1) == Some(&b'/') => {
                    simple = false;
                    i = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
                    continue;
                }
                b'/' if bytes.get(i + 1) == Some(&b'*') => {
                    simple = false;
                    i = text[i + 2..]
                        .find("*/")
                        .map_or(bytes.len(), |n| i + 2 + n + 2);
                    continue;
                }
                b'"' => {
                    simple = false;
                    let rest = &bytes[i + 1..];
                    i += 1 + rest
                        .iter()
                        .position(|&c| c == b'"' || c == b'\n')
                        .map_or(rest.len(), |n| n + 1);
                    continue;
                }
                _ if b.is_ascii_alphabetic() || b == b'_' => {
                    i = classes::word_end(bytes, i);
                }
                _ if b.is_ascii_digit() => i = number_end(bytes, i),
                _ if b.is_ascii_graphic() => {
                    i += 1;
                    match b {
                        b'(' | b'[' | b'{' => depth += 1,
                        b')' | b']' | b'}' => depth = depth.saturating_sub(1),
                        _ => {}
                    }
                }
                // Non-ASCII text (a byte-order mark is whitespace to the grammar) and
                // control characters: left to pest.
                _ => {
                    simple = false;
                    i += 1;
                    continue;
                }
            }
            if simple {
                self.push(&bytes[from..i], from - start, i - start, space);
            }
            space = false;
            if b == b';' && depth == 0 {
                break;
            }
        }
        (i, simple)
    }

    fn push(&mut self, token: &[u8], start: usize, end: usize, space: bool) {
        if space && !self.tokens.is_empty() {
            self.key.push(KEY_SPACE);
        }
        let is_word = token[0].is_ascii_alphabetic() || token[0] == b'_';
        if is_word && !is_keyword(token) {
            self.key.push(KEY_IDENT);
        } else {
            self.key.extend_from_slice(token);
        }
        self.key.push(KEY_END);
        self.tokens.push(Token {
            start: start as u32,
            end: end as u32,
        });
    }
}

/// The end of the number starting at digit `i`, as greedy as the grammar's `number`:
/// `digits ("." digits)? (("e" | "E") ("+" | "-")? digits)?`. It matters that the
/// exponent is taken exactly when the grammar takes it: `1e3` is one number but `1ex`
/// is `1` then the word `ex`, which must share a shape with `1ab`.
fn number_end(bytes: &[u8], i: usize) -> usize {
    let digits = |from: usize| {
        let mut j = from;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    let mut end = digits(i);
    if bytes.get(end) == Some(&b'.') && bytes.get(end + 1).is_some_and(u8::is_ascii_digit) {
        end = digits(end + 1);
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let mut j = end + 1;
        if matches!(bytes.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        if bytes.get(j).is_some_and(u8::is_ascii_digit) {
            end = digits(j);
        }
    }
    end
}
