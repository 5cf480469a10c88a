//! Loading the main file and everything it imports, and each file's item table.
//!
//! The `World` finds files; this module parses them, follows `use` lines depth-first,
//! reports import cycles and unknown names at the `use`, and builds per-file maps
//! from item names (local or imported) to their definitions.

use std::collections::HashMap;

use bgc_parser::ast::{self, Item};
use bgc_parser::{Diagnostic, FileId, Span};

use super::codes;
use super::flatten::builtin_kind;
use super::names::did_you_mean;
use crate::graph::Func;
use crate::world::{ImportError, World};

/// Files deeper than this in one import chain are refused (a cycle is found long
/// before; this only bounds the loader's recursion).
const MAX_IMPORT_DEPTH: usize = 128;

/// Where a name of a file's item table points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ItemRef {
    /// `modules[module].ast.items[index]`, a `fn`.
    Fn { module: usize, index: usize },
    /// `modules[module].ast.items[index]`, a `model` or `capsule`.
    Component { module: usize, index: usize },
    /// Imported from a file that failed to load: already reported, so uses of the
    /// name stay silent.
    Broken,
}

#[derive(Debug)]
pub struct Module {
    pub file: FileId,
    /// `None` when the file did not parse (its diagnostic is already reported).
    pub ast: Option<ast::File>,
    /// Item name → definition (local items and imports), with the defining span.
    pub items: HashMap<String, (ItemRef, Span)>,
}

/// Every loaded file; `modules[0]` is the main file.
#[derive(Debug)]
pub struct Modules {
    pub modules: Vec<Module>,
}

impl Modules {
    pub fn item(&self, module: usize, name: &str) -> Option<ItemRef> {
        self.modules[module].items.get(name).map(|(item, _)| *item)
    }

    fn ast_item(&self, module: usize, index: usize) -> &ast::Item {
        let file = self.modules[module]
            .ast
            .as_ref()
            .expect("an ItemRef points into a parsed file");
        &file.items[index]
    }

    pub fn fn_def(&self, module: usize, index: usize) -> &ast::FnDef {
        match self.ast_item(module, index) {
            Item::Fn(def) => def,
            _ => panic!("ItemRef::Fn does not point at a fn"),
        }
    }

    /// How many statements the components of every loaded file hold.
    pub fn statement_count(&self) -> usize {
        let files = self.modules.iter().filter_map(|m| m.ast.as_ref());
        files
            .flat_map(|file| &file.items)
            .map(|item| match item {
                Item::Component(component) => component.body.len(),
                Item::Fn(_) | Item::Use(_) => 0,
            })
            .sum()
    }

    pub fn component(&self, module: usize, index: usize) -> &ast::Component {
        match self.ast_item(module, index) {
            Item::Component(component) => component,
            _ => panic!("ItemRef::Component does not point at a component"),
        }
    }
}

/// Parse `main` and, transitively, every file it imports.
pub fn load(world: &mut dyn World, main: FileId, diags: &mut Vec<Diagnostic>) -> Modules {
    let mut loader = Loader {
        world,
        diags,
        modules: Vec::new(),
        by_file: HashMap::new(),
        stack: Vec::new(),
    };
    loader.load(main);
    Modules {
        modules: loader.modules,
    }
}

struct Loader<'w> {
    world: &'w mut dyn World,
    diags: &'w mut Vec<Diagnostic>,
    modules: Vec<Module>,
    by_file: HashMap<FileId, usize>,
    /// Modules being loaded, outermost first: an import of one of these is a cycle.
    stack: Vec<usize>,
}

