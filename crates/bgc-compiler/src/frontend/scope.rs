//! The namespace model: one `Scope` per model or capsule instance, mapping every local
//! name (element, junction, named bond, port, param, input, output, instance) to what
//! it denotes in the flat graph under construction.

use std::borrow::Borrow;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hash, Hasher};

use bgc_parser::Span;
use bgc_parser::ast;

use crate::graph::{BondId, ElementId, End, InstanceId, ParamId, SignalId};

/// Index into `Flattener::scopes`.
pub type ScopeId = usize;
/// Index into `Flattener::links`.
pub type LinkId = usize;
/// Index into `Flattener::ports`.
pub type PortId = usize;

/// What a local name denotes. 8 bytes (indices as `u32`, read back with
/// [`Entry::link`] and the like): every name of a model of 10^5 cells has one in its
/// scope's table, and every bond end one more while its chain waits to be joined.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Entry {
    Param(ParamId),
    Input(SignalId),
    Output(SignalId),
    Element(ElementId),
    /// A named bond (`b7: a -> b`): a [`LinkId`].
    Bond(u32),
    /// A power port of this capsule: a [`PortId`].
    Port(u32),
    /// A capsule instance: a [`ScopeId`].
    Instance(u32),
    /// A declaration that failed (unknown kind, recursive capsule): already reported,
    /// so every use of it stays silent.
    Broken,
}

/// An index of the flattener's tables as an [`Entry`] holds it. The tables stay far
/// below 2^32 rows (`size::MAX_ELEMENTS`).
pub fn compact(index: usize) -> u32 {
    u32::try_from(index).expect("a flattener table of more than 2^32 rows")
}

impl Entry {
    /// "a parameter", "an element", … for messages.
    pub fn describe(self) -> &'static str {
        match self {
            Entry::Param(_) => "a parameter",
            Entry::Input(_) => "an input",
            Entry::Output(_) => "an output",
            Entry::Element(_) => "an element",
            Entry::Bond(_) => "a named bond",
            Entry::Port(_) => "a port",
            Entry::Instance(_) => "a capsule instance",
            Entry::Broken => "a broken declaration",
        }
    }
}

/// A scope's names. Every name of every bond end and expression is looked up here,
/// so the map uses a cheap word-at-a-time hash instead of SipHash (names come from
/// the model text, not from an adversary the compiler must resist).
/// Keyed by the declaring identifier, which also gives the first declaration's span
/// for a clash: an 8-byte key and no span per entry, where a `&str` key and a span
/// took 28 bytes (a model of 10^5 cells holds 6 * 10^5 names).
pub type NameMap<'a> = HashMap<Declared<'a>, Entry, BuildHasherDefault<NameHasher>>;

/// A declared name: hashed and compared by its text's bytes, so a map of them is
/// looked up by a name's or a `str`'s bytes.
#[derive(Clone, Copy, Debug)]
pub struct Declared<'a>(pub &'a ast::Ident);

impl PartialEq for Declared<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.0.name.as_bytes() == other.0.name.as_bytes()
    }
}

impl Eq for Declared<'_> {}

impl Hash for Declared<'_> {
    /// As the name's bytes hash, which `Borrow<[u8]>` requires: lookups go by bytes,
    /// so that no lookup pays the UTF-8 check of `Name::as_str`.
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.0.name.as_bytes().hash(state);
    }
}

impl Borrow<[u8]> for Declared<'_> {
    fn borrow(&self) -> &[u8] {
        self.0.name.as_bytes()
    }
}

/// An FxHash-style hasher: each 8-byte word is folded in with a rotate, xor and
/// multiply. `finish` mixes the high bits down, since the table indexes by the low
/// bits and names that differ only in a late byte (`v1234`, `v1235`) would otherwise
/// share them.
#[derive(Default)]
pub struct NameHasher(u64);

impl NameHasher {
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for NameHasher {
    fn finish(&self) -> u64 {
        let mut x = self.0;
        x ^= x >> 33;
        x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
        x ^ (x >> 33)
    }

    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for chunk in &mut chunks {
            let word: [u8; 8] = chunk.try_into().expect("chunks_exact gives 8 bytes");
            self.add(u64::from_le_bytes(word));
        }
        // The last 1-7 bytes as one word from fixed-size reads (two overlapping ones
        // for 4-7 bytes; first, middle and last byte for 1-3): a copy of a length
        // known only at run time is a call to `memcpy`, dearer than the whole hash of
        // a short name. Equal byte strings still give equal words.
        let rest = chunks.remainder();
        let n = rest.len();
        if n >= 4 {
            let low = u32::from_le_bytes([rest[0], rest[1], rest[2], rest[3]]);
            let high = u32::from_le_bytes([rest[n - 4], rest[n - 3], rest[n - 2], rest[n - 1]]);
            self.add(u64::from(low) | (u64::from(high) << 32));
        } else if n > 0 {
            let word = u32::from_le_bytes([rest[0], rest[n / 2], rest[n - 1], 0]);
            self.add(u64::from(word));
        }
    }

