//! Identifier text and dotted paths without an allocation each: a model of 10^5 cells
//! has over a million names, nearly all a few bytes long, and most paths have one
//! segment. A [`Name`] of up to [`Name::INLINE`] bytes and a one-segment [`Segments`]
//! live inside their node.

use std::borrow::Borrow;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::ops::{Deref, DerefMut};

use super::Ident;

/// The text of a name as written. Reads as a `str` (it derefs to one), compares and
/// hashes as one, so maps keyed by `&str` find it.
#[derive(Clone)]
pub struct Name(Repr);

#[derive(Clone)]
enum Repr {
    /// The bytes, then zeros; `len` of them are the name. 16 bytes in all.
    Inline { len: u8, bytes: [u8; Name::INLINE] },
    /// A longer name (rare): boxed so that it is one pointer and the inline form
    /// sets the size; a bare `String` or `Box<str>` would make every name 24 bytes.
    #[allow(clippy::box_collection)]
    Heap(Box<String>),
}

impl Name {
    /// Names up to this many bytes are held inline.
    pub const INLINE: usize = 14;

    pub fn new(text: &str) -> Name {
        if text.len() > Name::INLINE {
            return Name(Repr::Heap(Box::new(text.to_owned())));
        }
        Name(Repr::Inline {
            len: text.len() as u8,
            bytes: inline_bytes(text.as_bytes()),
        })
    }

    /// The text's bytes, without the UTF-8 check that [`Name::as_str`] makes (about
    /// 60 instructions, which a hash or a comparison of names need not pay).
    pub fn as_bytes(&self) -> &[u8] {
        match &self.0 {
            Repr::Inline { len, bytes } => &bytes[..usize::from(*len)],
            Repr::Heap(text) => text.as_bytes(),
        }
    }

    /// Appends the text to `out`; an ASCII name (every identifier is one) byte by
    /// byte, without the UTF-8 check of [`Name::as_str`].
    pub fn push_to(&self, out: &mut String) {
        let bytes = self.as_bytes();
        if bytes.is_ascii() {
            out.extend(bytes.iter().map(|&b| char::from(b)));
        } else {
            out.push_str(self.as_str());
        }
    }

    pub fn as_str(&self) -> &str {
        match &self.0 {
            // The bytes were copied whole from a `str`, so they are UTF-8.
            Repr::Inline { len, bytes } => std::str::from_utf8(&bytes[..usize::from(*len)])
                .expect("an inline name holds the bytes of a str"),
            Repr::Heap(text) => text,
        }
    }
}

/// `src` (at most [`Name::INLINE`] bytes) then zeros. Copied as two overlapping
/// fixed-size pieces: a copy of a length known only at run time is a call to
/// `memcpy`, which costs more than the name's few bytes (a million names at 10^5
/// cells).
fn inline_bytes(src: &[u8]) -> [u8; Name::INLINE] {
    let mut bytes = [0; Name::INLINE];
    let len = src.len();
    if len >= 8 {
        bytes[..8].copy_from_slice(&src[..8]);
        bytes[len - 8..len].copy_from_slice(&src[len - 8..]);
    } else if len >= 4 {
        bytes[..4].copy_from_slice(&src[..4]);
        bytes[len - 4..len].copy_from_slice(&src[len - 4..]);
    } else if len > 0 {
        // First, middle and last byte: all of a name of one to three bytes.
        bytes[0] = src[0];
        bytes[len / 2] = src[len / 2];
        bytes[len - 1] = src[len - 1];
    }
    bytes
}

impl Deref for Name {
    type Target = str;

    fn deref(&self) -> &str {
        self.as_str()
    }
}

impl AsRef<str> for Name {
    fn as_ref(&self) -> &str {
        self.as_str()
    }
}

impl AsRef<[u8]> for Name {
    fn as_ref(&self) -> &[u8] {
        self.as_bytes()
    }
}

impl Borrow<str> for Name {
    fn borrow(&self) -> &str {
        self.as_str()
    }
}

impl PartialEq for Name {
    fn eq(&self, other: &Name) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

impl Eq for Name {}

impl PartialEq<str> for Name {
    fn eq(&self, other: &str) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

impl PartialEq<&str> for Name {
    fn eq(&self, other: &&str) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

impl PartialEq<String> for Name {
    fn eq(&self, other: &String) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

impl Hash for Name {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.as_str().hash(state);
    }
}

impl fmt::Debug for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

impl fmt::Display for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.as_str(), f)
    }
}

