//! The pest parsers generated from `grammar.pest`, and the translation of their errors
//! into `P001` diagnostics that name what was expected in words, never as rule names.
//!
//! Parsing runs on `grammar_fast.pest` (punctuation rules silent, so the tree holds only
//! what lowering reads). When it fails, the same text is parsed again with
//! `grammar.pest`, whose punctuation rules are named, so the error can say "expected
//! `;`". The two grammars accept the same language: a test regenerates the fast one
//! from the other and checks they agree.

use pest::Parser as _;
use pest::error::{Error, ErrorVariant, InputLocation};
use pest::iterators::Pair;

use crate::codes;
use crate::diag::Diagnostic;
use crate::span::{FileId, Span};
use crate::split::PieceKind;

pub(crate) use fast::Rule;

mod fast {
    #[derive(pest_derive::Parser)]
    #[grammar = "grammar_fast.pest"]
    pub(super) struct FastParser;
}

mod detailed {
    #[derive(pest_derive::Parser)]
    #[grammar = "grammar.pest"]
    pub(super) struct DetailedParser;
}

use detailed::Rule as Named;

/// The punctuation rules that `grammar_fast.pest` makes silent.
#[cfg(test)]
const SILENT_IN_FAST: [&str; 13] = [
    "semi", "comma", "colon", "dcolon", "assign", "arrow", "lparen", "rparen", "lbrace", "rbrace",
    "lbracket", "rbracket", "unit_pow",
];

/// Rules that `grammar_fast.pest` defines differently, for speed: each accepts exactly
/// the language of its `grammar.pest` original and yields the same pairs, but fails
/// sooner. The named grammar keeps the plain forms, since which alternatives pest tried
/// decides what a syntax error says was expected.
#[cfg(test)]
const FAST_OVERRIDES: [(&str, &str); 7] = [
    // Names mostly contain lowercase letters and digits: test those first.
    (
        "ident_char",
        "ident_char = _{ 'a'..'z' | '0'..'9' | 'A'..'Z' | \"_\" }",
    ),
    // No keyword starts with these characters, so a name starting with one needs no
    // keyword test (eleven failed alternatives).
    (
        "ident",
        "ident   = @{ non_keyword_start ~ ident_char* | !keyword ~ ASCII_ALPHA_LOWER ~ ident_char* }",
    ),
    (
        "kind",
        "kind          = @{ (\"0\" | \"1\") ~ !(ident_char | \".\") | non_keyword_start ~ ident_char* | !keyword ~ ASCII_ALPHA_LOWER ~ ident_char* }\n\
         non_keyword_start = _{ 'A'..'Z' | 'b'..'b' | 'd'..'d' | 'g'..'h' | 'j'..'l' | 'q'..'s' | 'v'..'z' | \"_\" }",
    ),
    // One call matches a whole run of blanks, instead of one call (and a `COMMENT`
    // attempt) per character; the implicit `WHITESPACE*` accepts the same text.
    (
        "WHITESPACE",
        r#"WHITESPACE = _{ (' '..' ' | '\t'..'\n' | '\r'..'\r' | "\u{FEFF}")+ }"#,
    ),
    // Keyword statements start with a keyword and the others (a kind, a name or a port)
    // never do, so one `keyword` test spares five failed keyword rules per declaration
    // or bond chain.
    (
        "stmt",
        "stmt = _{ &keyword ~ (port_stmt | param_stmt | input_stmt | output_stmt | experiment) | decl | bonds }",
    ),
    // Every operator starts with one of these characters; an expression usually ends
    // at `,`, `;` or `)`, where thirteen failed operator rules are spared.
    (
        "infix",
        "infix  = _{ &('*'..'+' | '-'..'-' | '/'..'/' | '<'..'>' | '!'..'!' | '^'..'^' | 'a'..'a' | 'o'..'o') ~ (or | and | le | ge | lt | gt | eq | ne | add | sub | mul | div | pow) }",
    ),
    (
        "prefix",
        "prefix = _{ &('i'..'i' | '-'..'-' | 'n'..'n') ~ (if_head | neg | not) }",
    ),
];

