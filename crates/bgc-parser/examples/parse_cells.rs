//! Measures parsing speed on a generated chain of mass–spring–damper cells:
//! `cargo run --release -p bgc-parser --example parse_cells [CELLS]` (default 100000).

use std::time::Instant;

use bgc_parser::{FileId, Source, parse};

fn main() {
    let cells: usize = std::env::args()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap_or(100_000);
    let source = Source {
        id: FileId(0),
        name: "cells.bg".to_string(),
        text: cells_model(cells),
    };
    let lines = source.text.lines().count();
    let start = Instant::now();
    let result = parse(&source);
    let elapsed = start.elapsed();
    match result {
        Ok(file) => println!(
            "{cells} cells, {lines} lines, {} bytes, {} items: parsed in {:.3} s",
            source.text.len(),
            file.items.len(),
            elapsed.as_secs_f64()
        ),
        Err(diag) => println!("failed: {} {}", diag.code, diag.message),
    }
}

/// Cell i: a 1-junction with a mass, a spring and a damper, coupled to cell i-1
/// through a 0-junction.
fn cells_model(cells: usize) -> String {
    let mut text = String::from(
        "/// A chain of mass-spring-damper cells.\nmodel Cells {\n    Se push (e = 1 [N]);\n",
    );
    for i in 0..cells {
        text.push_str(&format!(
            "    1 v{i}; 0 c{i};\n    I m{i} (m = 1 [kg], p0 = 0);\n    C k{i} (k = 2 [kN/m]);\n    R d{i} (r = 10 [N*s/m]);\n    c{i} -> v{i} -> m{i}; v{i} -> k{i}; v{i} -> d{i};\n"
        ));
    }
    text.push_str("    push -> c0;\n}\n");
    text
}
