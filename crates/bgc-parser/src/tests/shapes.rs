//! Statements rebuilt from the template of their shape (`shapes.rs`) are exactly what
//! pest gives for them: checked on generated bodies where one shape comes with names
//! of every length and initial, keywords where names stand, numbers that look like
//! kinds or exponents, units and dotted paths; the corpus, models and mutations go
//! through the shape cache in `pieces.rs`.

use super::source;
use crate::ast::{Item, Stmt};
use crate::docs::Docs;
use crate::lower::Ctx;
use crate::shapes::{self, ShapeCache};
use crate::{FileId, parse_with, scan};

/// `model M {` + `body` + `}`: the body's statements through the shape cache (with the
/// number of cache hits), and as the whole-file parse gives them.
fn both_ways(body: &str) -> (Option<Vec<Stmt>>, Option<Vec<Stmt>>, usize) {
    let head = "model M {";
    let text = format!("{head}{body}}}\n");
    let source = source(&text);
    let whole = parse_with(&source, super::pieces::WHOLE).ok().map(|file| {
        match file.items.into_iter().next() {
            Some(Item::Component(model)) => model.body.iter().cloned().collect(),
            other => panic!("not a model: {other:?}"),
        }
    });
    let Ok(comments) = scan::scan(&text, FileId(7)) else {
        return (None, whole, 0);
    };
    let docs = Docs::new(&text, comments);
    let ctx = Ctx {
        file: FileId(7),
        docs: &docs,
        offset: head.len(),
    };
    let mut cache = ShapeCache::default();
    let shaped = shapes::lower_stmts(&text[head.len()..head.len() + body.len()], &ctx, &mut cache);
    (shaped, whole, cache.hits)
}

/// Fills each `@` of `pattern` with a name from `rng`: mostly identifiers of varying
/// length and initial (some starting like a keyword), sometimes a keyword itself.
fn fill(pattern: &str, rng: &mut fastrand::Rng, keywords: bool) -> String {
    const KEYWORDS: &[&str] = &[
        "param",
        "if",
        "then",
        "else",
        "and",
        "or",
        "not",
        "port",
        "input",
        "output",
        "model",
        "capsule",
        "use",
        "fn",
        "experiment",
    ];
    const STARTS: &[&str] = &[
        "a", "x", "Z", "_", "e", "E", "if_", "in", "nota", "thenx", "orr", "an", "use1", "fnx",
        "i", "n", "o", "mod", "e5", "k",
    ];
    let mut out = String::new();
    for c in pattern.chars() {
        if c != '@' {
            out.push(c);
        } else if keywords && rng.u8(..10) == 0 {
            out.push_str(KEYWORDS[rng.usize(..KEYWORDS.len())]);
        } else {
            out.push_str(STARTS[rng.usize(..STARTS.len())]);
            for _ in 0..rng.usize(..6) {
                out.push(b"abz09_XeE"[rng.usize(..9)] as char);
            }
        }
    }
    out
}

/// Statement patterns: `@` is a name. Keywords, numbers and units are literal.
const PATTERNS: &[&str] = &[
    " 1 @;",
    " 0 @;",
    "\n    @ @ (@ = @);",
    " @ @ (@ = 1.5e3 [kg*m^2/s], @ = -@ ^ 2) { @ = @; @ = 1 };",
    " @ @ { @ = @ }",
    " @ -> @ -> @;",
    " @: @ -> @.@ -> @.1;",
    " @.1.2 -> @.0;",
    " param @ = if @ then @ else 0;",
    " param @;",
    " output @ = not @ and @ or @ <= 1e3;",
    " output @ = @(@, 1 [1/s]) + @.@.@;",
    " input @ = 2e+3 - @;",
    " port @, @;",
    " @ @(@=@);",
    " output @ = if not @ then - @ else @ * 0.5;",
    "\t@\t@\t(\t@\t=\t@\t)\t;",
    " experiment { @ = 1 [s]; @ = 2 };",
];

