//! Predicting how many elements and instances a capsule flattens to, before flattening
//! it: a capsule tree that doubles at each level (A2 holds two A1, …, A40 two A39)
//! would otherwise try to build 2^40 of them and run out of memory instead of saying why.

use std::collections::HashMap;

use bgc_parser::ast::Stmt;

use super::flatten::builtin_kind;
use super::imports::{ItemRef, Modules};

/// The most elements and capsule instances one flattened model may hold (R043 above
/// it). The largest model
/// we benchmark, the 10^5-cell chain, has 0.6 million; ten million leaves a factor
/// of about 16 for bigger real models while the front end's tables (~0.5 kB per
/// element with names, laws and scope entries) still fit in a few GB, and a model of
/// this size would already take minutes in the later stages.
pub const MAX_ELEMENTS: u64 = 10_000_000;

/// What one capsule instance counts against [`MAX_ELEMENTS`]: its scope, name maps and
/// record cost about 16 elements' worth of time and memory (measured: 2^21 empty
/// instances took 20.8 s and 1.2 GB to flatten, counted as one each they passed the
/// cap).
pub const INSTANCE_COST: u64 = 16;

/// A capsule by (module, item index).
pub type CapsuleRef = (usize, usize);

/// Element counts per capsule, each computed once (saturating, so 2^40 and more stay
/// representable as "too many").
#[derive(Debug, Default)]
pub struct Sizes {
    known: HashMap<CapsuleRef, u64>,
}

/// One capsule being counted: where its walk is and what it has counted so far.
struct Frame {
    capsule: CapsuleRef,
    next_stmt: usize,
    count: u64,
}

impl Sizes {
    /// How many elements and instances an instance of `capsule` flattens to, nested
    /// instances included (the instance itself is counted by its parent). A capsule on its own instantiation path counts as empty: the cycle is
    /// reported by flattening (R023), and an undercount never refuses a model wrongly.
    /// The walk keeps its own stack, so deep nesting cannot exhaust the thread's.
    pub fn of(&mut self, modules: &Modules, capsule: CapsuleRef) -> u64 {
        if let Some(&size) = self.known.get(&capsule) {
            return size;
        }
        let mut stack = vec![Frame {
            capsule,
            next_stmt: 0,
            count: 0,
        }];
        while let Some(frame) = stack.last_mut() {
            let (module, index) = frame.capsule;
            let body = &modules.component(module, index).body;
            let Some(stmt) = body.get(frame.next_stmt) else {
                let done = stack.pop().expect("the loop holds a frame");
                self.known.insert(done.capsule, done.count);
                if let Some(parent) = stack.last_mut() {
                    parent.count = parent.count.saturating_add(done.count);
                }
                continue;
            };
            frame.next_stmt += 1;
            let Stmt::Decl(decl) = stmt else { continue };
            // An element costs one unit, an instance INSTANCE_COST plus what its capsule
            // holds, a declaration of an unknown kind one (a diagnostic each time it is
            // flattened). Counting only elements let a doubling tree of capsules that
            // hold nothing but unknown names through: 2^37 empty instances.
            if builtin_kind(&decl.kind.name).is_some() {
                frame.count = frame.count.saturating_add(1);
                continue;
            }
            let Some(ItemRef::Component { module, index }) = modules.item(module, &decl.kind.name)
            else {
                frame.count = frame.count.saturating_add(1);
                continue;
            };
            let child = (module, index);
            if !modules.component(module, index).is_capsule {
                frame.count = frame.count.saturating_add(1);
                continue;
            }
            frame.count = frame.count.saturating_add(INSTANCE_COST);
            if let Some(&size) = self.known.get(&child) {
                frame.count = frame.count.saturating_add(size);
            } else if !stack.iter().any(|f| f.capsule == child) {
                stack.push(Frame {
                    capsule: child,
                    next_stmt: 0,
                    count: 0,
                });
            }
        }
        self.known.get(&capsule).copied().unwrap_or(0)
    }

    /// The capsules that hold the bulk of `capsule`'s elements, outermost first: at
    /// each level the child capsule whose instances hold the most, with how many
    /// instances of it there are. Only counted capsules are followed.
    pub fn bulk_path(&self, modules: &Modules, capsule: CapsuleRef) -> Vec<(CapsuleRef, u64)> {
        let mut path = Vec::new();
        let mut current = capsule;
        // Bounded by the number of counted capsules: a cycle counts as empty.
        for _ in 0..self.known.len() {
            let (module, index) = current;
            let mut per_child: Vec<(CapsuleRef, u64)> = Vec::new();
            for stmt in &modules.component(module, index).body {
                let Stmt::Decl(decl) = stmt else { continue };
                if let Some(ItemRef::Component { module, index }) =
                    modules.item(module, &decl.kind.name)
                    && self.known.contains_key(&(module, index))
                {
                    match per_child.iter_mut().find(|(c, _)| *c == (module, index)) {
                        Some((_, n)) => *n += 1,
                        None => per_child.push(((module, index), 1)),
                    }
                }
            }
            let Some(&(child, n)) = per_child.iter().max_by_key(|(c, n)| {
                (
                    self.known.get(c).copied().unwrap_or(0).saturating_mul(*n),
                    std::cmp::Reverse(c.1),
                )
            }) else {
                break;
            };
            if self.known.get(&child).copied().unwrap_or(0) == 0 {
                break;
            }
            path.push((child, n));
            current = child;
        }
        path
    }
}
