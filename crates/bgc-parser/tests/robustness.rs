//! Bad input never panics, hangs or overflows the stack: deep nesting (on a thread with
//! the default 2 MB test stack), binary garbage, a 1 MB file, and thousands of seeded
//! mutations of the valid corpus.

// The tests pass `parse`'s own `Result<_, Diagnostic>` through.
#![allow(clippy::result_large_err)]

use std::path::Path;

use bgc_parser::ast::{Item, Stmt};
use bgc_parser::{Diagnostic, FileId, Source, codes, parse, print_ast};

fn source(text: String) -> Source {
    Source {
        id: FileId(3),
        name: "robust.bg".to_string(),
        text,
    }
}

/// Parses on a fresh thread with a 2 MB stack, the default for test threads.
fn parse_on_small_stack(text: String) -> Result<usize, Diagnostic> {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let source = source(text);
            let file = parse(&source)?;
            Ok(print_ast(&file).len())
        })
        .expect("spawning a thread")
        .join()
        .expect("the parser must not panic or overflow the stack")
}

fn assert_too_deep(text: String, offending_offset: usize) {
    let diag = parse_on_small_stack(text).expect_err("too deep");
    assert_eq!(diag.code, codes::NESTED_TOO_DEEPLY);
    assert_eq!(diag.message, "expression nested too deeply (limit 256)");
    assert_eq!(diag.primary.span.start as usize, offending_offset);
}

#[test]
fn twenty_thousand_nested_parentheses_are_rejected_at_the_257th() {
    let prefix = "fn f(x) = ";
    let text = format!("{prefix}{}x{};", "(".repeat(20_000), ")".repeat(20_000));
    assert_too_deep(text, prefix.len() + 256);
}

#[test]
fn long_prefix_chains_are_rejected() {
    let prefix = "fn f(x) = ";
    assert_too_deep(
        format!("{prefix}{}x;", "-".repeat(20_000)),
        prefix.len() + 256,
    );
    assert_too_deep(
        format!("{prefix}{}x;", "not ".repeat(20_000)),
        prefix.len() + 256 * 4,
    );
    let branch = "if x then 1 else ";
    assert_too_deep(
        format!("{prefix}{}0;", branch.repeat(20_000)),
        prefix.len() + 256 * branch.len(),
    );
    // `x^x^…` recurses once per `^` (right-associative): the 257th `^` is too deep.
    assert_too_deep(
        format!("{prefix}x{};", "^x".repeat(20_000)),
        prefix.len() + 1 + 256 * 2,
    );
    // Brackets of every kind count, as do `if`s in conditions.
    assert_too_deep(
        format!("{prefix}{}", "[{".repeat(20_000)),
        prefix.len() + 256,
    );
    assert_too_deep(
        format!("{prefix}{}", "if ".repeat(20_000)),
        prefix.len() + 256 * 3,
    );
}

#[test]
fn nesting_at_the_limit_parses_on_a_small_stack() {
    // 255 parentheses inside the function's own call-free body: depth 255 < 256.
    let text = format!("fn f(x) = {}x{};", "(".repeat(256), ")".repeat(256));
    assert!(parse_on_small_stack(text).is_ok());
    let text = format!("fn f(x) = {}x;", "-".repeat(256));
    assert!(parse_on_small_stack(text).is_ok());
    let text = format!("fn f(x) = {}0;", "if x then 1 else ".repeat(256));
    assert!(parse_on_small_stack(text).is_ok());
    let text = format!("fn f(x) = x{};", "^x".repeat(256));
    assert!(parse_on_small_stack(text).is_ok());
    let text = format!("fn f(x) = {}x;", "not ".repeat(128) + &"-".repeat(128));
    assert!(parse_on_small_stack(text).is_ok());
}

