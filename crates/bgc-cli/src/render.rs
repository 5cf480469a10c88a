//! Diagnostics to text with codespan-reporting: `file:line:col`, labels, notes, the
//! hint as `= help:`, and a cargo-style summary line.

use std::collections::HashMap;

use bgc_parser::{Diagnostic, FileId, Severity, Source};
use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFiles;
use codespan_reporting::term;

/// The loaded sources in codespan's own file database, keyed by our ids.
struct Files {
    db: SimpleFiles<String, String>,
    index: HashMap<FileId, usize>,
}

impl Files {
    fn new(sources: &[Source]) -> Files {
        let mut db = SimpleFiles::new();
        let mut index = HashMap::new();
        for source in sources {
            index.insert(source.id, db.add(source.name.clone(), source.text.clone()));
        }
        Files { db, index }
    }

    fn file(&self, id: FileId) -> usize {
        // Every span a stage produces points into a file the world loaded.
        *self
            .index
            .get(&id)
            .expect("diagnostic span in a file the world never loaded")
    }
}

fn convert(files: &Files, diag: &Diagnostic) -> cs::Diagnostic<usize> {
    let severity = match diag.severity {
        Severity::Error => cs::Severity::Error,
        Severity::Warning => cs::Severity::Warning,
        Severity::Note => cs::Severity::Note,
    };
    let primary = &diag.primary;
    let mut labels = vec![
        cs::Label::primary(files.file(primary.span.file), primary.span.range())
            .with_message(primary.message.clone()),
    ];
    labels.extend(diag.secondary.iter().map(|label| {
        cs::Label::secondary(files.file(label.span.file), label.span.range())
            .with_message(label.message.clone())
    }));
    let mut notes = diag.notes.clone();
    if let Some(hint) = &diag.hint {
        notes.push(format!("help: {hint}"));
    }
    cs::Diagnostic::new(severity)
        .with_code(diag.code)
        .with_message(diag.message.clone())
        .with_labels(labels)
        .with_notes(notes)
}

/// All diagnostics as plain text (no colour), each followed by a blank line.
pub fn to_string(sources: &[Source], diags: &[Diagnostic]) -> String {
    let files = Files::new(sources);
    let config = term::Config::default();
    let mut out = String::new();
    for diag in diags {
        term::emit_to_string(&mut out, &config, &files.db, &convert(&files, diag))
            .expect("rendering into a String cannot fail for loaded files");
    }
    out
}

/// Print the diagnostics to stderr, in colour when stderr is a terminal.
pub fn emit_stderr(sources: &[Source], diags: &[Diagnostic]) {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        // Ignored on failure, as `note!` does: a closed stderr must not fail the command.
        let _ =
            std::io::Write::write_all(&mut std::io::stderr(), to_string(sources, diags).as_bytes());
        return;
    }
    let files = Files::new(sources);
    let config = term::Config::default();
    let stream = term::termcolor::StandardStream::stderr(term::termcolor::ColorChoice::Auto);
    let mut lock = stream.lock();
    for diag in diags {
        // A failed write to the terminal leaves nothing better to do than carry on.
        let _ = term::emit_to_write_style(&mut lock, &config, &files.db, &convert(&files, diag));
    }
}

/// `error: could not compile `file` (N errors, M warnings)` when there are errors,
/// `warning: `file` generated M warnings` when there are only warnings, else `None`.
pub fn summary(file: &str, diags: &[Diagnostic]) -> Option<String> {
    let count = |s| diags.iter().filter(|d| d.severity == s).count();
    let (errors, warnings) = (count(Severity::Error), count(Severity::Warning));
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    if errors > 0 {
        let mut counts = plural(errors, "error");
        if warnings > 0 {
            counts.push_str(&format!(", {}", plural(warnings, "warning")));
        }
        Some(format!("error: could not compile `{file}` ({counts})"))
    } else if warnings > 0 {
        Some(format!(
            "warning: `{file}` generated {}",
            plural(warnings, "warning")
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bgc_parser::Span;

    fn source() -> Source {
        Source {
            id: FileId(0),
            name: "m.bg".to_string(),
            text: "model M {\n    I mass (m = 1);\n    I mass (m = 2);\n}\n".to_string(),
        }
    }

    #[test]
    fn renders_location_labels_notes_and_help() {
        let src = source();
        let first = src.text.find("mass").unwrap();
        let second = src.text.rfind("mass").unwrap();
        let diag = Diagnostic::error(
            "R001",
            Span::new(FileId(0), second, second + 4),
            "`mass` is declared twice",
        )
        .with_label("second declaration")
        .with_secondary(
            Span::new(FileId(0), first, first + 4),
            "first declared here",
        )
        .with_note("names share one namespace per model")
        .with_hint("rename one of them");
        let text = to_string(&[src], &[diag]);
        let expected = "\
error[R001]: `mass` is declared twice
  ┌─ m.bg:3:7
  │
2 │     I mass (m = 1);
  │       ---- first declared here
3 │     I mass (m = 2);
  │       ^^^^ second declaration
  │
  = names share one namespace per model
  = help: rename one of them

";
        assert_eq!(text, expected);
    }

    #[test]
    fn summary_counts_errors_and_warnings() {
        let span = Span::new(FileId(0), 0, 1);
        let e = Diagnostic::error("P001", span, "x");
        let w = Diagnostic::warning("C001", span, "y");
        assert_eq!(
            summary("m.bg", &[e.clone(), w.clone(), e]).as_deref(),
            Some("error: could not compile `m.bg` (2 errors, 1 warning)")
        );
        assert_eq!(
            summary("m.bg", &[w]).as_deref(),
            Some("warning: `m.bg` generated 1 warning")
        );
        assert_eq!(summary("m.bg", &[]), None);
    }
}
