//! The pest parser generated from `grammar.pest`, and the translation of its errors
//! into `P001` diagnostics that name what was expected in words, never as rule names.

use pest::Parser as _;
use pest::error::{Error, ErrorVariant, InputLocation};
use pest::iterators::Pair;

use crate::codes;
use crate::diag::Diagnostic;
use crate::span::{FileId, Span};

#[derive(pest_derive::Parser)]
#[grammar = "grammar.pest"]
struct BgParser;

/// Parses a whole file into its `file` pair.
pub(crate) fn parse_file(text: &str, file: FileId) -> Result<Pair<'_, Rule>, Diagnostic> {
    let mut pairs =
        BgParser::parse(Rule::file, text).map_err(|err| syntax_error(text, file, &err))?;
    Ok(pairs
        .next()
        .expect("the `file` rule yields exactly one pair"))
}

fn syntax_error(text: &str, file: FileId, err: &Error<Rule>) -> Diagnostic {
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
fn expected_phrase(positives: &[Rule]) -> String {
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

fn describe(rule: Rule) -> &'static str {
    match rule {
        Rule::EOI => END,
        // pest names the whole file when several item alternatives fail at its start.
        Rule::file => ITEM,
        Rule::kw_use | Rule::kw_fn | Rule::kw_model | Rule::kw_capsule => ITEM,
        Rule::use_item | Rule::fn_item | Rule::component => ITEM,
        Rule::kw_port | Rule::kw_param | Rule::kw_input | Rule::kw_output | Rule::kw_experiment => {
            STATEMENT
        }
        Rule::port_stmt | Rule::param_stmt | Rule::input_stmt | Rule::output_stmt => STATEMENT,
        Rule::experiment | Rule::decl | Rule::bonds | Rule::kind | Rule::junction_kind => STATEMENT,
        Rule::ident | Rule::keyword => NAME,
        Rule::use_module => "a module path",
        Rule::use_list => "`{`",
        Rule::integer => "a port number",
        Rule::port_ref => "a port reference",
        Rule::expr | Rule::if_head | Rule::kw_if | Rule::neg | Rule::not => EXPRESSION,
        Rule::quantity | Rule::number | Rule::call | Rule::path | Rule::paren => EXPRESSION,
        Rule::or | Rule::and | Rule::le | Rule::ge | Rule::lt | Rule::gt | Rule::eq | Rule::ne => {
            "an operator"
        }
        Rule::add | Rule::sub | Rule::mul | Rule::div | Rule::pow => "an operator",
        Rule::kw_then => "`then`",
        Rule::kw_else => "`else`",
        Rule::semi => "`;`",
        Rule::comma => "`,`",
        Rule::colon => "`:`",
        Rule::dcolon => "`::`",
        Rule::assign => "`=`",
        Rule::arrow => "`->`",
        Rule::lparen | Rule::fn_params | Rule::decl_args => "`(`",
        Rule::rparen => "`)`",
        Rule::lbrace | Rule::decl_laws => "`{`",
        Rule::rbrace => "`}`",
        Rule::lbracket | Rule::unit => "a unit `[…]`",
        Rule::rbracket => "`]`",
        Rule::unit_factor | Rule::unit_name => "a unit name",
        Rule::unit_mul => "`*`",
        Rule::unit_div => "`/`",
        Rule::unit_pow => "`^`",
        Rule::unit_power => "an integer power",
        Rule::setting => "a setting `name = value`",
        Rule::string | Rule::string_body => "a string",
        Rule::arg => "an argument `name = value`",
        Rule::law => "a law `name = expression`",
        // Silent rules never reach an error report.
        Rule::WHITESPACE | Rule::COMMENT | Rule::item | Rule::ident_char => "valid syntax",
        Rule::stmt | Rule::prefix | Rule::infix | Rule::primary => "valid syntax",
    }
}

fn hint(text: &str, pos: usize, positives: &[Rule], found: &Found) -> Option<String> {
    if found.keyword && positives.contains(&Rule::ident) {
        return Some(format!(
            "{} is reserved and cannot be used as a name",
            found.what
        ));
    }
    if found.what == "`=`" && positives.iter().any(|r| matches!(r, Rule::eq | Rule::lt)) {
        return Some("to compare, write `==`".to_string());
    }
    let before = text.get(..pos).unwrap_or("");
    let starts_line = before.trim_end_matches([' ', '\t', '\r']).ends_with('\n');
    if positives.contains(&Rule::semi) && starts_line {
        return Some("is a `;` missing at the end of the previous line?".to_string());
    }
    None
}