#[test]
fn chains_that_do_not_nest_the_text_are_not_limited_by_nesting() {
    // `-a + -b + …` never holds more than two pending operators.
    let text = format!("fn f(a) = {}0;", "-a + ".repeat(1000));
    assert!(parse_on_small_stack(text).is_ok());
    // A sum of 1024 terms has a tree 1023 levels deep: allowed; 1026 terms is not.
    let sum = |terms: usize| format!("fn f(a) = a{};", " + a".repeat(terms - 1));
    assert!(parse_on_small_stack(sum(1024)).is_ok());
    let diag = parse_on_small_stack(sum(1026)).expect_err("too deep a tree");
    assert_eq!(diag.code, codes::EXPR_TOO_DEEP);
}

#[test]
fn empty_and_blank_files_are_empty() {
    for text in [
        "",
        "   \n\t\r\n",
        "// only a comment",
        "/* block */",
        "/// a stray doc comment",
    ] {
        let file = parse(&source(text.to_string())).expect("valid");
        assert!(file.items.is_empty());
        assert_eq!(file.span.range(), 0..text.len());
    }
}

#[test]
fn binary_garbage_is_a_diagnostic() {
    let mut rng = fastrand::Rng::with_seed(0x5eed_0001);
    for _ in 0..300 {
        let len = rng.usize(1..2000);
        let bytes: Vec<u8> = (0..len).map(|_| rng.u8(..)).collect();
        let text = String::from_utf8_lossy(&bytes).into_owned();
        check_no_panic(&text);
    }
    // NUL bytes and a lone BOM.
    assert_eq!(
        parse(&source("\0".to_string())).expect_err("garbage").code,
        codes::SYNTAX
    );
    assert!(parse(&source("\u{FEFF}".to_string())).is_ok());
}

/// A 1 MB model of `n` cells, each a mass, a spring and the bonds between them.
fn big_model(cells: usize) -> String {
    let mut text = String::from("/// Generated.\nmodel Big {\n");
    for i in 0..cells {
        text.push_str(&format!(
            "    /// Cell {i}.\n    I m{i} (m = 1 [kg]);\n    C k{i} (k = 2 [kN/m]);\n    1 v{i};\n    v{i} -> m{i};\n    v{i} -> k{i};\n"
        ));
    }
    text.push_str("}\n");
    text
}

#[test]
fn a_one_megabyte_file_parses_completely() {
    let cells = 9_000;
    let text = big_model(cells);
    assert!(text.len() > 1 << 20, "the file is {} bytes", text.len());
    let file = parse_on_small_stack_file(text);
    let Item::Component(model) = &file.items[0] else {
        panic!("a model")
    };
    // Five statements per cell, each decl documented on the first of them.
    assert_eq!(model.body.len(), 5 * cells);
    let Stmt::Decl(last_mass) = &model.body[5 * (cells - 1)] else {
        panic!("a mass")
    };
    assert_eq!(last_mass.name.name, format!("m{}", cells - 1));
    assert_eq!(
        last_mass.doc().map(String::as_str),
        Some(format!("Cell {}.", cells - 1).as_str())
    );
}

fn parse_on_small_stack_file(text: String) -> bgc_parser::ast::File {
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || parse(&source(text)).expect("valid"))
        .expect("spawning a thread")
        .join()
        .expect("no panic")
}

#[test]
fn a_one_megabyte_garbage_file_is_a_diagnostic() {
    let mut rng = fastrand::Rng::with_seed(0x5eed_0002);
    let alphabet = b"()[]{};,.:=-+*/^<>! \n\"abcxyz019_";
    let text: String = (0..(1 << 20))
        .map(|_| alphabet[rng.usize(..alphabet.len())] as char)
        .collect();
    check_no_panic(&text);
}

/// Parses and checks the result is well-formed; a panic fails the calling test.
fn check_no_panic(text: &str) -> bool {
    let source = source(text.to_string());
    match parse(&source) {
        Ok(file) => {
            print_ast(&file);
            true
        }
        Err(diag) => {
            let span = diag.primary.span;
            assert!(
                span.start <= span.end && span.end as usize <= text.len(),
                "span in bounds: {diag:?}"
            );
            assert!(diag.code.starts_with('P'), "a parse code: {}", diag.code);
            if diag.code == codes::SYNTAX {
                // Rule names (`port_ref`, `kw_if`) have underscores; the phrases do not.
                let expected = diag.message.split(", found").next().unwrap_or_default();
                assert!(
                    !expected.contains('_') && !expected.contains("valid syntax"),
                    "readable: {}",
                    diag.message
                );
            }
            source.line_col(span.start);
            false
        }
    }
}