/// `grammar_fast.pest` as derived from `grammar.pest`.
#[cfg(test)]
pub(crate) fn fast_grammar(detailed: &str) -> String {
    let mut out = String::from(
        "// GENERATED from grammar.pest by `grammar::fast_grammar` (run the parser's unit tests\n\
         // with UPDATE_EXPECT=1 to regenerate); punctuation rules are silent here, and the\n\
         // rules in `FAST_OVERRIDES` are rewritten to fail sooner. Do not edit.\n",
    );
    for line in detailed.lines() {
        let name = line.split_whitespace().next().unwrap_or("");
        if let Some((_, rule)) = FAST_OVERRIDES.iter().find(|(n, _)| *n == name) {
            out.push_str(rule);
        } else if SILENT_IN_FAST.contains(&name) {
            out.push_str(&line.replacen("= {", "= _{", 1));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out.push_str(PIECE_RULES);
    out
}

/// Entry rules of the fast grammar alone: a large file is parsed piece by piece
/// (`split.rs` cuts it, `chunked.rs` puts it together), each piece with one of these.
/// A failed piece is never reported; the whole file is parsed again instead.
#[cfg(test)]
const PIECE_RULES: &str = "
// ---------------------------------------------------------------- pieces (fast grammar only)

piece_items = { SOI ~ item* ~ EOI }
piece_head  = { SOI ~ (kw_model | kw_capsule) ~ ident ~ lbrace ~ EOI }
piece_stmts = { SOI ~ stmt* ~ EOI }
piece_tail  = { SOI ~ rbrace ~ EOI }
";

/// Whether the fast and the named grammar both accept `text` or both reject it.
#[cfg(test)]
pub(crate) fn grammars_agree(text: &str) -> bool {
    let fast = fast::FastParser::parse(Rule::file, text).is_ok();
    fast == detailed::DetailedParser::parse(Named::file, text).is_ok()
}

/// Parses one piece of a file (see `split.rs`) into the pair of its entry rule, or
/// `None` if it does not parse.
pub(crate) fn parse_piece(kind: PieceKind, text: &str) -> Option<Pair<'_, Rule>> {
    let rule = match kind {
        PieceKind::Items => Rule::piece_items,
        PieceKind::Head => Rule::piece_head,
        PieceKind::Stmts => Rule::piece_stmts,
        PieceKind::Tail => Rule::piece_tail,
    };
    fast::FastParser::parse(rule, text).ok()?.next()
}

/// Parses a whole file into its `file` pair.
pub(crate) fn parse_file(text: &str, file: FileId) -> Result<Pair<'_, Rule>, Diagnostic> {
    match fast::FastParser::parse(Rule::file, text) {
        Ok(mut pairs) => Ok(pairs
            .next()
            .expect("the `file` rule yields exactly one pair")),
        Err(fast_err) => Err(match detailed::DetailedParser::parse(Named::file, text) {
            Err(err) => syntax_error(text, file, &err),
            // Cannot happen while the grammars agree; report the fast parser's position.
            Ok(_) => {
                let pos = match fast_err.location {
                    InputLocation::Pos(pos) | InputLocation::Span((pos, _)) => pos,
                };
                Diagnostic::error(codes::SYNTAX, Span::new(file, pos, pos), "syntax error")
            }
        }),
    }
}

fn syntax_error(text: &str, file: FileId, err: &Error<Named>) -> Diagnostic {
    let pos = match err.location {
        InputLocation::Pos(pos) => pos,
        InputLocation::Span((start, _)) => start,
    };
    let found = Found::at(text, pos);
    let span = Span::new(file, pos, pos + found.len);
    match &err.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let expected = expected_phrase(positives);
            let mut diag = Diagnostic::error(
                codes::SYNTAX,
                span,
                format!("expected {expected}, found {}", found.what),
            )
            .with_label(format!("expected {expected}"));
            if let Some(hint) = hint(text, pos, positives, &found) {
                diag = diag.with_hint(hint);
            }
            diag
        }
        // pest's own limits (its stack guard) report themselves as custom errors.
        ErrorVariant::CustomError { message } => Diagnostic::error(
            codes::SYNTAX,
            span,
            format!("the parser gave up here: {message}"),
        ),
    }
}

/// What the parser found where it stopped.
struct Found {
    /// For the message: "end of file", "`}`", "keyword `if`", "`x`".
    what: String,
    /// Its length in bytes, for the span.
    len: usize,
    keyword: bool,
}

impl Found {
    fn at(text: &str, pos: usize) -> Found {
        let rest = text.get(pos..).unwrap_or("");
        let Some(first) = rest.chars().next() else {
            return Found {
                what: "end of file".to_string(),
                len: 0,
                keyword: false,
            };
        };
        if first.is_ascii_alphanumeric() || first == '_' || first == '.' {
            let len = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '.'))
                .unwrap_or(rest.len());
            let word = &rest[..len];
            let keyword = KEYWORDS.contains(&word);
            let what = if keyword {
                format!("keyword `{word}`")
            } else {
                format!("`{word}`")
            };
            return Found { what, len, keyword };
        }
        let what = match first {
            '`' => "a backtick".to_string(),
            c if c.is_control() || c.is_whitespace() => {
                format!("the character `{}`", c.escape_unicode())
            }
            c => format!("`{c}`"),
        };
        Found {
            what,
            len: first.len_utf8(),
            keyword: false,
        }
    }
}

