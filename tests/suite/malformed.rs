//! The malformed-model corpus: every file `tests/data/malformed/NNNN_*.bg` must fail
//! with the diagnostic its header names, rendered exactly as its `.stderr` golden.
//!
//! Header: `// expect: CODE` (an error with that code), `// expect: warning CODE` (a
//! warning with that code; the file must still fail), optionally `at L:C` (the
//! primary span of that diagnostic starts there). `UPDATE_EXPECT=1` rewrites goldens.

use std::path::{Path, PathBuf};

use bgc_parser::{Diagnostic, Severity};
use bgc_tests::compile::check_file;

const DIR: &str = "data/malformed";

struct Expect {
    code: String,
    warning: bool,
    at: Option<(usize, usize)>,
}

fn parse_header(path: &Path, text: &str) -> Expect {
    let first = text.lines().next().unwrap_or_default();
    let rest = first
        .strip_prefix("// expect: ")
        .unwrap_or_else(|| panic!("{}: first line must be `// expect: CODE`", path.display()));
    let mut words = rest.split_whitespace().peekable();
    let warning = words.next_if_eq(&"warning").is_some();
    let code = words.next().expect("a code after `expect:`").to_string();
    let at = match (words.next(), words.next()) {
        (Some("at"), Some(pos)) => {
            let (line, col) = pos.split_once(':').expect("`at L:C`");
            Some((line.parse().unwrap(), col.parse().unwrap()))
        }
        _ => None,
    };
    Expect { code, warning, at }
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().unwrap_or("").chars().count() + 1;
    (line, col)
}

fn cases() -> Vec<PathBuf> {
    let mut cases: Vec<PathBuf> = std::fs::read_dir(DIR)
        .expect("tests/data/malformed exists")
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            p.extension().is_some_and(|e| e == "bg")
                && name.starts_with(|c: char| c.is_ascii_digit())
        })
        .collect();
    cases.sort();
    cases
}

fn matches(expect: &Expect, diag: &Diagnostic) -> bool {
    let severity = if expect.warning {
        Severity::Warning
    } else {
        Severity::Error
    };
    diag.code == expect.code && diag.severity == severity
}

#[test]
fn every_malformed_model_fails_with_its_expected_diagnostic_and_golden() {
    let update = std::env::var_os("UPDATE_EXPECT").is_some();
    let cases = cases();
    assert!(cases.len() >= 40, "only {} malformed cases", cases.len());
    let mut failures = Vec::new();
    for path in &cases {
        let text = std::fs::read_to_string(path).unwrap();
        let expect = parse_header(path, &text);
        let checked = check_file(path);
        let name = path.display();
        if !checked.diags.iter().any(|d| d.severity == Severity::Error) {
            failures.push(format!("{name}: no error at all"));
        }
        match checked.diags.iter().find(|d| matches(&expect, d)) {
            None => failures.push(format!(
                "{name}: no {} {}; got {:?}",
                if expect.warning { "warning" } else { "error" },
                expect.code,
                checked.diags.iter().map(|d| d.code).collect::<Vec<_>>()
            )),
            Some(diag) => {
                if let Some(at) = expect.at {
                    let got = line_col(&text, diag.primary.span.range().start);
                    if got != at {
                        failures.push(format!(
                            "{name}: {} at {got:?}, expected {at:?}",
                            expect.code
                        ));
                    }
                }
            }
        }
        let golden = path.with_extension("stderr");
        if update {
            std::fs::write(&golden, &checked.rendered).unwrap();
        } else {
            let want = std::fs::read_to_string(&golden).unwrap_or_default();
            if want != checked.rendered {
                failures.push(format!(
                    "{name}: rendered diagnostics differ from {} (UPDATE_EXPECT=1 rewrites):\n{}",
                    golden.display(),
                    checked.rendered
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The corpus reaches every user-triggerable code of the four stages' code lists.
#[test]
fn the_corpus_covers_every_triggerable_code() {
    let mut covered: Vec<String> = Vec::new();
    for path in cases() {
        let text = std::fs::read_to_string(&path).unwrap();
        covered.push(parse_header(&path, &text).code);
    }
    let mut wanted: Vec<&str> = bgc_compiler::frontend::codes::ALL
        .iter()
        .map(|(code, _)| *code)
        .collect();
    wanted.extend(["P001", "P002", "P003", "P004", "P005", "P006", "P007"]);
    wanted.extend(["C001", "C002", "C003", "C004"]);
    wanted.extend(["E008", "E009"]);
    let missing: Vec<&str> = wanted
        .into_iter()
        .filter(|code| !covered.iter().any(|c| c == code))
        .collect();
    assert!(
        missing.is_empty(),
        "codes without a malformed case: {missing:?}"
    );
}
