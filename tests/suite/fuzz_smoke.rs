//! A short, seeded smoke run of both cargo-fuzz targets' bodies (tests/src/fuzz_bodies.rs)
//! in CI, where the fuzzers themselves are too slow to run: the `pipeline` body on every
//! bundled `.bg` file and on seeded mutants of them built from the fuzzer's own
//! dictionary, the `interp` body on seeded random bytes (4000 and 500 inputs, about 5 s).

use std::path::{Path, PathBuf};

use bgc_tests::{fuzz_bodies, seeded};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// Every `.bg` file under `dir`, recursively, sorted.
fn bg_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("folder exists")
        .flatten()
        .map(|e| e.path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            bg_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "bg") {
            out.push(path);
        }
    }
}

/// The quoted tokens of the parser's fuzz dictionary (`"…"` lines, no escapes used).
fn dictionary() -> Vec<Vec<u8>> {
    let text = std::fs::read_to_string(root().join("crates/bgc-parser/fuzz/parse.dict"))
        .expect("the fuzz dictionary");
    text.lines()
        .filter_map(|line| line.trim().strip_prefix('"')?.strip_suffix('"'))
        .map(|token| token.as_bytes().to_vec())
        .collect()
}

/// One libFuzzer-like mutation of `bytes`: delete, duplicate or overwrite a range,
/// insert a dictionary token, flip a byte, or splice in a range of another file.
fn mutate(rng: &mut fastrand::Rng, bytes: &mut Vec<u8>, dict: &[Vec<u8>], other: &[u8]) {
    let len = bytes.len();
    let at = rng.usize(..=len);
    let span = rng.usize(..=(len - at).min(64));
    match rng.u8(..6) {
        0 => {
            bytes.drain(at..at + span);
        }
        1 => {
            let copy = bytes[at..at + span].to_vec();
            bytes.splice(at..at, copy);
        }
        2 => {
            let token = &dict[rng.usize(..dict.len())];
            bytes.splice(at..at, token.iter().copied());
        }
        3 if at < len => bytes[at] ^= 1 << rng.u8(..8),
        4 if !other.is_empty() => {
            let from = rng.usize(..other.len());
            let to = (from + rng.usize(..=64)).min(other.len());
            bytes.splice(at..at + span, other[from..to].iter().copied());
        }
        _ => {
            let token = &dict[rng.usize(..dict.len())];
            bytes.splice(at..at + span, token.iter().copied());
        }
    }
}

#[test]
fn the_pipeline_fuzz_body_survives_every_bundled_file_and_4000_mutants() {
    let mut files = Vec::new();
    for dir in ["models", "stdlib", "tests/data"] {
        bg_files(&root().join(dir), &mut files);
    }
    assert!(files.len() > 80, "only {} .bg files", files.len());
    let texts: Vec<Vec<u8>> = files
        .iter()
        .map(|f| std::fs::read(f).expect("readable"))
        .collect();
    for text in &texts {
        fuzz_bodies::pipeline(text);
    }
    let dict = dictionary();
    assert!(dict.len() > 20, "dictionary of {} tokens", dict.len());
    let mut rng = seeded(0xf022_5eed);
    for _ in 0..4000 {
        let mut bytes = texts[rng.usize(..texts.len())].clone();
        let other = &texts[rng.usize(..texts.len())];
        for _ in 0..rng.usize(1..=4) {
            mutate(&mut rng, &mut bytes, &dict, other);
        }
        fuzz_bodies::pipeline(&bytes);
    }
}

#[test]
fn the_interp_fuzz_body_survives_500_seeded_inputs() {
    let mut rng = seeded(0x1e7e_9f00);
    for _ in 0..500 {
        let len = rng.usize(0..200);
        let bytes: Vec<u8> = (0..len).map(|_| rng.u8(..)).collect();
        fuzz_bodies::interp(&bytes);
    }
}
