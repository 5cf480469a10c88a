//! Golden corpus: every `data/ok/*.bg` parses and prints as its `.ast` sibling; every
//! `data/err/*.bg` fails with the diagnostic (code, line:col, message) in its `.expect`
//! sibling. `UPDATE_EXPECT=1 cargo test -p bgc-parser` rewrites the goldens.

use std::path::{Path, PathBuf};

use bgc_parser::{FileId, Source, parse, print_ast};
use expect_test::expect_file;

fn data_files(dir: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(dir);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|err| panic!("reading {}: {err}", dir.display()))
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "bg"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no .bg files in {}", dir.display());
    files
}

fn load(path: &Path) -> Source {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|err| panic!("reading {}: {err}", path.display()));
    Source {
        id: FileId(1),
        name: path.display().to_string(),
        text,
    }
}

#[test]
fn ok_files_parse_and_match_their_printout() {
    for path in data_files("ok") {
        let source = load(&path);
        let file = match parse(&source) {
            Ok(file) => file,
            Err(diag) => panic!(
                "{} failed to parse: {} {}",
                path.display(),
                diag.code,
                diag.message
            ),
        };
        assert_eq!(
            file.span.range(),
            0..source.text.len(),
            "{}: the file span covers the text",
            path.display()
        );
        expect_file![path.with_extension("ast")].assert_eq(&print_ast(&file));
    }
}

#[test]
fn err_files_fail_with_their_diagnostic() {
    let mut codes = Vec::new();
    for path in data_files("err") {
        let source = load(&path);
        let diag = match parse(&source) {
            Ok(_) => panic!("{} parsed, but it is in the error corpus", path.display()),
            Err(diag) => diag,
        };
        let span = diag.primary.span;
        assert_eq!(span.file, FileId(1));
        assert!(
            span.start <= span.end && span.end as usize <= source.text.len(),
            "{}: span in bounds",
            path.display()
        );
        let (line, col) = source.line_col(span.start);
        let rendered = format!("{} {line}:{col} {}\n", diag.code, diag.message);
        expect_file![path.with_extension("expect")].assert_eq(&rendered);
        codes.push(diag.code);
    }
    // Every diagnostic kind the parser can produce on a file of reasonable size
    // (P008 needs a file over 4 GiB) has at least one golden.
    for code in ["P001", "P002", "P003", "P004", "P005", "P006", "P007"] {
        assert!(codes.contains(&code), "no error golden for {code}");
    }
}
