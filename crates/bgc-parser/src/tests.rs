//! Unit tests: snippets in, printed AST (or rendered diagnostic) out.

mod diagnostics;
mod expressions;
mod grammars;
mod pieces;
mod shapes;
mod statements;

use expect_test::Expect;

use crate::ast::{Item, Stmt};
use crate::{FileId, Source, parse, print_ast};

fn source(text: &str) -> Source {
    Source {
        id: FileId(7),
        name: "test.bg".to_string(),
        text: text.to_string(),
    }
}

/// Parses `text` and compares the printed AST, or `error CODE line:col: message`.
fn check(text: &str, expect: Expect) {
    expect.assert_eq(&outcome(text));
}

fn outcome(text: &str) -> String {
    let source = source(text);
    match parse(&source) {
        Ok(file) => print_ast(&file),
        Err(diag) => {
            let (line, col) = source.line_col(diag.primary.span.start);
            let mut out = format!("error {} {line}:{col}: {}\n", diag.code, diag.message);
            if let Some(hint) = diag.hint {
                out.push_str(&format!("hint: {hint}\n"));
            }
            out
        }
    }
}

/// Parses each expression as `output o = …;` in one model and prints one per line.
fn check_exprs(exprs: &[&str], expect: Expect) {
    let mut text = String::from("model M {\n");
    for e in exprs {
        text.push_str(&format!("output o = {e};\n"));
    }
    text.push('}');
    let shown = match parse(&source(&text)) {
        Ok(file) => {
            let Some(Item::Component(model)) = file.items.first() else {
                panic!("no model")
            };
            let mut out = String::new();
            for stmt in &model.body {
                let Stmt::Output { value, .. } = stmt else {
                    panic!("not an output")
                };
                out.push_str(&crate::printer::expr(value));
                out.push('\n');
            }
            out
        }
        Err(_) => outcome(&text),
    };
    expect.assert_eq(&shown);
}

/// `grammar_fast.pest` is `grammar.pest` with punctuation silent; regenerate on change.
#[test]
fn fast_grammar_is_generated_from_the_named_one() {
    let named = include_str!("grammar.pest");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/grammar_fast.pest");
    expect_test::expect_file![path].assert_eq(&crate::grammar::fast_grammar(named));
}