impl Loader<'_> {
    fn load(&mut self, file: FileId) -> usize {
        let index = self.modules.len();
        let parsed = match bgc_parser::parse(self.world.source(file)) {
            Ok(parsed) => Some(parsed),
            Err(diag) => {
                self.diags.push(diag);
                None
            }
        };
        let mut items = HashMap::new();
        if let Some(parsed) = &parsed {
            self.declare_local_items(index, parsed, &mut items);
        }
        self.modules.push(Module {
            file,
            ast: None,
            items,
        });
        self.by_file.insert(file, index);
        self.stack.push(index);
        if let Some(parsed) = &parsed {
            for item in &parsed.items {
                if let Item::Use(use_item) = item {
                    self.import(index, use_item);
                }
            }
        }
        self.stack.pop();
        self.modules[index].ast = parsed;
        index
    }

    fn declare_local_items(
        &mut self,
        module: usize,
        parsed: &ast::File,
        items: &mut HashMap<String, (ItemRef, Span)>,
    ) {
        for (index, item) in parsed.items.iter().enumerate() {
            let (name, item_ref) = match item {
                Item::Use(_) => continue,
                Item::Fn(def) => (&def.name, ItemRef::Fn { module, index }),
                Item::Component(c) => (&c.name, ItemRef::Component { module, index }),
            };
            if let Some((_, first)) = items.get(name.name.as_str()) {
                self.diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_ITEM,
                        name.span,
                        format!("`{}` is defined more than once in this file", name.name),
                    )
                    .with_secondary(*first, "first defined here"),
                );
                continue;
            }
            if let Some(diag) = builtin_clash(item) {
                self.diags.push(diag);
                continue;
            }
            if let Item::Fn(def) = item {
                self.diags.extend(repeated_fn_params(def));
            }
            items.insert(name.name.to_string(), (item_ref, name.span));
        }
    }

    fn import(&mut self, module: usize, use_item: &ast::Use) {
        let path: Vec<String> = use_item.module.iter().map(|i| i.name.to_string()).collect();
        let path_span = path_span(use_item);
        let target = self.resolve_module(module, &path, path_span);
        for name in &use_item.names {
            let item_ref = match target {
                None => ItemRef::Broken,
                Some(target) => match self.exported_item(target, &path, name) {
                    Some(item_ref) => item_ref,
                    None => continue,
                },
            };
            let items = &mut self.modules[module].items;
            if let Some((_, first)) = items.get(name.name.as_str()) {
                self.diags.push(
                    Diagnostic::error(
                        codes::IMPORT_CLASH,
                        name.span,
                        format!(
                            "`{}` is already defined or imported in this file",
                            name.name
                        ),
                    )
                    .with_secondary(*first, "first defined here"),
                );
                continue;
            }
            items.insert(name.name.to_string(), (item_ref, name.span));
        }
    }

    /// The loaded module for `use path::…`, or `None` after reporting why not.
    fn resolve_module(&mut self, module: usize, path: &[String], span: Span) -> Option<usize> {
        let from = self.modules[module].file;
        let shown = path.join("::");
        let file = match self.world.import(from, path) {
            Ok(file) => file,
            Err(ImportError::NotFound { tried }) => {
                let mut diag = Diagnostic::error(
                    codes::UNKNOWN_MODULE,
                    span,
                    format!("cannot find module `{shown}`"),
                );
                if !tried.is_empty() {
                    diag = diag.with_note(format!("looked for: {}", tried.join(", ")));
                }
                self.diags.push(diag);
                return None;
            }
            Err(ImportError::Unreadable { path, reason }) => {
                self.diags.push(Diagnostic::error(
                    codes::UNKNOWN_MODULE,
                    span,
                    format!("cannot read module `{shown}` ({path}): {reason}"),
                ));
                return None;
            }
        };
        if let Some(&loaded) = self.by_file.get(&file) {
            if let Some(position) = self.stack.iter().position(|m| *m == loaded) {
                let mut chain: Vec<String> = self.stack[position..]
                    .iter()
                    .map(|m| self.world.source(self.modules[*m].file).name.clone())
                    .collect();
                chain.push(self.world.source(file).name.clone());
                self.diags.push(
                    Diagnostic::error(
                        codes::IMPORT_CYCLE,
                        span,
                        format!("import cycle: {}", chain.join(" -> ")),
                    )
                    .with_hint("move the shared items into a third file that both import"),
                );
                return None;
            }
            return self.modules[loaded].ast.is_some().then_some(loaded);
        }
        if self.stack.len() >= MAX_IMPORT_DEPTH {
            self.diags.push(Diagnostic::error(
                codes::NESTING_TOO_DEEP,
                span,
                format!("imports are nested more than {MAX_IMPORT_DEPTH} files deep"),
            ));
            return None;
        }
        let loaded = self.load(file);
        self.modules[loaded].ast.is_some().then_some(loaded)
    }

    /// An item defined in `target` itself (imports are not re-exported).
    fn exported_item(
        &mut self,
        target: usize,
        path: &[String],
        name: &ast::Ident,
    ) -> Option<ItemRef> {
        let target_ast = self.modules[target]
            .ast
            .as_ref()
            .expect("resolve_module returns parsed modules");
        fn local(item: &Item) -> Option<&str> {
            match item {
                Item::Fn(def) => Some(def.name.name.as_str()),
                Item::Component(c) => Some(c.name.name.as_str()),
                Item::Use(_) => None,
            }
        }
        match self.modules[target].items.get(name.name.as_str()) {
            Some((item_ref, _)) if item_ref_is_local(*item_ref, target) => Some(*item_ref),
            _ => {
                let available: Vec<&str> = target_ast.items.iter().filter_map(local).collect();
                let mut diag = Diagnostic::error(
                    codes::UNKNOWN_IMPORT,
                    name.span,
                    format!("module `{}` has no item `{}`", path.join("::"), name.name),
                );
                if let Some(hint) = did_you_mean(&name.name, available.iter().copied()) {
                    diag = diag.with_hint(hint);
                } else if !available.is_empty() {
                    diag = diag.with_note(format!("it defines: {}", available.join(", ")));
                }
                self.diags.push(diag);
                None
            }
        }
    }
}

