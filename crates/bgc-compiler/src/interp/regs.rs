//! The register buffer. Models with at most [`SMALL`] registers get a fixed-size
//! array indexed by `u16`, so the hot loop needs no bounds checks (the index type
//! proves them); larger models use a plain slice with checked indexing.

use super::program::Reg;

/// Register count of the fixed-size buffer: every `u16` is an index into it.
pub(super) const SMALL: usize = 1 << 16;

/// Register reads and writes, checked or proven in bounds.
pub(super) trait Regs {
    fn get(&self, r: Reg) -> f64;
    fn set(&mut self, r: Reg, v: f64);
    fn slice(&mut self) -> &mut [f64];
}

impl Regs for [f64; SMALL] {
    #[inline(always)]
    fn get(&self, r: Reg) -> f64 {
        // Only programs with fewer than SMALL registers run on this buffer (see
        // `Buffer::new`), so truncating to u16 never changes an index.
        debug_assert!((r as usize) < SMALL);
        self[r as u16 as usize]
    }

    #[inline(always)]
    fn set(&mut self, r: Reg, v: f64) {
        debug_assert!((r as usize) < SMALL);
        self[r as u16 as usize] = v;
    }

    #[inline(always)]
    fn slice(&mut self) -> &mut [f64] {
        self
    }
}

impl Regs for [f64] {
    #[inline(always)]
    fn get(&self, r: Reg) -> f64 {
        self[r as usize]
    }

    #[inline(always)]
    fn set(&mut self, r: Reg, v: f64) {
        self[r as usize] = v;
    }

    #[inline(always)]
    fn slice(&mut self) -> &mut [f64] {
        self
    }
}

/// A program's registers: the fixed-size array when they fit, else a vector.
pub(super) enum Buffer {
    Small(Box<[f64; SMALL]>),
    Large(Vec<f64>),
}

impl Buffer {
    /// `values` (one per register), in the buffer that fits them.
    pub fn new(mut values: Vec<f64>) -> Buffer {
        if values.len() > SMALL {
            return Buffer::Large(values);
        }
        values.resize(SMALL, 0.0);
        match values.into_boxed_slice().try_into() {
            Ok(array) => Buffer::Small(array),
            // The length was just set to SMALL.
            Err(_) => unreachable!("a boxed slice of SMALL values is an array"),
        }
    }

    pub fn slice(&self) -> &[f64] {
        match self {
            Buffer::Small(a) => &a[..],
            Buffer::Large(v) => v,
        }
    }

    pub fn slice_mut(&mut self) -> &mut [f64] {
        match self {
            Buffer::Small(a) => &mut a[..],
            Buffer::Large(v) => v,
        }
    }
}
