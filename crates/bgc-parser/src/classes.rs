//! Byte classes by table lookup for the hand-written passes over large files
//! (`scan.rs`, `split.rs`, `shapes.rs`): one load per byte instead of a chain of range
//! tests, in loops that run over every byte of a 15 MB model.

/// `ident_char` of the grammar: ASCII letters, digits and `_`.
pub(crate) const WORD: u8 = 1;
/// The bytes `split.rs` must look at inside a component body: comments and strings
/// start with them, brackets and braces nest, `;` may end a run.
pub(crate) const SPLIT: u8 = 2;

const fn table() -> [u8; 256] {
    let mut t = [0u8; 256];
    let mut b = 0;
    while b < 256 {
        let c = b as u8;
        if c.is_ascii_alphanumeric() || c == b'_' {
            t[b] |= WORD;
        }
        if matches!(
            c,
            b'/' | b'"' | b'(' | b')' | b'[' | b']' | b'{' | b'}' | b';'
        ) {
            t[b] |= SPLIT;
        }
        b += 1;
    }
    t
}

static CLASS: [u8; 256] = table();

/// Whether byte `b` is in class `class`.
#[inline]
pub(crate) fn is(b: u8, class: u8) -> bool {
    CLASS[b as usize] & class != 0
}

/// The end of the run of `ident_char`s starting at `i`.
#[inline]
pub(crate) fn word_end(bytes: &[u8], mut i: usize) -> usize {
    while i < bytes.len() && is(bytes[i], WORD) {
        i += 1;
    }
    i
}
