//! Fuzz target: `parse` must return (a file or a diagnostic) on any input, never panic,
//! hang or overflow the stack; a returned diagnostic's span must lie inside the text.
//! The large-file path (pieces, shape templates), forced onto the input, must agree
//! with the whole-file parse exactly (inputs here are far below its thresholds).
#![no_main]

use bgc_parser::{FileId, Source, fuzz_pieces_agree, parse, print_ast};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data).into_owned();
    let source = Source { id: FileId(0), name: "fuzz.bg".to_string(), text };
    assert!(fuzz_pieces_agree(&source), "the piecewise parse differs");
    match parse(&source) {
        Ok(file) => {
            let _ = print_ast(&file);
        }
        Err(diag) => {
            let span = diag.primary.span;
            assert!(span.start <= span.end && span.end as usize <= source.text.len(), "span out of bounds");
            let _ = source.line_col(span.start);
        }
    }
});
