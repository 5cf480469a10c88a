//! The front end: parse the main file and its imports, pick the model, flatten it
//! into a [`BondGraph`](crate::graph::BondGraph) and run the structural checks.
//!
//! Flattening runs in two phases so that any expression may read any name of its
//! scope regardless of declaration order: `flatten` walks the model and every
//! capsule instance, declaring names and joining bonds; then `exprs` lowers every
//! queued expression (params, signals, element laws), params are put in dependency
//! order, and the experiment block is read. Every independent error is reported; the
//! graph is returned only when there is none.

mod bonds;
mod checks;
pub mod codes;
mod docs;
mod elements;
mod experiment;
mod exprs;
mod flatten;
mod functions;
mod imports;
mod library;
mod names;
mod params;
mod print;
mod scope;
mod signals;
mod size;
mod units;

#[cfg(test)]
mod library_tests;
#[cfg(test)]
mod tests;

use bgc_parser::ast::Item;
use bgc_parser::{Diagnostic, FileId, Span, has_errors};

pub use docs::{ItemDoc, ItemKind, ParamDoc, PortDoc, SignalDoc, library_items};
pub(crate) use params::{eval_const, param_values};
pub use print::print_graph;
pub use units::si_factor;

use crate::graph::BondGraph;
use crate::world::World;
use exprs::{Ctx, Limit};
use flatten::{Flattener, Pending};
use imports::{ItemRef, Modules};

/// Parse, resolve and flatten the model `model` of file `main` (or its only model).
/// Returns the graph when there are no errors, and every diagnostic (warnings too).
pub fn lower(
    world: &mut dyn World,
    main: FileId,
    model: Option<&str>,
) -> (Option<BondGraph>, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let modules = imports::load(world, main, &mut diags);
    let Some((module, index)) = pick_model(&modules, main, world, model, &mut diags) else {
        return (None, diags);
    };
    let recursive = functions::recursive_functions(&modules, &mut diags);
    let graph = flatten(&modules, module, index, recursive, &mut diags);
    drop_in_background(modules);
    let graph = (!has_errors(&diags)).then_some(graph);
    (graph, diags)
}

/// What `bgc check` gets from the front end: the model as [`lower`] gives it, and
/// what flattening the file's other capsules on their own said.
#[derive(Debug)]
pub struct Checked {
    /// The model's flat graph when it has no errors; `None` also when the file is a
    /// library (no model, none asked for).
    pub graph: Option<BondGraph>,
    /// Loading, resolving and flattening the model (warnings too).
    pub diags: Vec<Diagnostic>,
    /// Each capsule of the main file that the model does not reach, flattened alone.
    pub capsules: Vec<Diagnostic>,
}

/// [`lower`] for `bgc check`: also lower every function of `main` on its own, and
/// flatten every capsule of `main` that the model does not reach, once, with its
/// defaults and its ports left open (a parameter without a default stays unset, as
/// no front-end check reads a value). A file without a model
/// is a library: its capsules are checked and no model is asked for. Together the
/// capsules flattened alone get one model's size cap; those past it get a note.
pub fn check(world: &mut dyn World, main: FileId, model: Option<&str>) -> Checked {
    let mut diags = Vec::new();
    let modules = imports::load(world, main, &mut diags);
    let library = model.is_none() && model_count(&modules) == 0;
    let picked = if library {
        None
    } else {
        match pick_model(&modules, main, world, model, &mut diags) {
            Some(picked) => Some(picked),
            None => {
                return Checked {
                    graph: None,
                    diags,
                    capsules: Vec::new(),
                };
            }
        }
    };
    let recursive = functions::recursive_functions(&modules, &mut diags);
    let graph = picked
        .map(|(module, index)| flatten(&modules, module, index, recursive.clone(), &mut diags));
    let graph = graph.filter(|_| !has_errors(&diags));
    let mut capsules = Vec::new();
    // Each flattening stops at the size cap, but a file of many large capsules would
    // pay it once per capsule: together they get the cap of one model.
    let mut sizes = size::Sizes::default();
    let mut spent: u64 = 0;
    for index in library::unreached_capsules(&modules, picked.map(|(_, index)| index)) {
        if spent >= size::MAX_ELEMENTS {
            let component = modules.component(0, index);
            capsules.push(Diagnostic::note(
                codes::MODEL_TOO_LARGE,
                component.name.span,
                format!(
                    "capsule `{}` is not checked on its own: the capsules checked before it already flatten to the size cap of {}",
                    component.name.name,
                    size::MAX_ELEMENTS
                ),
            ));
            continue;
        }
        spent = spent.saturating_add(sizes.of(&modules, (0, index)).min(size::MAX_ELEMENTS));
        flatten(&modules, 0, index, recursive.clone(), &mut capsules);
    }
    // Every function of the file on its own: one that nothing calls would otherwise go
    // unchecked. A called one said the same from its calls, dropped as repeats below.
    check_functions(&modules, recursive, &mut capsules);
    drop_in_background(modules);
    // An imported capsule that the model and a capsule both use says the same twice.
    let capsules = distinct_after(&diags, capsules);
    Checked {
        graph,
        diags,
        capsules,
    }
}

