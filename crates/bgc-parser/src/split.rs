//! A hand-written pre-splitter that cuts a large file into pieces the grammar can parse
//! one at a time (`chunked.rs`): it finds statement boundaries, and parses nothing.
//!
//! A large component `model M { … }` becomes a head `model M {`, runs of whole
//! statements, and a tail `}`; the text between large components stays whole. A run
//! of statements ends just after a `;` at the body's own level (outside every
//! bracket, string and comment). In a file that parses, every such `;` is the last
//! token of a statement: the only `;` not ending a statement separate laws or
//! settings, inside the declaration's or experiment's braces. So the pieces parse
//! exactly as the whole file would. When the file does not parse, some piece fails
//! and the caller parses the whole file again for the precise error.

use std::ops::Range;

use crate::classes;

/// Which entry rule of the fast grammar parses a piece.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PieceKind {
    /// Whole items (`use`, `fn`, small components), blanks and comments.
    Items,
    /// `model Name {` or `capsule Name {`, starting at the keyword.
    Head,
    /// Whole statements of the current component's body.
    Stmts,
    /// The component's closing `}`.
    Tail,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Piece {
    pub kind: PieceKind,
    pub range: Range<usize>,
}

/// How finely to cut: bodies shorter than `min_body` bytes stay whole; a run of
/// statements ends at the first boundary after `chunk` bytes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cut {
    pub min_body: usize,
    pub chunk: usize,
}

/// The pieces of `text`, in order and covering it exactly, or `None` when no
/// component is large enough to be worth cutting.
pub(crate) fn pieces(text: &str, cut: Cut) -> Option<Vec<Piece>> {
    let bytes = text.as_bytes();
    let mut pieces = Vec::new();
    // Where the text not yet given to a piece starts.
    let mut pending = 0;
    // Where the current top-level item starts (its first token), if it has started.
    let mut item_start: Option<usize> = None;
    // The body of a component being cut: where it (or its current run) starts.
    let mut body: Option<Body> = None;
    let mut braces = 0usize;
    let mut brackets = 0usize;
    let mut i = 0;
    while i < bytes.len() {
        if braces > 0 {
            // Inside a brace only the `SPLIT` bytes matter (words, numbers, blanks
            // and other punctuation change no state here): skip the rest at once.
            while i < bytes.len() && !classes::is(bytes[i], classes::SPLIT) {
                i += 1;
            }
            if i == bytes.len() {
                break;
            }
        }
        let b = bytes[i];
        match b {
            b' ' | b'\t' | b'\r' | b'\n' => {
                i += 1;
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                // The pre-scan has rejected unterminated comments.
                i = text[i + 2..]
                    .find("*/")
                    .map_or(bytes.len(), |n| i + 2 + n + 2);
                continue;
            }
            _ => {}
        }
        if braces == 0 && item_start.is_none() && b != b';' && b != b'}' {
            item_start = Some(i);
        }
        match b {
            b'"' => {
                let rest = &bytes[i + 1..];
                i += rest
                    .iter()
                    .position(|&c| c == b'"' || c == b'\n')
                    .map_or(rest.len(), |n| n + 1);
            }
            b'(' | b'[' => brackets += 1,
            b')' | b']' => brackets = brackets.saturating_sub(1),
            b'{' => {
                if braces == 0 {
                    brackets = 0;
                    let start = item_start.unwrap_or(i);
                    if starts_component(&text[start..]) {
                        body = Some(Body {
                            item: start,
                            open: i + 1,
                            run: i + 1,
                            cuts: Vec::new(),
                        });
                    }
                }
                braces += 1;
            }
            b'}' => {
                braces = braces.saturating_sub(1);
                if braces == 0 {
                    if let Some(done) = body.take()
                        && i - done.open >= cut.min_body
                    {
                        done.emit(&mut pieces, &mut pending, i);
                        pieces.push(Piece {
                            kind: PieceKind::Tail,
                            range: i..i + 1,
                        });
                        pending = i + 1;
                    }
                    item_start = None;
                }
            }
            b';' => {
                if braces == 0 {
                    item_start = None;
                } else if braces == 1
                    && brackets == 0
                    && let Some(body) = body.as_mut()
                    && i + 1 - body.run >= cut.chunk
                {
                    body.cuts.push(i + 1);
                    body.run = i + 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    if pieces.is_empty() {
        return None;
    }
    if pending < bytes.len() {
        pieces.push(Piece {
            kind: PieceKind::Items,
            range: pending..bytes.len(),
        });
    }
    Some(pieces)
}

/// A component body being cut.
struct Body {
    /// Where its item starts (the keyword).
    item: usize,
    /// Just after its `{`.
    open: usize,
    /// Where the current run of statements starts.
    run: usize,
    /// The boundaries chosen so far.
    cuts: Vec<usize>,
}

impl Body {
    /// Pushes the text before the component, its head and its runs of statements,
    /// the last ending at `close`, the position of its `}`.
    fn emit(self, pieces: &mut Vec<Piece>, pending: &mut usize, close: usize) {
        if *pending < self.item {
            pieces.push(Piece {
                kind: PieceKind::Items,
                range: *pending..self.item,
            });
        }
        pieces.push(Piece {
            kind: PieceKind::Head,
            range: self.item..self.open,
        });
        let mut start = self.open;
        for end in self.cuts.into_iter().chain([close]) {
            if start < end {
                pieces.push(Piece {
                    kind: PieceKind::Stmts,
                    range: start..end,
                });
            }
            start = end;
        }
        *pending = close;
    }
}

/// Whether an item starting with `rest` is a model or a capsule.
fn starts_component(rest: &str) -> bool {
    ["model", "capsule"].iter().any(|kw| {
        rest.strip_prefix(kw).is_some_and(|after| {
            !after
                .bytes()
                .next()
                .is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_')
        })
    })
}