/// The error for a `fn` named like a built-in function or a capsule named like a
/// built-in element kind: calls and declarations resolve the built-in first, so the
/// user's definition would be ignored without a word.
fn builtin_clash(item: &Item) -> Option<Diagnostic> {
    let (name, what, hint) = match item {
        Item::Fn(def)
            if def.name.name == "noevent" || Func::from_name(&def.name.name).is_some() =>
        {
            (&def.name, "function", "rename the function, e.g. `my_")
        }
        Item::Component(c) if c.is_capsule && builtin_kind(&c.name.name).is_some() => {
            (&c.name, "element kind", "rename the capsule, e.g. `My")
        }
        _ => return None,
    };
    Some(
        Diagnostic::error(
            codes::BUILTIN_NAME,
            name.span,
            format!(
                "`{}` is a built-in {what}; a definition cannot take its name",
                name.name
            ),
        )
        .with_hint(format!("{hint}{}`", name.name)),
    )
}

/// An error for each parameter of `def` that repeats an earlier one: the body could
/// read only one of them, so `fn f(x, x) = x` would silently drop an argument.
fn repeated_fn_params(def: &ast::FnDef) -> Vec<Diagnostic> {
    let mut diags = Vec::new();
    for (i, param) in def.params.iter().enumerate() {
        if let Some(first) = def.params[..i].iter().find(|p| p.name == param.name) {
            diags.push(
                Diagnostic::error(
                    codes::DUPLICATE_ARGUMENT,
                    param.span,
                    format!(
                        "function `{}` names its parameter `{}` twice",
                        def.name.name, param.name
                    ),
                )
                .with_secondary(first.span, "first named here")
                .with_hint("give each parameter its own name"),
            );
        }
    }
    diags
}

fn item_ref_is_local(item_ref: ItemRef, module: usize) -> bool {
    match item_ref {
        ItemRef::Fn { module: m, .. } | ItemRef::Component { module: m, .. } => m == module,
        ItemRef::Broken => false,
    }
}

fn path_span(use_item: &ast::Use) -> Span {
    match (use_item.module.first(), use_item.module.last()) {
        (Some(first), Some(last)) => first.span.to(last.span),
        _ => use_item.span,
    }
}
