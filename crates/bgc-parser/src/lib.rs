//! The `.bg` language front end: text in, a spanned [`ast::File`] or a [`Diagnostic`] out.
//!
//! [`parse`] runs three steps: a lexical pre-scan (`scan.rs`: comments, unterminated
//! comments and strings, nesting depth), the pest grammar (`grammar.pest`, stopping at
//! the first syntax error), and the lowering of pest's tree to the [`ast`]
//! (`lower.rs`). A large file is parsed piece by piece instead, cut at statement
//! boundaries (`split.rs`, `chunked.rs`), each distinct statement shape parsed by
//! pest once (`shapes.rs`), with the same result. pest's `Rule` and
//! `Pairs` never leave this crate; only `grammar.rs` and `lower.rs` see them. Diagnostic codes are listed in [`codes`].

// `parse` returns a `Diagnostic` by value, as the shared API fixes; the lowering keeps
// that type internally rather than boxing and unboxing at the boundary.
#![allow(clippy::result_large_err)]

pub mod ast;
pub mod codes;
pub mod diag;
pub mod span;

mod chunked;
mod classes;
mod docs;
mod grammar;
mod lower;
mod printer;
mod scan;
mod shapes;
mod split;

#[cfg(test)]
mod tests;

pub use diag::{Diagnostic, Label, Severity, has_errors};
pub use printer::print_ast;
pub use span::{FileId, Source, Span};

/// Parses one source file. An empty file is a valid, empty [`ast::File`].
///
/// Never panics, hangs or overflows the stack on any input: a problem is a
/// [`Diagnostic`] with a `P…` code (see [`codes`]) pointing into `source`.
pub fn parse(source: &Source) -> Result<ast::File, Diagnostic> {
    let text = source.text.as_str();
    if u32::try_from(text.len()).is_err() {
        return Err(Diagnostic::error(
            codes::FILE_TOO_LARGE,
            Span::new(source.id, 0, 0),
            format!("`{}` is too large to parse (over 4 GiB)", source.name),
        ));
    }
    parse_with(source, chunked::PLAN)
}

/// [`parse`], cutting large files into pieces as `plan` says (see `chunked.rs`).
fn parse_with(source: &Source, plan: chunked::Plan) -> Result<ast::File, Diagnostic> {
    let text = source.text.as_str();
    let comments = scan::scan(text, source.id)?;
    let docs = docs::Docs::new(text, comments);
    if let Some(file) = chunked::parse(text, source.id, &docs, plan) {
        return Ok(file);
    }
    let tree = grammar::parse_file(text, source.id)?;
    let ctx = lower::Ctx {
        file: source.id,
        docs: &docs,
        offset: 0,
    };
    lower::lower_file(tree, &ctx)
}

/// For the parser's fuzz target only: whether the large-file path, forced onto
/// `source` with every component cut into runs of a few statements (so the shape
/// cache of `shapes.rs` rebuilds some of them), gives exactly what the whole-file
/// parse gives: the same AST, spans and docs, or the same diagnostic.
#[doc(hidden)]
pub fn fuzz_pieces_agree(source: &Source) -> bool {
    let plan = |min_body, chunk| chunked::Plan {
        cut: split::Cut { min_body, chunk },
        parallel_from: usize::MAX,
        max_threads: 1,
    };
    let whole = parse_with(source, plan(usize::MAX, usize::MAX));
    let cut = parse_with(source, plan(0, 64));
    match (whole, cut) {
        (Ok(a), Ok(b)) => a == b,
        (Err(a), Err(b)) => a == b,
        _ => false,
    }
}
