//! Parsing piece by piece (`split.rs`, `chunked.rs`) gives exactly what parsing the
//! whole file gives: the same AST with the same spans and docs, or the same
//! diagnostic. Checked with the finest cut (every statement its own piece, every
//! component cut), on one and on several threads, and with runs of a few statements
//! (which the shape cache of `shapes.rs` rebuilds in part), over the corpus, the
//! standard library, the models and seeded mutations of them all.

use super::grammars::{INSERTS, boundary, corpus};
use super::source;
use crate::chunked::{self, Plan};
use crate::split::{Cut, PieceKind, pieces};
use crate::{ast, parse_with};

/// Never cut: the whole-file parse.
pub(super) const WHOLE: Plan = Plan {
    cut: Cut {
        min_body: usize::MAX,
        chunk: usize::MAX,
    },
    parallel_from: usize::MAX,
    max_threads: 1,
};

/// Every component cut, a piece per statement.
const FINEST: Plan = Plan {
    cut: Cut {
        min_body: 0,
        chunk: 1,
    },
    parallel_from: usize::MAX,
    max_threads: 1,
};

/// Every component cut into runs of a few statements, so that the shape cache
/// (`shapes.rs`) mixes rebuilt statements with pest's within one run.
const COARSE: Plan = Plan {
    cut: Cut {
        min_body: 0,
        chunk: 120,
    },
    parallel_from: usize::MAX,
    max_threads: 1,
};

/// As [`FINEST`], the pieces shared among three threads.
const FINEST_THREADED: Plan = Plan {
    parallel_from: 0,
    max_threads: 3,
    ..FINEST
};

fn all_texts() -> Vec<String> {
    let mut texts = corpus();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for dir in ["stdlib", "models"] {
        let mut paths: Vec<_> = std::fs::read_dir(root.join(dir))
            .expect("the repository's .bg files")
            .map(|entry| entry.expect("a directory entry").path())
            .filter(|path| path.extension().is_some_and(|ext| ext == "bg"))
            .collect();
        paths.sort();
        texts.extend(
            paths
                .iter()
                .map(|p| std::fs::read_to_string(p).expect("readable")),
        );
    }
    texts
}

/// Whether the cut parse agrees with the whole one on `text`; and whether it parsed.
fn agrees(text: &str) -> (bool, bool) {
    let source = source(text);
    let whole = parse_with(&source, WHOLE);
    let same = [FINEST, FINEST_THREADED, COARSE]
        .into_iter()
        .all(|plan| parse_with(&source, plan) == whole);
    (same, whole.is_ok())
}

#[test]
fn cut_parses_agree_with_the_whole_file_on_every_file() {
    let texts = all_texts();
    assert!(texts.len() > 40, "{} texts", texts.len());
    let mut cut = 0;
    for text in &texts {
        let (same, ok) = agrees(text);
        assert!(same, "the cut parse differs on:\n{text}");
        // The pieces themselves parse, not only the fallback.
        let docs = crate::docs::Docs::new(text, Vec::new());
        if ok && chunked::parse(text, crate::FileId(7), &docs, FINEST).is_some() {
            cut += 1;
        }
    }
    assert!(cut > 20, "only {cut} files were parsed piece by piece");
}

#[test]
fn cut_parses_agree_with_the_whole_file_on_seeded_mutations() {
    let texts = all_texts();
    let mut rng = fastrand::Rng::with_seed(0x5EED_C0DE);
    let mut parsed = 0;
    for _ in 0..3000 {
        let mut text = texts[rng.usize(..texts.len())].clone();
        for _ in 0..rng.usize(1..=3) {
            let at = boundary(&text, &mut rng);
            if rng.bool() {
                text.insert_str(at, INSERTS[rng.usize(..INSERTS.len())]);
            } else {
                let mut end = (at + rng.usize(1..8)).min(text.len());
                while !text.is_char_boundary(end) {
                    end -= 1;
                }
                text.replace_range(at..end, "");
            }
        }
        let (same, ok) = agrees(&text);
        assert!(same, "the cut parse differs on:\n{text}");
        parsed += usize::from(ok);
    }
    // Enough mutations stay valid for the success path to be exercised too.
    assert!(parsed > 300, "only {parsed} mutations parse");
}

#[test]
fn a_body_is_cut_after_statements_at_its_own_level() {
    let text = "use a::{B};\nmodel M { C c { x = 1; y = 2 }; R r (r = (1)); }\nfn f() = 1;\n";
    let got: Vec<(PieceKind, &str)> = pieces(
        text,
        Cut {
            min_body: 0,
            chunk: 1,
        },
    )
    .expect("the model is cut")
    .into_iter()
    .map(|p| (p.kind, &text[p.range]))
    .collect();
    assert_eq!(
        got,
        [
            (PieceKind::Items, "use a::{B};\n"),
            (PieceKind::Head, "model M {"),
            (PieceKind::Stmts, " C c { x = 1; y = 2 };"),
            (PieceKind::Stmts, " R r (r = (1));"),
            (PieceKind::Stmts, " "),
            (PieceKind::Tail, "}"),
            (PieceKind::Items, "\nfn f() = 1;\n"),
        ]
    );
}

/// A generated chain long enough for the default plan to cut it and use threads.
fn big_chain(cells: usize) -> String {
    let mut text = String::from("/// A chain.\nmodel Chain {\n    Se push (e = 1 [N]);\n");
    for i in 0..cells {
        text.push_str(&format!(
            "    /// Cell {i}.\n    1 v{i}; C k{i} (k = 2 [kN/m]) {{ q0 = 0; }}\n    v{i} -> k{i};\n"
        ));
    }
    text.push_str("    push -> v0;\n}\n");
    text
}

#[test]
fn a_large_model_parses_the_same_with_the_default_plan() {
    let text = big_chain(40_000);
    assert!(text.len() > chunked::PLAN.parallel_from);
    let source = source(&text);
    let file = parse_with(&source, chunked::PLAN).expect("the chain parses");
    assert_eq!(Ok(&file), parse_with(&source, WHOLE).as_ref());
    let ast::Item::Component(model) = &file.items[0] else {
        panic!("a model");
    };
    // Three statements per cell, the source and its bond.
    assert_eq!(model.body.len(), 3 * 40_000 + 2);
    assert_eq!(file.span.range(), 0..text.len());
}

#[test]
fn an_error_late_in_a_large_model_is_the_whole_file_diagnostic() {
    let mut text = big_chain(40_000);
    let at = text.len() - 20;
    text.insert_str(at, " R r (r = );");
    let source = source(&text);
    let cut = parse_with(&source, chunked::PLAN).expect_err("a syntax error");
    assert_eq!(Err(cut), parse_with(&source, WHOLE));
}
