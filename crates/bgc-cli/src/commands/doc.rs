//! `bgc doc FILE`: the items a library file offers, with their doc comments.

use std::fmt::Write as _;

use bgc_compiler::frontend::{self, ItemDoc, ItemKind, SignalDoc};

use crate::args::ModelArgs;
use crate::commands::write_text;
use crate::error::CliError;
use crate::pipeline::Session;

pub fn run(args: &ModelArgs) -> Result<(), CliError> {
    let mut session = Session::open(args)?;
    let (mut items, diags) = frontend::library_items(&mut session.world, session.main);
    session.diags.extend(diags);
    session.report()?;
    // `--model NAME` documents that one item (a model, capsule or fn) of the file.
    if let Some(name) = &args.model {
        if !items.iter().any(|i| &i.name == name) {
            let names: Vec<&str> = items.iter().map(|i| i.name.as_str()).collect();
            return Err(CliError::usage(format!(
                "`{}` has no item `{name}`; its items: {}",
                args.file.display(),
                if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                }
            )));
        }
        items.retain(|i| &i.name == name);
    }
    let text: String = items.iter().map(format_item).collect::<Vec<_>>().join("\n");
    write_text(None, &text)
}

/// One item as a short reference entry: a heading, the doc, then its interface.
pub fn format_item(item: &ItemDoc) -> String {
    let mut out = String::new();
    let _ = match item.kind {
        ItemKind::Function => writeln!(out, "fn {}({})", item.name, item.fn_params.join(", ")),
        ItemKind::Capsule => writeln!(out, "capsule {}", item.name),
        ItemKind::Model => writeln!(out, "model {}", item.name),
    };
    if let Some(doc) = &item.doc {
        for line in doc.lines() {
            let _ = writeln!(out, "    {}", line.trim_end());
        }
    }
    let ports: Vec<String> = item
        .ports
        .iter()
        .map(|p| match p.enters {
            Some(true) => format!("{} (in)", p.name),
            Some(false) => format!("{} (out)", p.name),
            None => p.name.clone(),
        })
        .collect();
    // A port's `///` doc comment is shown as a param's is, one port a line; without any,
    // the ports stay on one line. (The docs were kept but never printed.)
    if item.ports.iter().any(|p| p.doc.is_some()) {
        for (port, shown) in item.ports.iter().zip(&ports) {
            let mut line = format!("  port {shown}");
            if let Some(doc) = &port.doc {
                let _ = write!(line, "  // {}", first_line(doc));
            }
            let _ = writeln!(out, "{line}");
        }
    } else if !ports.is_empty() {
        let _ = writeln!(out, "  ports: {}", ports.join(", "));
    }
    for p in &item.params {
        let mut line = format!("  param {}", p.name);
        if let Some(default) = &p.default {
            let _ = write!(line, " = {default}");
        }
        // A default written with a unit already shows it (`20 [kN/m]`).
        if let Some(unit) = p
            .unit
            .as_ref()
            .filter(|_| !p.default.as_ref().is_some_and(|d| d.contains('[')))
        {
            let _ = write!(line, " [{unit}]");
        }
        if let Some(doc) = &p.doc {
            let _ = write!(line, "  // {}", first_line(doc));
        }
        let _ = writeln!(out, "{line}");
    }
    signals(&mut out, "input", &item.inputs);
    signals(&mut out, "output", &item.outputs);
    out
}

fn signals(out: &mut String, word: &str, list: &[SignalDoc]) {
    for s in list {
        let mut line = format!("  {word} {}", s.name);
        if let Some(value) = &s.value {
            let _ = write!(line, " = {value}");
        }
        if let Some(doc) = &s.doc {
            let _ = write!(line, "  // {}", first_line(doc));
        }
        let _ = writeln!(out, "{line}");
    }
}

fn first_line(doc: &str) -> &str {
    doc.lines().next().unwrap_or("").trim()
}
