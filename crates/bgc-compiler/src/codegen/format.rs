//! Formatting generated Rust with `rustfmt`, when it is installed.

use std::io::Write;
use std::process::{Command, Stdio};

/// Beyond this size formatting costs more than it helps a reader.
const MAX_FORMATTED_BYTES: usize = 4 << 20;

/// `text` formatted by `rustfmt --edition 2021`, or unchanged if rustfmt is missing,
/// fails, or the text is very large.
pub fn rustfmt(text: &str) -> String {
    if text.len() > MAX_FORMATTED_BYTES {
        return text.to_string();
    }
    let child = Command::new("rustfmt")
        .args(["--edition", "2021", "--emit", "stdout", "--quiet"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut child) = child else {
        return text.to_string();
    };
    // Write from another thread so a full stdout pipe cannot deadlock the write.
    let input = text.to_string();
    let mut stdin = child.stdin.take();
    let writer = std::thread::spawn(move || {
        if let Some(stdin) = stdin.as_mut() {
            let _ = stdin.write_all(input.as_bytes());
        }
    });
    let output = child.wait_with_output();
    let _ = writer.join();
    match output {
        Ok(out) if out.status.success() && !out.stdout.is_empty() => {
            String::from_utf8(out.stdout).unwrap_or_else(|_| text.to_string())
        }
        _ => text.to_string(),
    }
}