impl From<&str> for Name {
    fn from(text: &str) -> Name {
        Name::new(text)
    }
}

impl From<String> for Name {
    fn from(text: String) -> Name {
        Name::new(&text)
    }
}

/// The segments of a dotted path (`x`, `inst.port`, `tf.1`), at least one. Reads as a
/// slice of [`Ident`]s.
#[derive(Clone, Debug, PartialEq)]
pub struct Segments(SegmentsRepr);

#[derive(Clone, Debug, PartialEq)]
enum SegmentsRepr {
    One([Ident; 1]),
    Many(Vec<Ident>),
}

impl Segments {
    pub fn one(ident: Ident) -> Segments {
        Segments(SegmentsRepr::One([ident]))
    }
}

impl Deref for Segments {
    type Target = [Ident];

    fn deref(&self) -> &[Ident] {
        match &self.0 {
            SegmentsRepr::One(one) => one,
            SegmentsRepr::Many(many) => many,
        }
    }
}

impl DerefMut for Segments {
    fn deref_mut(&mut self) -> &mut [Ident] {
        match &mut self.0 {
            SegmentsRepr::One(one) => one,
            SegmentsRepr::Many(many) => many,
        }
    }
}

impl From<Vec<Ident>> for Segments {
    fn from(mut idents: Vec<Ident>) -> Segments {
        if idents.len() == 1
            && let Some(one) = idents.pop()
        {
            return Segments(SegmentsRepr::One([one]));
        }
        Segments(SegmentsRepr::Many(idents))
    }
}

impl FromIterator<Ident> for Segments {
    fn from_iter<I: IntoIterator<Item = Ident>>(iter: I) -> Segments {
        let mut iter = iter.into_iter();
        let Some(first) = iter.next() else {
            return Segments(SegmentsRepr::Many(Vec::new()));
        };
        let Some(second) = iter.next() else {
            return Segments(SegmentsRepr::One([first]));
        };
        let mut many = Vec::with_capacity(2 + iter.size_hint().0);
        many.push(first);
        many.push(second);
        many.extend(iter);
        Segments(SegmentsRepr::Many(many))
    }
}

impl<'a> IntoIterator for &'a Segments {
    type Item = &'a Ident;
    type IntoIter = std::slice::Iter<'a, Ident>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::span::{FileId, Span};

    #[test]
    fn names_read_back_as_written_inline_and_on_the_heap() {
        for text in [
            "",
            "v",
            "ab",
            "abc",
            "abcd",
            "abcde",
            "abcdefg",
            "abcdefgh",
            "abcdefghi",
            "m99999",
            "abcdefghijklmn",
            "abcdefghijklmno",
            "a_very_long_parameter_name",
        ] {
            let name = Name::new(text);
            assert_eq!(name.as_str(), text);
            if let Repr::Inline { bytes, .. } = &name.0 {
                assert!(bytes[text.len()..].iter().all(|&b| b == 0), "{text}");
            }
            assert_eq!(name, text);
            assert_eq!(format!("{name}|{name:?}"), format!("{text}|{text:?}"));
            let mut pushed = String::from("a.");
            name.push_to(&mut pushed);
            assert_eq!(pushed, format!("a.{text}"));
        }
        // 14 bytes inline, 15 on the heap: the node size is set by the inline form.
        assert!(matches!(
            Name::new("abcdefghijklmn").0,
            Repr::Inline { len: 14, .. }
        ));
        assert!(matches!(Name::new("abcdefghijklmno").0, Repr::Heap(_)));
        assert_eq!(std::mem::size_of::<Name>(), 16);
    }

    #[test]
    fn a_name_is_found_in_a_map_keyed_by_str() {
        let mut map = std::collections::HashMap::new();
        map.insert(Name::new("spring"), 7);
        assert_eq!(map.get("spring"), Some(&7));
    }

    #[test]
    fn one_segment_is_inline_and_reads_like_a_vector() {
        let ident = |name: &str, at: usize| Ident {
            name: Name::new(name),
            span: Span::new(FileId(0), at, at + name.len()),
        };
        let one: Segments = vec![ident("x", 0)].into();
        assert!(matches!(one.0, SegmentsRepr::One(_)));
        let many: Segments = [ident("front", 0), ident("q", 6)].into_iter().collect();
        assert_eq!(many.len(), 2);
        assert_eq!(many[1].name, "q");
        assert_eq!(
            one.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
            ["x"]
        );
    }
}
