//! Moving a call's states into the registers and its results out: how, for each plan,
//! is decided once when the program is built, so a call makes one choice and copies.

use super::plan::{Layout, Plan};
use super::program::Reg;
use super::regs::Regs;

/// Fewer values than this are copied inline rather than by `copy_from_slice`
/// (a memcpy call).
const FEW: usize = 16;

/// Where `x` goes.
#[derive(Clone, Debug)]
pub(super) enum Load {
    /// Side by side from register `at`.
    Block { at: usize, n: usize },
    /// In the block from `at`, lane by lane as `layout` places them.
    Laid { at: usize, n: usize, layout: Layout },
    /// `x[i]` into register `regs[i]`.
    Each(Box<[Reg]>),
}

/// Where the results come from.
#[derive(Clone, Debug)]
pub(super) enum Store {
    Block { at: usize, n: usize },
    Laid { at: usize, n: usize, layout: Layout },
    Each(Box<[Reg]>),
}

impl Load {
    /// How `plan` loads states whose lowered registers are `states`.
    pub fn new(plan: &Plan, states: &[Reg]) -> Load {
        let n = states.len();
        match (plan.states, contiguous(states)) {
            (Some((at, layout)), _) if layout.k == 1 => Load::Block { at, n },
            (Some((at, layout)), _) => Load::Laid { at, n, layout },
            (None, Some(at)) => Load::Block { at, n },
            (None, None) => Load::Each(states.into()),
        }
    }

    /// The register of each state.
    pub fn targets(&self) -> Vec<usize> {
        match *self {
            Load::Block { at, n } => (at..at + n).collect(),
            Load::Laid { at, n, layout } => (0..n).map(|i| at + layout.at(i, n)).collect(),
            Load::Each(ref regs) => regs.iter().map(|&r| r as usize).collect(),
        }
    }

    /// `x` (as many values as there are, up to the state count) into `r`.
    #[inline(always)]
    pub fn run<R: Regs + ?Sized>(&self, r: &mut R, x: &[f64]) {
        match *self {
            Load::Block { at, n } => {
                let m = n.min(x.len());
                copy(&mut r.slice()[at..at + m], &x[..m]);
            }
            Load::Laid { at, n, layout } => {
                let block = &mut r.slice()[at..at + n];
                match x.get(..n) {
                    Some(x) => spread(x, block, layout),
                    // Too few values (never from the runtime): those there, one by one.
                    None => (x.iter().enumerate()).for_each(|(i, &v)| block[layout.at(i, n)] = v),
                }
            }
            Load::Each(ref regs) => {
                for (&reg, &v) in regs.iter().zip(x) {
                    r.set(reg, v);
                }
            }
        }
    }
}

impl Store {
    /// How `plan`'s results are read.
    pub fn new(plan: &Plan) -> Store {
        let (at, n, layout) = (plan.out, plan.n_out, plan.out_layout);
        match &plan.gather {
            Some(regs) => Store::Each(regs.as_slice().into()),
            None if layout.k == 1 => Store::Block { at, n },
            None => Store::Laid { at, n, layout },
        }
    }

    /// The register of each result.
    pub fn sources(&self) -> Vec<usize> {
        match *self {
            Store::Block { at, n } => (at..at + n).collect(),
            Store::Laid { at, n, layout } => (0..n).map(|i| at + layout.at(i, n)).collect(),
            Store::Each(ref regs) => regs.iter().map(|&r| r as usize).collect(),
        }
    }

    /// The results (as many as `out` has room for) from `r` into `out`.
    #[inline(always)]
    pub fn run<R: Regs + ?Sized>(&self, r: &mut R, out: &mut [f64]) {
        match *self {
            Store::Block { at, n } => {
                let m = n.min(out.len());
                copy(&mut out[..m], &r.slice()[at..at + m]);
            }
            Store::Laid { at, n, layout } => {
                let block = &r.slice()[at..at + n];
                match out.get_mut(..n) {
                    Some(out) => collect(block, out, layout),
                    // Room for fewer (never from the runtime): those, one by one.
                    None => {
                        (out.iter_mut().enumerate()).for_each(|(i, o)| *o = block[layout.at(i, n)])
                    }
                }
            }
            Store::Each(ref regs) => {
                for (o, &reg) in out.iter_mut().zip(regs.iter()) {
                    *o = r.get(reg);
                }
            }
        }
    }
}

/// The first of `regs` when they are consecutive.
pub(super) fn contiguous(regs: &[Reg]) -> Option<usize> {
    let first = *regs.first()? as usize;
    let consecutive = regs
        .iter()
        .enumerate()
        .all(|(i, &r)| r as usize == first + i);
    consecutive.then_some(first)
}

/// `src` into `dst` (the same length).
#[inline(always)]
fn copy(dst: &mut [f64], src: &[f64]) {
    if dst.len() >= FEW {
        dst.copy_from_slice(src);
    } else {
        copy_few(dst, src);
    }
}

/// `x` into `block` as `layout` places it (lane by lane).
fn spread(x: &[f64], block: &mut [f64], layout: Layout) {
    let k = layout.k as usize;
    let m = x.len() / k;
    if k == 2 {
        let (a, b) = block.split_at_mut(m);
        for ((&[p, q], a), b) in x.as_chunks::<2>().0.iter().zip(a).zip(b) {
            (*a, *b) = (p, q);
        }
        return;
    }
    for (lane, dst) in block.chunks_exact_mut(m.max(1)).enumerate() {
        for (d, &v) in dst.iter_mut().zip(x[lane..].iter().step_by(k)) {
            *d = v;
        }
    }
}

/// The inverse of [`spread`]: `block`, laid out by `layout`, into `out` in order.
fn collect(block: &[f64], out: &mut [f64], layout: Layout) {
    let k = layout.k as usize;
    let m = out.len() / k;
    if k == 2 {
        let (a, b) = block.split_at(m);
        for ((pair, &a), &b) in out.as_chunks_mut::<2>().0.iter_mut().zip(a).zip(b) {
            *pair = [a, b];
        }
        return;
    }
    for (lane, src) in block.chunks_exact(m.max(1)).enumerate() {
        for (o, &v) in out[lane..].iter_mut().step_by(k).zip(src) {
            *o = v;
        }
    }
}

/// `src` into `dst` (the same length), four per move: a few values are cheaper copied
/// inline than through a memcpy call, and groups of four took the bicycle 30
/// instructions per call fewer than one value at a time (950 -> 920).
#[inline(always)]
fn copy_few(dst: &mut [f64], src: &[f64]) {
    let (d4, d_rest) = dst.as_chunks_mut::<4>();
    let (s4, s_rest) = src.as_chunks::<4>();
    for (d, s) in d4.iter_mut().zip(s4) {
        *d = *s;
    }
    for (d, &v) in d_rest.iter_mut().zip(s_rest) {
        *d = v;
    }
}