#[test]
fn seeded_mutations_of_the_valid_corpus_never_panic() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ok");
    let mut seeds: Vec<String> = std::fs::read_dir(&dir)
        .expect("the ok corpus")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "bg"))
        .map(|p| std::fs::read_to_string(p).expect("readable"))
        .collect();
    seeds.sort();
    let mut rng = fastrand::Rng::with_seed(0xB0_7D_6A_F1);
    let (mut parsed, mut rejected) = (0, 0);
    for _ in 0..6000 {
        let mut text = seeds[rng.usize(..seeds.len())].clone();
        for _ in 0..rng.usize(1..=3) {
            mutate(&mut text, &mut rng);
        }
        if check_no_panic(&text) {
            parsed += 1;
        } else {
            rejected += 1;
        }
    }
    // Both outcomes occur, so the mutations neither only break nor only keep syntax.
    assert!(
        parsed > 100 && rejected > 1000,
        "parsed {parsed}, rejected {rejected}"
    );
}

const INSERTS: &[&str] = &[
    "(", ")", "[", "]", "{", "}", ";", ",", "->", "::", ".", ":", "=", "==", "-", "^", "/*", "*/",
    "//", "///", "\"", "if ", " then ", " else ", "not ", "model ", "\n", "é", "\u{0}", "1e999",
    "[kN/m]", "0 ", "ÿ",
];

fn mutate(text: &mut String, rng: &mut fastrand::Rng) {
    let tokens = token_ranges(text);
    if tokens.is_empty() {
        text.push_str(INSERTS[rng.usize(..INSERTS.len())]);
        return;
    }
    let pick = |rng: &mut fastrand::Rng| tokens[rng.usize(..tokens.len())].clone();
    match rng.u8(..6) {
        0 => {
            let t = pick(rng);
            text.replace_range(t, "");
        }
        1 => {
            let t = pick(rng);
            let copy = text[t.clone()].to_string();
            text.insert_str(t.start, &copy);
        }
        2 => {
            let (a, b) = (pick(rng), pick(rng));
            let (first, second) = if a.start <= b.start { (a, b) } else { (b, a) };
            if first.end <= second.start {
                let (x, y) = (
                    text[first.clone()].to_string(),
                    text[second.clone()].to_string(),
                );
                text.replace_range(second, &x);
                text.replace_range(first, &y);
            }
        }
        3 => {
            // Delete a byte range between two token starts.
            let (a, b) = (pick(rng).start, pick(rng).start);
            text.replace_range(a.min(b)..a.max(b), "");
        }
        4 => {
            let at = pick(rng).start;
            text.insert_str(at, INSERTS[rng.usize(..INSERTS.len())]);
        }
        _ => {
            // Random bytes, made valid UTF-8, at a char boundary.
            let at = pick(rng).end;
            let bytes: Vec<u8> = (0..rng.usize(1..8)).map(|_| rng.u8(..)).collect();
            text.insert_str(at, &String::from_utf8_lossy(&bytes));
        }
    }
}

/// Rough tokens: runs of word characters, or single other non-blank chars.
fn token_ranges(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut tokens = Vec::new();
    let mut chars = text.char_indices().peekable();
    while let Some((start, c)) = chars.next() {
        if c.is_whitespace() {
            continue;
        }
        let mut end = start + c.len_utf8();
        if c.is_alphanumeric() || c == '_' {
            while let Some(&(i, d)) = chars.peek() {
                if !(d.is_alphanumeric() || d == '_' || d == '.') {
                    break;
                }
                end = i + d.len_utf8();
                chars.next();
            }
        }
        tokens.push(start..end);
    }
    tokens
}
