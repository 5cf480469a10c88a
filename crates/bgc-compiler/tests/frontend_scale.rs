//! Flattening a large generated model: counts checked against closed forms, time
//! printed (never asserted) for the report.

use bgc_compiler::{MemoryWorld, World, frontend};
use bgc_parser::Diagnostic;

fn render(world: &MemoryWorld, diags: &[Diagnostic]) -> String {
    diags
        .iter()
        .map(|d| {
            let (line, col) = world
                .source(d.primary.span.file)
                .line_col(d.primary.span.start);
            format!("{} {line}:{col} {}\n", d.code, d.message)
        })
        .collect()
}

/// A chain of `n` cells (mass, spring to the previous cell, damper), driven by a force.
fn msd_chain(n: usize) -> String {
    let mut text = String::from(
        "model Chain {\n    param m = 1 [kg];\n    param k = 1 [kN/m];\n    param c = 10;\n    Se force (e = 1);\n    1 v0;\n    force -> v0;\n",
    );
    for i in 0..n {
        let (prev, next) = (i, i + 1);
        text.push_str(&format!(
            "    I m{i} (m = m);\n    0 f{i};\n    1 d{i};\n    C k{i} (k = k);\n    R c{i} (r = c);\n    1 v{next};\n    v{prev} -> f{i};\n    f{i} -> d{i};\n    d{i} -> k{i};\n    d{i} -> c{i};\n    f{i} -> v{next};\n    v{next} -> m{i};\n"
        ));
    }
    text.push_str(&format!("    output x = k{}.q;\n}}\n", n - 1));
    text
}

#[test]
fn a_large_chain_flattens_with_the_expected_counts() {
    // BGC_CHAIN_CELLS=100000 for the size measured in the report (release build).
    let n: usize = std::env::var("BGC_CHAIN_CELLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000);
    let start = std::time::Instant::now();
    let mut world = MemoryWorld::new();
    let id = world.add_file("chain.bg", &msd_chain(n));
    let (graph, diags) = frontend::lower(&mut world, id, None);
    let graph = graph.unwrap_or_else(|| panic!("{}", render(&world, &diags)));
    // Reported, never asserted: timings depend on the machine.
    eprintln!("lowered {n} cells in {:?}", start.elapsed());
    // Per cell: I, 0, 1, C, R, 1 (6 elements) and 6 bonds; plus the source, v0 and its bond.
    assert_eq!(graph.elements.len(), 6 * n + 2);
    assert_eq!(graph.bonds.len(), 6 * n + 1);
    assert_eq!(graph.params.len(), 3);
}