/// Patterns that never parse: a number with a name glued to it.
const BROKEN: &[&str] = &[" input @ = 1ex;", " @ @ (@ = 1@);", " @ @ (@ = 1e@);"];

/// A body of `statements` patterns; with `odd`, some names are keywords and some
/// statements broken, so that most such bodies do not parse.
fn generated_body(rng: &mut fastrand::Rng, statements: usize, odd: bool) -> String {
    let mut body = String::new();
    for _ in 0..statements {
        let pattern = if odd && rng.u8(..20) == 0 {
            BROKEN[rng.usize(..BROKEN.len())]
        } else {
            PATTERNS[rng.usize(..PATTERNS.len())]
        };
        body.push_str(&fill(pattern, rng, odd));
    }
    body.push('\n');
    body
}

#[test]
fn shapes_rebuilt_from_templates_equal_the_whole_file_parse() {
    let mut rng = fastrand::Rng::with_seed(0x5A9E_5EED);
    let (mut parsed, mut hits, mut odd_parsed) = (0, 0, 0);
    for round in 0..400 {
        // Keywords in place of names mostly break the parse: only some bodies get them.
        let odd = round % 4 == 0;
        let statements = if odd {
            rng.usize(1..8)
        } else {
            rng.usize(1..60)
        };
        let body = generated_body(&mut rng, statements, odd);
        let (shaped, whole, n) = both_ways(&body);
        assert_eq!(shaped, whole, "the shaped parse differs on:\n{body}");
        parsed += usize::from(whole.is_some());
        odd_parsed += usize::from(whole.is_some() && odd);
        hits += n;
    }
    assert!(parsed > 100, "only {parsed} bodies parse");
    assert!(
        odd_parsed > 5,
        "only {odd_parsed} bodies with odd names parse"
    );
    assert!(hits > 3000, "only {hits} statements came from templates");
}

#[test]
fn a_keyword_where_a_name_stands_is_not_the_same_shape() {
    // `if` and `iff` in the same place: the first does not parse, the second does.
    let (shaped, whole, _) = both_ways(" R r (r = iff); R q (r = if);");
    assert_eq!((shaped, whole), (None, None));
    let (shaped, whole, hits) = both_ways(" R r (r = iff); R q (r = ifx);");
    assert!(whole.is_some());
    assert_eq!((shaped, hits), (whole, 1));
}

#[test]
fn a_number_and_a_word_after_it_lex_as_the_grammar_reads_them() {
    // `1e3` is a number; `1ex` is `1` then a word, like `1ab` (both fail to parse).
    for body in [
        " R r (r = 1ab); R q (r = 1ex);",
        " R r (r = 1e3); R q (r = 1ex);",
    ] {
        let (shaped, whole, _) = both_ways(body);
        assert_eq!(shaped, whole, "{body}");
    }
    let (shaped, whole, hits) = both_ways(" R r (r = 1e3 [N]); R q (r = 1e3 [N]);");
    assert!(whole.is_some());
    assert_eq!((shaped, hits), (whole, 1));
}

#[test]
fn a_chain_is_built_almost_entirely_from_templates() {
    let mut body = String::new();
    for i in 1..=2000 {
        body.push_str(&format!(
            "\n    1 v{i}; I m{i} (m = m); 0 s{i}; C k{i} (k = 2 [kN/m]) {{ q0 = 0; }}\n    v{} -> s{i} -> v{i}; v{i} -> m{i};",
            i - 1
        ));
    }
    let (shaped, whole, hits) = both_ways(&body);
    assert!(whole.is_some());
    assert_eq!(shaped, whole);
    // Five segments a cell (the capacitor's `}` ends no segment, the bond's `;` does):
    // the first cell's are parsed, every later one is rebuilt.
    assert_eq!(hits, 5 * 2000 - 5);
}
