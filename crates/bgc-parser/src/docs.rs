//! Attaching `///` doc comments to the item or statement that follows them.
//!
//! A doc comment belongs to the next item or statement when only whitespace and other
//! comments lie between them; consecutive `///` lines are joined with `'\n'`. A `///`
//! anywhere else (inside an expression, before a `}`) is just a comment.

use crate::scan::Comment;

/// The comments of one file, searchable by where they end.
#[derive(Debug)]
pub(crate) struct Docs<'a> {
    text: &'a str,
    /// In text order; comments never overlap, so they are sorted by `end` too.
    comments: Vec<Comment>,
}

impl<'a> Docs<'a> {
    pub(crate) fn new(text: &'a str, comments: Vec<Comment>) -> Docs<'a> {
        Docs { text, comments }
    }

    /// The doc comment of the item or statement starting at byte `offset`, if any.
    pub(crate) fn before(&self, offset: usize) -> Option<String> {
        let mut lines = Vec::new();
        let mut pos = offset;
        loop {
            let end = self.text[..pos].trim_end_matches(is_blank).len();
            let Ok(idx) = self.comments.binary_search_by_key(&end, |c| c.end) else {
                break;
            };
            let comment = &self.comments[idx];
            if let Some(doc) = &comment.doc {
                lines.push(doc.as_str());
            }
            pos = comment.start;
        }
        if lines.is_empty() {
            return None;
        }
        lines.reverse();
        Some(lines.join("\n"))
    }
}

/// Whitespace as `grammar.pest` defines it.
fn is_blank(c: char) -> bool {
    matches!(c, ' ' | '\t' | '\r' | '\n' | '\u{FEFF}')
}
