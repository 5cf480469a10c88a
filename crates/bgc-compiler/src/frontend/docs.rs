//! `bgc doc`: the capsules, functions and models of one file with their `///` docs,
//! ports (and which way power crosses them), params, inputs and outputs.

use bgc_parser::ast::{self, Item, Stmt};
use bgc_parser::{Diagnostic, FileId, Source, Span};

use super::imports;
use crate::world::World;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ItemKind {
    Capsule,
    Model,
    Function,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PortDoc {
    pub name: String,
    pub doc: Option<String>,
    /// `Some(true)` when power enters at this port (`p -> x` inside), `Some(false)`
    /// when it leaves, `None` when the capsule has no (single) inside bond for it.
    pub enters: Option<bool>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ParamDoc {
    pub name: String,
    pub doc: Option<String>,
    /// The default expression as written (`20 [kN/m]`), if any.
    pub default: Option<String>,
    /// The unit of a plain `number [unit]` default, as written (`kN/m`).
    pub unit: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SignalDoc {
    pub name: String,
    pub doc: Option<String>,
    /// The expression as written (an input's default, an output's definition).
    pub value: Option<String>,
}

/// One documented item of a file.
#[derive(Clone, Debug, PartialEq)]
pub struct ItemDoc {
    pub kind: ItemKind,
    pub name: String,
    pub doc: Option<String>,
    /// A function's parameter names.
    pub fn_params: Vec<String>,
    pub ports: Vec<PortDoc>,
    pub params: Vec<ParamDoc>,
    pub inputs: Vec<SignalDoc>,
    pub outputs: Vec<SignalDoc>,
    pub span: Span,
}

/// The items defined in `main` (imports are loaded and checked, not listed).
pub fn library_items(world: &mut dyn World, main: FileId) -> (Vec<ItemDoc>, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let modules = imports::load(world, main, &mut diags);
    let Some(file) = &modules.modules[0].ast else {
        return (Vec::new(), diags);
    };
    let source = world.source(main);
    let items = file
        .items
        .iter()
        .filter_map(|item| item_doc(source, item))
        .collect();
    (items, diags)
}

fn text(source: &Source, span: Span) -> String {
    source
        .text
        .get(span.range())
        .unwrap_or_default()
        .to_string()
}

fn item_doc(source: &Source, item: &Item) -> Option<ItemDoc> {
    match item {
        Item::Use(_) => None,
        Item::Fn(def) => Some(ItemDoc {
            kind: ItemKind::Function,
            name: def.name.name.to_string(),
            doc: def.doc.clone(),
            fn_params: def.params.iter().map(|p| p.name.to_string()).collect(),
            ports: Vec::new(),
            params: Vec::new(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            span: def.span,
        }),
        Item::Component(component) => Some(component_doc(source, component)),
    }
}

fn component_doc(source: &Source, component: &ast::Component) -> ItemDoc {
    let mut doc = ItemDoc {
        kind: if component.is_capsule {
            ItemKind::Capsule
        } else {
            ItemKind::Model
        },
        name: component.name.name.to_string(),
        doc: component.doc.clone(),
        fn_params: Vec::new(),
        ports: Vec::new(),
        params: Vec::new(),
        inputs: Vec::new(),
        outputs: Vec::new(),
        span: component.span,
    };
    for stmt in &component.body {
        match stmt {
            Stmt::Port {
                doc: port_doc,
                names,
                ..
            } => {
                for name in names {
                    doc.ports.push(PortDoc {
                        name: name.name.to_string(),
                        doc: port_doc.clone(),
                        enters: port_direction(&component.body, &name.name),
                    });
                }
            }
            Stmt::Param {
                doc: param_doc,
                name,
                value,
                ..
            } => doc.params.push(ParamDoc {
                name: name.name.to_string(),
                doc: param_doc.clone(),
                default: value.as_ref().map(|v| text(source, v.span)),
                unit: value.as_ref().and_then(|v| match &v.kind {
                    ast::ExprKind::Number {
                        unit: Some(unit), ..
                    } => Some(unit_text(source, unit)),
                    _ => None,
                }),
            }),
            Stmt::Input {
                doc: input_doc,
                name,
                default,
                ..
            } => doc.inputs.push(SignalDoc {
                name: name.name.to_string(),
                doc: input_doc.clone(),
                value: default.as_ref().map(|v| text(source, v.span)),
            }),
            Stmt::Output {
                doc: output_doc,
                name,
                value,
                ..
            } => doc.outputs.push(SignalDoc {
                name: name.name.to_string(),
                doc: output_doc.clone(),
                value: Some(text(source, value.span)),
            }),
            _ => {}
        }
    }
    doc
}

/// The unit as written, without its brackets.
fn unit_text(source: &Source, unit: &ast::Unit) -> String {
    text(source, unit.span)
        .trim_start_matches('[')
        .trim_end_matches(']')
        .trim()
        .to_string()
}

/// Power enters at `port` when its single inside bond starts there.
fn port_direction(body: &ast::Body, port: &str) -> Option<bool> {
    let mut found = None;
    for stmt in body {
        let Stmt::Bonds(chain) = stmt else { continue };
        for pair in chain.ends.windows(2) {
            let is = |end: &ast::PortRef| end.segments.len() == 1 && end.segments[0].name == port;
            let direction = if is(&pair[0]) {
                true
            } else if is(&pair[1]) {
                false
            } else {
                continue;
            };
            if found.is_some() {
                return None;
            }
            found = Some(direction);
        }
    }
    found
}
