//! Front-end tests over whole files: the standard library, deep nesting, recursion
//! guards, and a large generated model.

use bgc_compiler::frontend::{self, ItemKind};
use bgc_compiler::graph::ElementKind;
use bgc_compiler::{MemoryWorld, World, stdlib};
use bgc_parser::{Diagnostic, Severity};

fn render(world: &MemoryWorld, diags: &[Diagnostic]) -> String {
    diags
        .iter()
        .map(|d| {
            let source = world.source(d.primary.span.file);
            let (line, col) = source.line_col(d.primary.span.start);
            format!("{} {}:{line}:{col} {}\n", d.code, source.name, d.message)
        })
        .collect()
}

fn errors(diags: &[Diagnostic]) -> Vec<&Diagnostic> {
    diags
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .collect()
}

/// A model that instantiates `capsule` with every port bonded: a source into each
/// port where power enters, a resistor out of each port where it leaves.
fn wrapper(module: &str, item: &frontend::ItemDoc) -> String {
    // Inputs without a default get a constant.
    let args: Vec<String> = item
        .inputs
        .iter()
        .filter(|i| i.value.is_none())
        .map(|i| format!("{} = 0", i.name))
        .collect();
    let args = if args.is_empty() {
        String::new()
    } else {
        format!(" ({})", args.join(", "))
    };
    let mut body = format!("    {} inst{args};\n", item.name);
    for (i, port) in item.ports.iter().enumerate() {
        match port.enters {
            Some(true) => body.push_str(&format!(
                "    Se src{i} (e = 0);\n    src{i} -> inst.{};\n",
                port.name
            )),
            _ => body.push_str(&format!(
                "    R sink{i} (r = 1);\n    inst.{} -> sink{i};\n",
                port.name
            )),
        }
    }
    format!(
        "use stdlib::{module}::{};\nmodel Wrap {{\n{body}}}\n",
        item.name
    )
}

#[test]
fn every_stdlib_file_lowers_without_errors() {
    let mut checked_capsules = 0;
    for (file, _) in stdlib::FILES {
        let module = file.trim_end_matches(".bg");
        let mut world = MemoryWorld::new();
        let text = stdlib::file(file).expect("listed file exists");
        let id = world.add_file(file, text);
        let (items, diags) = frontend::library_items(&mut world, id);
        assert!(
            errors(&diags).is_empty(),
            "{file}:\n{}",
            render(&world, &diags)
        );
        for item in items.iter().filter(|i| i.kind == ItemKind::Capsule) {
            let text = wrapper(module, item);
            let mut world = MemoryWorld::new();
            let id = world.add_file("wrap.bg", &text);
            let (graph, diags) = frontend::lower(&mut world, id, None);
            assert!(
                graph.is_some(),
                "{file} {}:\n{text}\n{}",
                item.name,
                render(&world, &diags)
            );
            checked_capsules += 1;
        }
        for item in items.iter().filter(|i| i.kind == ItemKind::Function) {
            let args = vec!["1"; item.fn_params.len()].join(", ");
            let text = format!(
                "use stdlib::{module}::{};\nmodel F {{ param k = {}({args}); }}\n",
                item.name, item.name
            );
            let mut world = MemoryWorld::new();
            let id = world.add_file("fn.bg", &text);
            let (graph, diags) = frontend::lower(&mut world, id, None);
            assert!(
                graph.is_some(),
                "{file} {}:\n{}",
                item.name,
                render(&world, &diags)
            );
        }
    }
    assert!(
        checked_capsules >= 10,
        "only {checked_capsules} capsules found"
    );
}

/// `C0` holds `C1`, …, `C{depth-1}` holds a resistor: one port passed all the way down.
fn nested(depth: usize) -> String {
    let mut text = String::new();
    for level in 0..depth {
        if level + 1 == depth {
            text.push_str(&format!(
                "capsule C{level} {{ port p; R r (r = 1); p -> r; }}\n"
            ));
        } else {
            text.push_str(&format!(
                "capsule C{level} {{ port p; C{} inner; p -> inner; }}\n",
                level + 1
            ));
        }
    }
    text.push_str("model Deep { Se s (e = 1); C0 top; s -> top; }\n");
    text
}

#[test]
fn deep_capsule_nesting_is_flattened_or_refused_cleanly() {
    // 100 levels flatten: the resistor ends 100 instances deep, bonded straight to s.
    let mut world = MemoryWorld::new();
    let id = world.add_file("deep.bg", &nested(100));
    let (graph, diags) = frontend::lower(&mut world, id, None);
    let graph = graph.unwrap_or_else(|| panic!("{}", render(&world, &diags)));
    assert_eq!(graph.instances.len(), 100);
    assert_eq!(graph.bonds.len(), 1);
    let inner = graph
        .elements
        .iter()
        .find(|e| e.kind == ElementKind::R)
        .expect("the resistor");
    assert_eq!(*inner.name, format!("top.{}r", "inner.".repeat(99)));

    // 1,000 levels: a diagnostic, not a stack overflow.
    let mut world = MemoryWorld::new();
    let id = world.add_file("deeper.bg", &nested(1000));
    let (graph, diags) = frontend::lower(&mut world, id, None);
    assert!(graph.is_none());
    assert!(
        diags.iter().any(|d| d.code == "R024"),
        "{}",
        render(&world, &diags)
    );
}

#[test]
fn mutual_recursion_and_long_call_chains_do_not_overflow() {
    let mut text = String::from("fn a(x) = b(x) + 1;\nfn b(x) = a(x) * 2;\n");
    // A 1,000-long non-recursive chain: f0 calls f1 … calls f999.
    for i in 0..1000 {
        if i == 999 {
            text.push_str(&format!("fn f{i}(x) = x;\n"));
        } else {
            text.push_str(&format!("fn f{i}(x) = f{}(x) + 1;\n", i + 1));
        }
    }
    text.push_str("model M { param k = a(1); param deep = f0(0); }\n");
    let mut world = MemoryWorld::new();
    let id = world.add_file("rec.bg", &text);
    let (graph, diags) = frontend::lower(&mut world, id, None);
    assert!(graph.is_none());
    let codes: Vec<&str> = diags.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["R012", "R024"], "{}", render(&world, &diags));
}