    fn write_u8(&mut self, i: u8) {
        self.add(u64::from(i));
    }

    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
}

/// One model or capsule instance being flattened.
#[derive(Debug)]
pub struct Scope<'a> {
    /// `""` for the model, `"front."` for an instance.
    pub prefix: String,
    /// The module whose items (capsules, fns) this scope's code sees.
    pub module: usize,
    pub component: &'a ast::Component,
    pub instance: Option<InstanceId>,
    pub names: NameMap<'a>,
    /// Ports in declaration order.
    pub ports: Vec<PortId>,
}

impl Scope<'_> {
    pub fn get(&self, name: &(impl AsRef<[u8]> + ?Sized)) -> Option<Entry> {
        self.names.get(name.as_ref()).copied()
    }

    /// `prefix` + `name`, built directly: every element of a large model needs one.
    pub fn path(&self, name: &ast::Name) -> String {
        let mut path = String::with_capacity(self.prefix.len() + name.as_bytes().len());
        path.push_str(&self.prefix);
        name.push_to(&mut path);
        path
    }

    /// `prefix` + `name` as an element's name: 16 bytes in the element where a
    /// `String` took 24 (6 * 10^5 elements at 10^5 cells). Copied whole rather than
    /// byte by byte as [`Scope::path`] does, and sized exactly, so that the box keeps
    /// the allocation.
    pub fn element_name(&self, name: &ast::Name) -> Box<str> {
        let text = name.as_str();
        if self.prefix.is_empty() {
            return text.into();
        }
        let mut path = String::with_capacity(self.prefix.len() + text.len());
        path.push_str(&self.prefix);
        path.push_str(text);
        path.into_boxed_str()
    }

    /// Every local name, for "did you mean" hints.
    pub fn name_list(&self) -> impl Iterator<Item = &str> {
        self.names.keys().map(|key| key.0.name.as_str())
    }
}

/// A bond as written (`a -> b`, one segment of a chain), and the flat bond it became.
#[derive(Debug)]
pub struct Link {
    pub bond: Option<BondId>,
    pub span: Span,
}

/// Which way power crosses a capsule port, from its inside bond.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// `p -> x` inside: power enters the capsule.
    Enter,
    /// `x -> p` inside: power leaves the capsule.
    Leave,
}

/// A capsule port of one instance, joined to the outside by the parent.
#[derive(Debug)]
pub struct PortSlot {
    /// Hierarchical, for messages: `front.top`.
    pub path: String,
    /// The port's name as declared.
    pub span: Span,
    pub direction: Option<Direction>,
    /// The element end the inside bond reaches (through nested ports, if any).
    /// `None` after an error inside.
    pub inner: Option<End>,
    /// The first inside bond, once seen.
    pub inside_bond: Option<Span>,
    /// Links (inside, and nested) that become the merged flat bond.
    pub links: Vec<LinkId>,
    /// The first outside bond, once seen.
    pub outside_bond: Option<Span>,
}

impl PortSlot {
    /// The port as the parent's text reaches it, instance and port (`inner.out` of
    /// `w.inner.out`): a message about an outside bond shows what the user wrote,
    /// since the full path names no text inside a capsule.
    pub fn as_written(&self) -> &str {
        match self.path.rmatch_indices('.').nth(1) {
            Some((dot, _)) => &self.path[dot + 1..],
            None => &self.path,
        }
    }

    /// ` (of instance `w.inner`)` when the port's instance is nested in another, so
    /// that [`PortSlot::as_written`] does not say which one; else nothing.
    pub fn nested_instance(&self) -> String {
        match self.path.rsplit_once('.') {
            Some((instance, _)) if instance.contains('.') => {
                format!(" (of instance `{instance}`)")
            }
            _ => String::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Entry;

    #[test]
    fn an_entry_is_8_bytes_with_or_without_an_option() {
        assert_eq!(std::mem::size_of::<Entry>(), 8);
        assert_eq!(std::mem::size_of::<Option<Entry>>(), 8);
    }
}
