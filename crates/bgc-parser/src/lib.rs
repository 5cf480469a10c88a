//! The `.bg` language front end: text in, a spanned [`ast::File`] or a [`Diagnostic`] out.
//!
//! pest's `Rule` and `Pairs` never leave this crate; only `lower.rs` reads them.

pub mod ast;
pub mod diag;
pub mod span;

pub use diag::{Diagnostic, Label, Severity, has_errors};
pub use span::{FileId, Source, Span};