/// Lower the body of each function of the main file once on its own (see
/// `Flattener::check_fn_alone`).
fn check_functions(
    modules: &Modules,
    recursive: std::collections::HashSet<(usize, usize)>,
    diags: &mut Vec<Diagnostic>,
) {
    let Some(file) = modules.modules[0].ast.as_ref() else {
        return;
    };
    let fns: Vec<(usize, Span)> = file
        .items
        .iter()
        .enumerate()
        .filter_map(|(index, item)| match item {
            Item::Fn(def) => Some((index, def.span)),
            _ => None,
        })
        .collect();
    let Some(&(_, span)) = fns.first() else {
        return;
    };
    let mut flattener = Flattener::new(modules, "", span);
    flattener.recursive_fns = recursive;
    for (index, _) in fns {
        flattener.check_fn_alone(0, index);
    }
    diags.extend(distinct(std::mem::take(&mut flattener.diags)));
}

/// How many models the main file defines.
fn model_count(modules: &Modules) -> usize {
    let Some(file) = modules.modules[0].ast.as_ref() else {
        return 0;
    };
    let models = file.items.iter().filter(|item| match item {
        Item::Component(c) => !c.is_capsule,
        _ => false,
    });
    models.count()
}

/// Flatten the component `index` of `module` and check the graph: the model, or a
/// capsule on its own.
fn flatten(
    modules: &Modules,
    module: usize,
    index: usize,
    recursive: std::collections::HashSet<(usize, usize)>,
    diags: &mut Vec<Diagnostic>,
) -> BondGraph {
    let component = modules.component(module, index);
    let mut flattener = Flattener::new(modules, &component.name.name, component.span);
    flattener.recursive_fns = recursive;
    let scope = if component.is_capsule {
        flattener.instantiate_alone(module, index)
    } else {
        flattener.instantiate(module, component, String::new(), None, None)
    };
    flattener.check_structure();
    lower_pending(&mut flattener);
    flattener.lower_elements();
    params::order_params(&mut flattener.graph, &mut flattener.diags);
    flattener.lower_experiment(scope);
    flattener.check_orientation();
    diags.extend(distinct(std::mem::take(&mut flattener.diags)));
    flattener.graph
}

/// The diagnostics without repeats: a mistake in a capsule's text is met once per
/// instance, and a capsule instantiated 2^16 times must not print it 2^16 times.
/// Two diagnostics repeat each other when code, primary span and message agree.
fn distinct(diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    distinct_after(&[], diags)
}

/// `diags` without repeats, of each other or of one in `earlier`. The one kept names
/// the first instance it was met in (its labels); one met in other instances too says
/// in how many more, so that the label does not read as the only place.
fn distinct_after(earlier: &[Diagnostic], diags: Vec<Diagnostic>) -> Vec<Diagnostic> {
    use std::collections::hash_map::Entry;
    let key = |d: &Diagnostic| (d.code, d.primary.span, d.message.clone());
    // The index of the kept diagnostic, or `None` for one of `earlier`.
    let mut seen: std::collections::HashMap<_, Option<usize>> =
        earlier.iter().map(|d| (key(d), None)).collect();
    let mut kept: Vec<(Diagnostic, usize)> = Vec::new();
    for diag in diags {
        match seen.entry(key(&diag)) {
            Entry::Vacant(slot) => {
                slot.insert(Some(kept.len()));
                kept.push((diag, 0));
            }
            Entry::Occupied(slot) => {
                if let Some(index) = *slot.get()
                    && kept[index].0.secondary != diag.secondary
                {
                    kept[index].1 += 1;
                }
            }
        }
    }
    kept.into_iter()
        .map(|(diag, others)| match others {
            0 => diag,
            1 => diag.with_note("the same in 1 other instance of the capsule"),
            n => diag.with_note(format!("the same in {n} other instances of the capsule")),
        })
        .collect()
}

