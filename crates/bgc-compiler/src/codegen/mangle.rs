//! Model names to Rust identifiers, and model text to escaped Rust and TOML text.
//!
//! Nothing from a model reaches generated source unescaped: identifiers go through
//! [`Mangler`], strings through `{:?}` (a valid Rust literal), comments through
//! [`comment`], TOML values through [`toml_string`].

use std::collections::HashSet;

/// Words that cannot be plain identifiers (strict, reserved and weak keywords, and
/// the ones `r#` cannot rescue).
const KEYWORDS: &[&str] = &[
    "as",
    "async",
    "await",
    "abstract",
    "become",
    "box",
    "break",
    "const",
    "continue",
    "crate",
    "do",
    "dyn",
    "else",
    "enum",
    "extern",
    "false",
    "final",
    "fn",
    "for",
    "gen",
    "if",
    "impl",
    "in",
    "let",
    "loop",
    "macro",
    "macro_rules",
    "match",
    "mod",
    "move",
    "mut",
    "override",
    "priv",
    "pub",
    "raw",
    "ref",
    "return",
    "safe",
    "self",
    "Self",
    "static",
    "struct",
    "super",
    "trait",
    "true",
    "try",
    "type",
    "typeof",
    "union",
    "unsafe",
    "unsized",
    "use",
    "virtual",
    "where",
    "while",
    "yield",
];

/// Names the generated code itself uses in the scope of model variables; a model
/// name equal to one is suffixed. Temporaries are `r<digits>`, also avoided.
const RESERVED: &[&str] = &[
    "p",
    "d",
    "m",
    "t",
    "x",
    "dx",
    "g",
    "y",
    "nw",
    "nv",
    "res",
    "jac",
    "ov",
    "values",
    "dx_odd",
    "g_odd",
    "y_odd",
    "values_odd",
    "failure",
    "result",
    "v",
    "sign",
    "newton",
    "bgc_runtime",
    "std",
    "core",
    "alloc",
    "f64",
    "None",
    "Some",
    "Ok",
    "Err",
    "Model",
    "System",
    "Crossing",
    "Experiment",
    "EXPERIMENT",
    "MODEL_NAME",
    "PARAM_NAMES",
    "OVERRIDABLE",
    "STATE_NAMES",
    "OUTPUT_NAMES",
    "ROOT_ORIGINS",
    "PATTERN",
    "BLOCK_VARS",
    "_",
];

/// Hands out collision-free identifiers, deterministically in the order asked.
#[derive(Debug, Default)]
pub struct Mangler {
    used: HashSet<String>,
}

impl Mangler {
    pub fn new() -> Mangler {
        Mangler::default()
    }

    /// A fresh identifier for `name`: `front.spring.q` is `front__spring__q`; a
    /// keyword or reserved word gets a trailing `_`; a repeat gets `_2`, `_3`, ….
    pub fn mangle(&mut self, name: &str) -> String {
        let base = base_ident(name);
        let mut candidate = base.clone();
        let mut n = 2;
        while !self.used.insert(candidate.clone()) {
            candidate = format!("{base}_{n}");
            n += 1;
        }
        candidate
    }
}

/// The identifier for `name` before collisions are resolved.
fn base_ident(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        match c {
            'a'..='z' | 'A'..='Z' | '0'..='9' | '_' => out.push(c),
            '.' => out.push_str("__"),
            _ => out.push('_'),
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    let digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit() || b == b'_');
    let temp_like =
        out.len() > 1 && out.starts_with('r') && out[1..].bytes().all(|b| b.is_ascii_digit());
    // A loop's counter `lj`, its locals `lv<n>_<n>` and carried values `lc<n>_<n>_<n>`.
    let loop_like =
        out == "lj" || ((out.starts_with("lv") || out.starts_with("lc")) && digits(&out[2..]));
    if KEYWORDS.contains(&out.as_str())
        || RESERVED.contains(&out.as_str())
        || temp_like
        || loop_like
    {
        out.push('_');
    }
    out
}

/// Text for a `//` comment: one line, control characters escaped.
pub fn comment(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            if c.is_control() {
                c.escape_default().collect::<Vec<_>>()
            } else {
                vec![c]
            }
        })
        .collect()
}

/// A TOML basic string, quotes included.
pub fn toml_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A Cargo package name from anything: ASCII letters, digits, `-` and `_` only,
/// starting with a letter.
pub fn package_name(text: &str) -> String {
    let mut out: String = text
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if !out.starts_with(|c: char| c.is_ascii_alphabetic()) {
        out.insert_str(0, "model_");
    }
    out
}

/// An exact `f64` literal: `{:?}` prints the shortest text that reads back to the
/// same bits; non-finite values use the named constants; negatives are parenthesized
/// so they can be a method receiver.
pub fn float_literal(v: f64) -> String {
    if v.is_nan() {
        "f64::NAN".to_string()
    } else if v == f64::INFINITY {
        "f64::INFINITY".to_string()
    } else if v == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".to_string()
    } else if v.is_sign_negative() {
        format!("({v:?}_f64)")
    } else {
        format!("{v:?}_f64")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hostile_names_become_distinct_identifiers() {
        let mut m = Mangler::new();
        let names = [
            "fn",
            "r#type",
            "self",
            "Self",
            "a.b",
            "a__b",
            "*/ evil",
            "\"quote\\",
            "9lives",
            "r12",
            "",
            "_",
        ];
        let got: Vec<String> = names.iter().map(|n| m.mangle(n)).collect();
        assert_eq!(
            got,
            [
                "fn_", "r_type", "self_", "Self_", "a__b", "a__b_2", "___evil", "_quote_",
                "_9lives", "r12_", "__", "___2"
            ]
        );
    }

    #[test]
    fn loop_names_are_avoided() {
        let mut m = Mangler::new();
        let got: Vec<String> = ["lj", "lv3_0", "lc0_12_1", "lv3x", "lcd"]
            .iter()
            .map(|n| m.mangle(n))
            .collect();
        assert_eq!(got, ["lj_", "lv3_0_", "lc0_12_1_", "lv3x", "lcd"]);
    }

    #[test]
    fn literals_read_back_exactly() {
        for v in [0.1, -0.0, 1e-300, 5e-324, 1.7976931348623157e308, -2.5, 3.0] {
            let text = float_literal(v)
                .trim_matches(|c| c == '(' || c == ')')
                .replace("_f64", "");
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{text}"
            );
        }
        assert_eq!(float_literal(f64::NEG_INFINITY), "f64::NEG_INFINITY");
    }

    #[test]
    fn toml_and_comments_are_escaped() {
        assert_eq!(toml_string("a\"b\\c\n"), "\"a\\\"b\\\\c\\u000A\"");
        assert_eq!(comment("x */\ny"), "x */\\ny");
        assert_eq!(package_name("9 lives!"), "model_9_lives_");
    }
}
