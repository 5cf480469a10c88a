//! An element's bonds, held inside the element when there are at most three: every
//! one-port, two-port and most junctions (a chain's junctions join three bonds), so
//! a model of 10^5 cells does not allocate a list for each of its 6 * 10^5 elements.

use std::fmt;
use std::ops::Deref;

use super::BondId;

/// The bonds at an element, in port order; reads as a `[BondId]` (it derefs to one).
#[derive(Clone, Default)]
pub struct Ports(Repr);

#[derive(Clone)]
enum Repr {
    /// The first `len` ids are the ports; the rest are unused. 16 bytes in all.
    Inline {
        len: u8,
        ids: [BondId; Ports::INLINE],
    },
    /// More ports (a junction of four or more bonds): boxed, so that the inline form
    /// sets the size; a bare `Vec` would make every element's ports 24 bytes.
    #[allow(clippy::box_collection)]
    Heap(Box<Vec<BondId>>),
}

impl Default for Repr {
    fn default() -> Repr {
        Repr::Inline {
            len: 0,
            ids: [BondId(0); Ports::INLINE],
        }
    }
}

impl Ports {
    /// Up to this many ports are held inline.
    pub const INLINE: usize = 3;

    pub fn new() -> Ports {
        Ports::default()
    }

    pub fn push(&mut self, bond: BondId) {
        match &mut self.0 {
            Repr::Inline { len, ids } if usize::from(*len) < Ports::INLINE => {
                ids[usize::from(*len)] = bond;
                *len += 1;
            }
            Repr::Inline { ids, .. } => {
                let mut list = Vec::with_capacity(2 * Ports::INLINE);
                list.extend_from_slice(ids);
                list.push(bond);
                self.0 = Repr::Heap(Box::new(list));
            }
            Repr::Heap(list) => list.push(bond),
        }
    }

    pub fn as_slice(&self) -> &[BondId] {
        match &self.0 {
            Repr::Inline { len, ids } => &ids[..usize::from(*len)],
            Repr::Heap(list) => list,
        }
    }
}

impl Deref for Ports {
    type Target = [BondId];

    fn deref(&self) -> &[BondId] {
        self.as_slice()
    }
}

impl<'a> IntoIterator for &'a Ports {
    type Item = &'a BondId;
    type IntoIter = std::slice::Iter<'a, BondId>;

    fn into_iter(self) -> Self::IntoIter {
        self.as_slice().iter()
    }
}

impl fmt::Debug for Ports {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

impl PartialEq for Ports {
    fn eq(&self, other: &Ports) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl Eq for Ports {}

impl Extend<BondId> for Ports {
    fn extend<T: IntoIterator<Item = BondId>>(&mut self, bonds: T) {
        for bond in bonds {
            self.push(bond);
        }
    }
}

impl FromIterator<BondId> for Ports {
    fn from_iter<T: IntoIterator<Item = BondId>>(bonds: T) -> Ports {
        let mut ports = Ports::new();
        ports.extend(bonds);
        ports
    }
}

impl From<Vec<BondId>> for Ports {
    fn from(bonds: Vec<BondId>) -> Ports {
        bonds.into_iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ports_are_16_bytes() {
        assert_eq!(std::mem::size_of::<Ports>(), 16);
    }

    #[test]
    fn pushes_past_the_inline_three_keep_order() {
        let mut ports = Ports::new();
        assert!(ports.is_empty());
        for i in 0..5 {
            ports.push(BondId(10 + i));
            let expected: Vec<BondId> = (0..=i).map(|j| BondId(10 + j)).collect();
            assert_eq!(ports.as_slice(), expected.as_slice());
        }
        assert!(matches!(ports.0, Repr::Heap(_)));
        let three: Ports = [BondId(1), BondId(2), BondId(3)].into_iter().collect();
        assert!(matches!(three.0, Repr::Inline { len: 3, .. }));
        assert_eq!(three, Ports::from(vec![BondId(1), BondId(2), BondId(3)]));
        assert_ne!(three, Ports::from(vec![BondId(1), BondId(2)]));
    }
}
