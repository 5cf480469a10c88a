//! The fast grammar (with its `FAST_OVERRIDES`) and the named grammar accept exactly the
//! same texts: checked on the golden corpus and on seeded mutations of it, since a
//! disagreement would either accept invalid text or lose a precise error message.

use crate::grammar::grammars_agree;

pub(super) const INSERTS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ";",
    ",",
    "->",
    "::",
    ".",
    ":",
    "=",
    "==",
    "<=",
    "!=",
    "-",
    "+",
    "*",
    "/",
    "^",
    "\"",
    " ",
    "\t",
    "\n",
    "_",
    "0",
    "1",
    "x",
    "if ",
    " then ",
    " else ",
    "not ",
    " and ",
    " or ",
    "port ",
    "param ",
    "input ",
    "output ",
    "experiment ",
    "model ",
    "capsule ",
    "fn ",
    "use ",
    "port",
    "an",
    "o",
    "i",
    "n",
    "-",
    "a.b",
    "1.5e3",
    "[kg]",
    "// c\n",
    "/* c */",
    "\u{FEFF}",
    "Se ",
    "k1: ",
];

/// Every operator, prefix, keyword statement and kind of name the overrides special-case
/// (names that start like keywords, every initial letter), with blanks of every kind.
const CONSTRUCTS: &str = "\u{FEFF}model M {\r\n\tport p, q;\n  param a = 1 [kg*m^2/s];\n\
    input u;\n    output y = if u == 1 and not (a != 2) or u <= 3 then -u ^ -2 else u >= 4;\n\
    output z = u < 1 or u > 2 and u + 1 - 2 * 3 / 4 ^ 5 == 0;\n\
    experiment { stop = 1 [s]; solver = \"rk4\" }\n\
    Se an (e = port_x + iff + notx + thenx + orx + andy + usex + fnx); 0 b0; 1 c1;\n\
    I d /* c */ (m = e.f + g.h.2 + f(i, j,) + k(l)) { x = m; n = o }\n\
    R p1 (r = q1); C r1 {}; TF s1; GY t1; Sf u1; MSe v1; W w; x: y -> z.1 -> A;\n\
    B -> C.p // done\n    -> D_e;\n}\nfn F(x, y,) = x * y;\nuse a::b::{G, H};\nuse c::I;\n";

pub(super) fn corpus() -> Vec<String> {
    let mut texts = vec![CONSTRUCTS.to_string()];
    for dir in ["tests/data/ok", "tests/data/err"] {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .expect("the golden corpus")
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

/// A char boundary of `text` chosen by `rng`.
pub(super) fn boundary(text: &str, rng: &mut fastrand::Rng) -> usize {
    let mut at = rng.usize(..=text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

#[test]
fn both_grammars_agree_on_the_corpus() {
    let texts = corpus();
    assert!(texts.len() > 20, "the corpus has {} files", texts.len());
    let constructs = crate::tests::source(CONSTRUCTS);
    if let Err(diag) = crate::parse(&constructs) {
        panic!("the constructs do not parse: {}", diag.message);
    }
    for text in &texts {
        assert!(grammars_agree(text), "the grammars disagree on:\n{text}");
    }
}

#[test]
fn both_grammars_agree_on_seeded_mutations() {
    let texts = corpus();
    let mut rng = fastrand::Rng::with_seed(0xFA57_6AA1);
    for _ in 0..4000 {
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
        assert!(grammars_agree(&text), "the grammars disagree on:\n{text}");
    }
}
