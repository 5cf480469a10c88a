//! Which of the main file's capsules `bgc check` flattens on their own: those the
//! checked model does not reach, so that a library, or a capsule no model uses yet,
//! gets the same diagnostics an instance would.
//!
//! Reach is read from the text (declaration kinds), not from what flattening
//! expanded: an instance refused for its size (R043) or its nesting still reaches
//! its capsule, whose text the model's check has then already reported on.

use bgc_parser::ast::{Item, Stmt};

use super::flatten::builtin_kind;
use super::imports::{ItemRef, Modules};

/// The item indices of the main file's capsules to flatten on their own, in the
/// order to check them. `model` is the item index of the checked model, if any;
/// whatever it reaches is left out. A capsule that another unreached capsule uses is
/// checked inside that one instead, so its mistakes are not reported twice; among
/// capsules that use each other in a cycle, the first in the file is checked.
pub fn unreached_capsules(modules: &Modules, model: Option<usize>) -> Vec<usize> {
    let Some(file) = modules.modules[0].ast.as_ref() else {
        return Vec::new();
    };
    let is_capsule =
        |index: usize| matches!(&file.items[index], Item::Component(c) if c.is_capsule);
    let uses: Vec<Vec<usize>> = (0..file.items.len())
        .map(|index| local_uses(modules, index))
        .collect();
    let mut reached = vec![false; file.items.len()];
    if let Some(model) = model {
        mark(&uses, model, &mut reached);
    }
    let mut used_by_another = vec![false; file.items.len()];
    for (index, used) in uses.iter().enumerate() {
        if is_capsule(index) && !reached[index] {
            for &other in used.iter().filter(|&&other| other != index) {
                used_by_another[other] = true;
            }
        }
    }
    let capsules = (0..file.items.len()).filter(|&index| is_capsule(index));
    let (roots, rest): (Vec<usize>, Vec<usize>) =
        capsules.partition(|&index| !used_by_another[index]);
    let mut order = Vec::new();
    for index in roots.into_iter().chain(rest) {
        if !reached[index] {
            order.push(index);
            mark(&uses, index, &mut reached);
        }
    }
    order
}

/// The main file's components that item `index` declares instances of.
fn local_uses(modules: &Modules, index: usize) -> Vec<usize> {
    let Some(Item::Component(component)) = modules.modules[0]
        .ast
        .as_ref()
        .map(|file| &file.items[index])
    else {
        return Vec::new();
    };
    let mut uses = Vec::new();
    for stmt in &component.body {
        let Stmt::Decl(decl) = stmt else { continue };
        if builtin_kind(&decl.kind.name).is_some() {
            continue;
        }
        if let Some(ItemRef::Component { module: 0, index }) = modules.item(0, &decl.kind.name)
            && !uses.contains(&index)
        {
            uses.push(index);
        }
    }
    uses
}

/// Mark `start` and everything it uses, transitively.
fn mark(uses: &[Vec<usize>], start: usize, reached: &mut [bool]) {
    let mut stack = vec![start];
    while let Some(index) = stack.pop() {
        if !std::mem::replace(&mut reached[index], true) {
            stack.extend(uses[index].iter().copied());
        }
    }
}
