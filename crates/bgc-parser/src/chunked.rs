//! Parsing a large file piece by piece: `split.rs` cuts it at statement boundaries,
//! each piece is parsed and lowered on its own (on a few threads when the file is
//! large), and the pieces are put together in text order.
//!
//! Why: pest's token queue for a whole 15 MB file is hundreds of megabytes, written
//! once and read once; a piece's queue stays in cache. The result is the same AST as
//! parsing the whole file; any piece that fails sends the caller back to the
//! whole-file parse, so every diagnostic is exactly the whole-file one.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::ast::{Component, File, Item};
use crate::docs::Docs;
use crate::lower::{self, Ctx, PieceAst};
use crate::shapes::{self, ShapeCache};
use crate::span::{FileId, Span};
use crate::split::{self, Cut, Piece, PieceKind};

/// How a file is cut and how many threads parse its pieces.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Plan {
    pub cut: Cut,
    /// Files shorter than this are parsed on the calling thread alone.
    pub parallel_from: usize,
    pub max_threads: usize,
}

/// Used by [`crate::parse`]: bodies under 64 KiB stay whole (no measurable gain), a
/// piece is about 16 KiB, and files from 1 MiB on use up to four threads.
pub(crate) const PLAN: Plan = Plan {
    cut: Cut {
        min_body: 64 << 10,
        chunk: 16 << 10,
    },
    parallel_from: 1 << 20,
    max_threads: 4,
};

/// The file parsed piece by piece, or `None` if it is not worth cutting or some piece
/// failed (then only the whole-file parse knows the right diagnostic).
pub(crate) fn parse(text: &str, file: FileId, docs: &Docs<'_>, plan: Plan) -> Option<File> {
    let pieces = split::pieces(text, plan.cut)?;
    let threads = if text.len() >= plan.parallel_from {
        std::thread::available_parallelism()
            .map_or(1, usize::from)
            .min(plan.max_threads)
            .min(pieces.len())
    } else {
        1
    };
    let lowered = lower_all(text, file, docs, &pieces, threads)?;
    assemble(lowered, file, text.len())
}

/// One piece lowered; runs of statements go through the thread's `cache` of shapes.
fn lower_one(
    text: &str,
    file: FileId,
    docs: &Docs<'_>,
    piece: &Piece,
    cache: &mut ShapeCache,
) -> Option<PieceAst> {
    let ctx = Ctx {
        file,
        docs,
        offset: piece.range.start,
    };
    let piece_text = &text[piece.range.clone()];
    match piece.kind {
        PieceKind::Stmts => shapes::lower_stmts(piece_text, &ctx, cache).map(PieceAst::Stmts),
        kind => lower::lower_piece(kind, piece_text, &ctx),
    }
}

/// Every piece lowered, in order. Threads take the next piece from a shared counter,
/// so a slow thread on a busy machine takes fewer; the results are put back in order.
fn lower_all(
    text: &str,
    file: FileId,
    docs: &Docs<'_>,
    pieces: &[Piece],
    threads: usize,
) -> Option<Vec<PieceAst>> {
    if threads <= 1 {
        let mut cache = ShapeCache::default();
        return pieces
            .iter()
            .map(|piece| lower_one(text, file, docs, piece, &mut cache))
            .collect();
    }
    let next = AtomicUsize::new(0);
    let work = || {
        let mut cache = ShapeCache::default();
        let mut done = Vec::new();
        loop {
            let idx = next.fetch_add(1, Ordering::Relaxed);
            let Some(piece) = pieces.get(idx) else {
                return Some(done);
            };
            match lower_one(text, file, docs, piece, &mut cache) {
                Some(ast) => done.push((idx, ast)),
                None => {
                    // No point in going on: the whole file is parsed again.
                    next.store(pieces.len(), Ordering::Relaxed);
                    return None;
                }
            }
        }
    };
    let mut results: Vec<Option<PieceAst>> = Vec::new();
    results.resize_with(pieces.len(), || None);
    let finished = std::thread::scope(|scope| {
        let helpers: Vec<_> = (1..threads).map(|_| scope.spawn(work)).collect();
        let mut all = vec![work()];
        all.extend(helpers.into_iter().map(|h| h.join().ok().flatten()));
        all
    });
    for part in finished {
        for (idx, ast) in part? {
            results[idx] = Some(ast);
        }
    }
    results.into_iter().collect()
}

/// Puts the lowered pieces together; `None` if they do not fit (a bug in the
/// splitter, answered by the whole-file parse). A body keeps its pieces' statements
/// where they are (see [`crate::ast::Body`]).
fn assemble(pieces: Vec<PieceAst>, file: FileId, len: usize) -> Option<File> {
    let mut items = Vec::new();
    let mut open: Option<Component> = None;
    for piece in pieces {
        match (piece, open.as_mut()) {
            (PieceAst::Items(more), None) => items.extend(more),
            (PieceAst::Head(component), None) => open = Some(component),
            (PieceAst::Stmts(stmts), Some(component)) => component.body.push_run(stmts),
            (PieceAst::Tail(end), Some(_)) => {
                let mut component = open.take()?;
                component.span.end = u32::try_from(end).ok()?;
                items.push(Item::Component(component));
            }
            _ => return None,
        }
    }
    if open.is_some() {
        return None;
    }
    Some(File {
        items,
        span: Span::new(file, 0, len),
    })
}
