//! A cheap lexical pre-pass run before the grammar: it finds every comment (for doc
//! comments), rejects unterminated comments and strings with a precise diagnostic, and
//! bounds nesting depth so the recursive-descent grammar and the Pratt lowering can
//! never exhaust the stack.
//!
//! Its token rules mirror `grammar.pest` where it matters: comments (`//` to the end
//! of the line, non-nesting `/* … */`), strings (`"` to `"` on one line), words and
//! number literals. Anything else is a one-byte "other" token left for the grammar
//! to reject.

use crate::classes;
use crate::codes;
use crate::diag::Diagnostic;
use crate::span::{FileId, Span};

/// One comment, with `end` just after its last non-blank character.
#[derive(Clone, Debug)]
pub(crate) struct Comment {
    pub start: usize,
    pub end: usize,
    /// The text of a `///` doc comment, leading `///` and one space removed.
    pub doc: Option<String>,
}

/// Scans `text`, returning its comments in order, or the first lexical problem.
pub(crate) fn scan(text: &str, file: FileId) -> Result<Vec<Comment>, Diagnostic> {
    let bytes = text.as_bytes();
    let mut comments = Vec::new();
    let mut nesting = Nesting::default();
    let mut prev_operand = false;
    let mut i = 0;
    while i < bytes.len() {
        let start = i;
        let b = bytes[i];
        // Only a `/` can start a comment: the pair is not formed for other bytes.
        let two = if b == b'/' {
            bytes.get(i..i + 2).unwrap_or(&[])
        } else {
            &[]
        };
        match b {
            b' ' | b'\t' | b'\r' | b'\n' => {
                i += 1;
                while i < bytes.len() && matches!(bytes[i], b' ' | b'\t' | b'\r' | b'\n') {
                    i += 1;
                }
                continue;
            }
            _ if two == b"//" => {
                i = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
                comments.push(line_comment(text, start, i));
                continue;
            }
            _ if two == b"/*" => {
                let Some(close) = text[i + 2..].find("*/") else {
                    return Err(Diagnostic::error(
                        codes::UNTERMINATED_COMMENT,
                        Span::new(file, start, start + 2),
                        "unterminated block comment",
                    )
                    .with_label("this comment is never closed")
                    .with_hint("close it with `*/` (block comments do not nest)"));
                };
                i += 2 + close + 2;
                comments.push(Comment {
                    start,
                    end: i,
                    doc: None,
                });
                continue;
            }
            b'"' => {
                let rest = &bytes[i + 1..];
                match rest.iter().position(|&c| c == b'"' || c == b'\n') {
                    Some(n) if rest[n] == b'"' => i += n + 2,
                    _ => {
                        return Err(Diagnostic::error(
                            codes::UNTERMINATED_STRING,
                            Span::new(file, start, start + 1),
                            "unterminated string",
                        )
                        .with_label("this string is never closed")
                        .with_hint("a string ends with `\"` on the same line"));
                    }
                }
                prev_operand = true;
                continue;
            }
            _ if b.is_ascii_alphabetic() || b == b'_' => {
                i = classes::word_end(bytes, i);
                prev_operand = nesting.word(&text[start..i]);
            }
            _ if b.is_ascii_digit()
                || (b == b'.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) =>
            {
                i = number_end(bytes, i);
                prev_operand = true;
            }
            _ => {
                let (op, len) = Punct::at(bytes, i, prev_operand);
                i += len;
                nesting.punct(op);
                prev_operand = matches!(op, Punct::Close);
            }
        }
        if nesting.depth > codes::MAX_NESTING {
            return Err(too_deep(file, start, i));
        }
    }
    Ok(comments)
}

fn too_deep(file: FileId, start: usize, end: usize) -> Diagnostic {
    Diagnostic::error(
        codes::NESTED_TOO_DEEPLY,
        Span::new(file, start, end),
        format!(
            "expression nested too deeply (limit {})",
            codes::MAX_NESTING
        ),
    )
    .with_label("this goes one level too deep")
    .with_hint("split the expression with intermediate `param`s, `output`s or `fn`s")
}

fn line_comment(text: &str, start: usize, line_end: usize) -> Comment {
    let body = text[start..line_end].trim_end();
    let end = start + body.len();
    let is_doc = body.starts_with("///") && !body.starts_with("////");
    let doc = is_doc.then(|| {
        let rest = &body[3..];
        rest.strip_prefix(' ').unwrap_or(rest).to_string()
    });
    Comment { start, end, doc }
}

/// The end of the number literal starting at `i`, exactly as `grammar.pest`'s `number`.
fn number_end(bytes: &[u8], mut i: usize) -> usize {
    let digits = |mut j: usize| {
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        j
    };
    i = digits(i);
    if bytes.get(i) == Some(&b'.') && bytes.get(i + 1).is_some_and(u8::is_ascii_digit) {
        i = digits(i + 1);
    }
    if matches!(bytes.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        if matches!(bytes.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        if bytes.get(j).is_some_and(u8::is_ascii_digit) {
            i = digits(j);
        }
    }
    i
}

/// Binding strengths, the same order as the Pratt table in `lower/expr.rs`.
const IF: u8 = 1;
const OR: u8 = 2;
const AND: u8 = 3;
const NOT: u8 = 4;
const CMP: u8 = 5;
const ADD: u8 = 6;
const MUL: u8 = 7;
const NEG: u8 = 8;
const POW: u8 = 9;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Punct {
    Open,
    Close,
    /// `,` `;` `=` `:` `::` `->`: an expression cannot continue past these.
    Separator,
    Infix(u8),
    Prefix(u8),
    Other,
}

impl Punct {
    /// The punctuation token at `i` and its length in bytes.
    fn at(bytes: &[u8], i: usize, prev_operand: bool) -> (Punct, usize) {
        let two = bytes.get(i..i + 2).unwrap_or(&[]);
        match two {
            b"->" | b"::" => return (Punct::Separator, 2),
            b"<=" | b">=" | b"==" | b"!=" => return (Punct::Infix(CMP), 2),
            _ => {}
        }
        let op = match bytes[i] {
            b'(' | b'[' | b'{' => Punct::Open,
            b')' | b']' | b'}' => Punct::Close,
            b',' | b';' | b'=' | b':' => Punct::Separator,
            b'<' | b'>' => Punct::Infix(CMP),
            b'+' => Punct::Infix(ADD),
            b'-' if prev_operand => Punct::Infix(ADD),
            b'-' => Punct::Prefix(NEG),
            b'*' | b'/' => Punct::Infix(MUL),
            b'^' => Punct::Infix(POW),
            _ => Punct::Other,
        };
        (op, 1)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum FrameKind {
    /// The whole file, outside any bracket.
    Top,
    Bracket,
    /// Between `if` and `then`.
    IfCond,
    /// Between `then` and `else`.
    IfThen,
}

/// A recursion still open when the parser reaches the current token: its binding
/// strength, and whether an operator of the same strength ends it (left-associative).
#[derive(Clone, Copy, Debug)]
struct Pending {
    strength: u8,
    left: bool,
}

#[derive(Debug)]
struct Frame {
    kind: FrameKind,
    pending: Vec<Pending>,
}

/// Tracks how deep the grammar and the Pratt parser will recurse at each token: one
/// level per open bracket, plus one per operator whose operand is still being parsed.
#[derive(Debug)]
struct Nesting {
    frames: Vec<Frame>,
    depth: usize,
}

impl Default for Nesting {
    fn default() -> Nesting {
        Nesting {
            frames: vec![Frame {
                kind: FrameKind::Top,
                pending: Vec::new(),
            }],
            depth: 0,
        }
    }
}

impl Nesting {
    /// Handles a word; returns whether it ends an operand.
    fn word(&mut self, word: &str) -> bool {
        match word {
            "if" => {
                self.push_pending(Pending {
                    strength: IF,
                    left: false,
                });
                self.frames.push(Frame {
                    kind: FrameKind::IfCond,
                    pending: Vec::new(),
                });
            }
            "then" => {
                if self.top_kind() == FrameKind::IfCond {
                    self.pop_frame();
                    self.frames.push(Frame {
                        kind: FrameKind::IfThen,
                        pending: Vec::new(),
                    });
                }
            }
            "else" => {
                if self.top_kind() == FrameKind::IfThen {
                    self.pop_frame();
                }
            }
            "not" => self.push_pending(Pending {
                strength: NOT,
                left: false,
            }),
            "and" => self.infix(AND),
            "or" => self.infix(OR),
            _ => return true,
        }
        false
    }

    fn punct(&mut self, op: Punct) {
        match op {
            Punct::Open => {
                self.frames.push(Frame {
                    kind: FrameKind::Bracket,
                    pending: Vec::new(),
                });
                self.depth += 1;
            }
            Punct::Close => {
                if self.frames.iter().any(|f| f.kind == FrameKind::Bracket) {
                    while self.pop_frame() != FrameKind::Bracket {}
                }
            }
            Punct::Separator => {
                while !matches!(self.top_kind(), FrameKind::Top | FrameKind::Bracket) {
                    self.pop_frame();
                }
                let top = self
                    .frames
                    .last_mut()
                    .expect("the Top frame is never popped");
                self.depth -= top.pending.len();
                top.pending.clear();
            }
            Punct::Infix(strength) => self.infix(strength),
            Punct::Prefix(strength) => self.push_pending(Pending {
                strength,
                left: false,
            }),
            Punct::Other => {}
        }
    }

    /// An infix operator ends the operands of weaker-binding pending operators, then
    /// opens its own right operand.
    fn infix(&mut self, strength: u8) {
        let top = self
            .frames
            .last_mut()
            .expect("the Top frame is never popped");
        while let Some(p) = top.pending.last() {
            if strength < p.strength || (p.left && strength == p.strength) {
                top.pending.pop();
                self.depth -= 1;
            } else {
                break;
            }
        }
        self.push_pending(Pending {
            strength,
            left: strength != POW,
        });
    }

    fn push_pending(&mut self, pending: Pending) {
        self.frames
            .last_mut()
            .expect("the Top frame is never popped")
            .pending
            .push(pending);
        self.depth += 1;
    }

    fn top_kind(&self) -> FrameKind {
        self.frames
            .last()
            .expect("the Top frame is never popped")
            .kind
    }

    /// Pops the innermost frame (never the Top one) and returns its kind.
    fn pop_frame(&mut self) -> FrameKind {
        if self.frames.len() == 1 {
            return FrameKind::Top;
        }
        let frame = self.frames.pop().expect("checked above");
        self.depth -= frame.pending.len();
        if frame.kind == FrameKind::Bracket {
            self.depth -= 1;
        }
        frame.kind
    }
}