/// Statements above which the syntax trees are freed on a thread of their own.
const BACKGROUND_DROP_STMTS: usize = 10_000;

/// Free the syntax trees of a large model off the caller's thread. A tree of 10^5
/// cells is over a million small allocations, and freeing them took a third of
/// `lower` after parsing; nothing waits for it, so on a second core it overlaps the
/// next stage. Small models are freed in place, where a thread would cost more.
fn drop_in_background(modules: Modules) {
    if modules.statement_count() < BACKGROUND_DROP_STMTS {
        return;
    }
    // If no thread can be started, the closure, and with it the trees, is dropped
    // here instead.
    let _ = std::thread::Builder::new()
        .name("bgc-free-ast".to_string())
        .spawn(move || drop(modules));
}

fn lower_pending(flattener: &mut Flattener<'_>) {
    let pending = std::mem::take(&mut flattener.pending);
    for item in pending {
        let first_diag = flattener.diags.len();
        let scope = match item {
            Pending::Param { scope, .. } | Pending::Signal { scope, .. } => scope,
        };
        match item {
            Pending::Param { id, value, scope } => {
                let what = format!(
                    "the parameter `{}`",
                    flattener.graph.params[id.index()].name
                );
                let mut ctx = Ctx::new(
                    scope,
                    None,
                    Limit::Constant {
                        code: codes::PARAM_NOT_CONSTANT,
                        what,
                    },
                );
                flattener.graph.params[id.index()].value = flattener.lower_expr(value, &mut ctx);
            }
            Pending::Signal { id, value, scope } => {
                let mut ctx = Ctx::new(scope, None, Limit::Any);
                flattener.graph.signals[id.index()].value = flattener.lower_expr(value, &mut ctx);
            }
        }
        flattener.place_since(first_diag, flattener.scopes[scope].instance);
    }
}

/// Whether `diag` is a model-selection error (R006) that the command line must fix:
/// `--model` names no model of the file, or is missing where the file holds several.
/// `pick_model` gives exactly these a note listing the file's models (or saying it
/// has none); the R006 without one, a file with no model run without `--model`, is
/// the file's problem, a model error.
pub fn is_model_flag_mistake(diag: &Diagnostic) -> bool {
    diag.code == codes::MODEL_SELECTION
        && diag.severity == bgc_parser::Severity::Error
        && !diag.notes.is_empty()
}

/// The model to flatten: the named one, or the file's only model.
fn pick_model(
    modules: &Modules,
    main: FileId,
    world: &dyn World,
    wanted: Option<&str>,
    diags: &mut Vec<Diagnostic>,
) -> Option<(usize, usize)> {
    let file = modules.modules[0].ast.as_ref()?;
    let models: Vec<(usize, &str)> = file
        .items
        .iter()
        .enumerate()
        .filter_map(|(i, item)| match item {
            Item::Component(c) if !c.is_capsule => Some((i, c.name.name.as_str())),
            _ => None,
        })
        .collect();
    let names: Vec<&str> = models.iter().map(|(_, n)| *n).collect();
    let listing = if names.is_empty() {
        "it defines no model".to_string()
    } else {
        format!("its models: {}", names.join(", "))
    };
    let file_name = &world.source(main).name;
    let span = Span::new(main, 0, 0);
    match wanted {
        Some(name) => {
            if let Some((index, _)) = models.iter().find(|(_, n)| *n == name) {
                return Some((0, *index));
            }
            let what = match modules.item(0, name) {
                Some(ItemRef::Component { .. }) => {
                    format!("`{name}` in `{file_name}` is a capsule, not a model")
                }
                _ => format!("`{file_name}` has no model `{name}`"),
            };
            diags.push(Diagnostic::error(codes::MODEL_SELECTION, span, what).with_note(listing));
            None
        }
        None => match models.as_slice() {
            [(index, _)] => Some((0, *index)),
            [] => {
                diags.push(
                    Diagnostic::error(
                        codes::MODEL_SELECTION,
                        span,
                        format!("`{file_name}` has no model to flatten"),
                    )
                    .with_hint(
                        "add `model Name { … }`; a library is checked with `bgc check` and listed with `bgc doc`",
                    ),
                );
                None
            }
            _ => {
                diags.push(
                    Diagnostic::error(
                        codes::MODEL_SELECTION,
                        span,
                        format!("`{file_name}` has several models"),
                    )
                    .with_note(listing)
                    .with_hint("pick one with `--model NAME`"),
                );
                None
            }
        },
    }
}