const KEYWORDS: [&str; 15] = [
    "use",
    "fn",
    "capsule",
    "model",
    "port",
    "param",
    "input",
    "output",
    "experiment",
    "if",
    "then",
    "else",
    "and",
    "or",
    "not",
];

/// Phrases for the rules pest says it expected, grouped so a statement position reads
/// "a statement or `}`" rather than listing a dozen keywords.
fn expected_phrase(positives: &[Named]) -> String {
    let mut phrases: Vec<&str> = Vec::new();
    for &rule in positives {
        let phrase = describe(rule);
        if !phrases.contains(&phrase) {
            phrases.push(phrase);
        }
    }
    // A name starts statements and expressions; the broader phrase already says so.
    if phrases.contains(&STATEMENT) || phrases.contains(&EXPRESSION) {
        phrases.retain(|p| *p != NAME);
    }
    // So does `(`, where an operand is expected.
    if phrases.contains(&EXPRESSION) {
        phrases.retain(|p| *p != "`(`");
    }
    // "expected an item or end of file" reads better than the other way round.
    if let Some(idx) = phrases.iter().position(|p| *p == END) {
        let end = phrases.remove(idx);
        phrases.push(end);
    }
    match phrases.as_slice() {
        [] => "valid syntax".to_string(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

const ITEM: &str = "an item (`use`, `fn`, `model` or `capsule`)";
const STATEMENT: &str = "a statement";
const EXPRESSION: &str = "an expression";
const NAME: &str = "a name";
const END: &str = "end of file";

fn describe(rule: Named) -> &'static str {
    match rule {
        Named::EOI => END,
        // pest names the whole file when several item alternatives fail at its start.
        Named::file => ITEM,
        Named::kw_use | Named::kw_fn | Named::kw_model | Named::kw_capsule => ITEM,
        Named::use_item | Named::fn_item | Named::component => ITEM,
        Named::kw_port
        | Named::kw_param
        | Named::kw_input
        | Named::kw_output
        | Named::kw_experiment => STATEMENT,
        Named::port_stmt | Named::param_stmt | Named::input_stmt | Named::output_stmt => STATEMENT,
        Named::experiment | Named::decl | Named::bonds | Named::kind => STATEMENT,
        Named::ident | Named::keyword => NAME,
        Named::use_module => "a module path",
        Named::use_list => "`{`",
        Named::integer => "a port number",
        Named::port_ref => "a port reference",
        Named::expr | Named::if_head | Named::kw_if | Named::neg | Named::not => EXPRESSION,
        Named::quantity | Named::number | Named::call | Named::path | Named::paren => EXPRESSION,
        Named::or
        | Named::and
        | Named::le
        | Named::ge
        | Named::lt
        | Named::gt
        | Named::eq
        | Named::ne => "an operator",
        Named::add | Named::sub | Named::mul | Named::div | Named::pow => "an operator",
        Named::kw_then => "`then`",
        Named::kw_else => "`else`",
        Named::semi => "`;`",
        Named::comma => "`,`",
        Named::colon => "`:`",
        Named::dcolon => "`::`",
        Named::assign => "`=`",
        Named::arrow => "`->`",
        Named::lparen | Named::fn_params | Named::decl_args => "`(`",
        Named::rparen => "`)`",
        Named::lbrace | Named::decl_laws => "`{`",
        Named::rbrace => "`}`",
        Named::lbracket | Named::unit => "a unit `[…]`",
        Named::rbracket => "`]`",
        Named::unit_factor | Named::unit_name => "a unit name",
        Named::unit_mul => "`*`",
        Named::unit_div => "`/`",
        Named::unit_pow => "`^`",
        Named::unit_power => "an integer power",
        Named::setting => "a setting `name = value`",
        Named::string | Named::string_body => "a string",
        Named::arg => "an argument `name = value`",
        Named::law => "a law `name = expression`",
        // Silent rules never reach an error report.
        Named::WHITESPACE | Named::COMMENT | Named::item | Named::ident_char => "valid syntax",
        Named::stmt | Named::prefix | Named::infix | Named::primary => "valid syntax",
    }
}

fn hint(text: &str, pos: usize, positives: &[Named], found: &Found) -> Option<String> {
    if found.keyword && positives.contains(&Named::ident) {
        return Some(format!(
            "{} is reserved and cannot be used as a name",
            found.what
        ));
    }
    if found.what == "`=`" && positives.iter().any(|r| matches!(r, Named::eq | Named::lt)) {
        return Some("to compare, write `==`".to_string());
    }
    let before = text.get(..pos).unwrap_or("");
    let starts_line = before.trim_end_matches([' ', '\t', '\r']).ends_with('\n');
    if positives.contains(&Named::semi) && starts_line {
        return Some("is a `;` missing at the end of the previous line?".to_string());
    }
    None
}
