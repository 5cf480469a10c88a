//! House rules checked as an ordinary test: `//!` headers, no ignored tests or debug
//! macros, documented standard-library items.

use std::path::{Path, PathBuf};

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') && name != "data" {
                rust_files(&path, out);
            }
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

fn project_rust_files() -> Vec<PathBuf> {
    let root = workspace_root();
    let mut files = Vec::new();
    for dir in ["crates", "tests", "bench"] {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() > 10, "found only {} .rs files", files.len());
    files
}

#[test]
fn every_rust_file_starts_with_a_module_doc_line() {
    let offenders: Vec<_> = project_rust_files()
        .into_iter()
        .filter(|f| {
            let text = std::fs::read_to_string(f).unwrap_or_default();
            !text.trim_start().starts_with("//!")
        })
        .collect();
    assert!(
        offenders.is_empty(),
        "files without a `//!` first line: {offenders:#?}"
    );
}

#[test]
fn no_ignored_tests_or_debug_macros() {
    let ignore = ["#[", "ignore]"].concat();
    let dbg = ["dbg", "!("].concat();
    let mut offenders = Vec::new();
    for f in project_rust_files() {
        let text = std::fs::read_to_string(&f).unwrap_or_default();
        for (i, line) in text.lines().enumerate() {
            if line.contains(&ignore) || line.contains(&dbg) {
                offenders.push(format!("{}:{}", f.display(), i + 1));
            }
        }
    }
    assert!(offenders.is_empty(), "banned constructs: {offenders:#?}");
}

#[test]
fn every_stdlib_item_has_a_doc_comment() {
    let dir = workspace_root().join("stdlib");
    let mut missing = Vec::new();
    let mut items = 0;
    for entry in std::fs::read_dir(&dir).expect("stdlib/ exists").flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "bg") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("readable stdlib file");
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let l = line.trim_start();
            if l.starts_with("capsule ") || l.starts_with("fn ") || l.starts_with("model ") {
                items += 1;
                let documented = i > 0 && lines[i - 1].trim_start().starts_with("///");
                if !documented {
                    missing.push(format!("{}:{}: {}", path.display(), i + 1, l));
                }
            }
        }
    }
    assert!(items >= 10, "the standard library has only {items} items");
    assert!(
        missing.is_empty(),
        "undocumented stdlib items: {missing:#?}"
    );
}
