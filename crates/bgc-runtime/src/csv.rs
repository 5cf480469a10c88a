//! CSV of a trace: header `t,<names…>`, one row per output instant, numbers in Rust's
//! shortest round-trip `Display` form, `\n` line ends. The CLI and generated programs
//! both write through here, so their files are byte-identical.

use std::io::Write;

use crate::trace::Trace;

pub fn write_csv<W: Write>(w: &mut W, names: &[&str], trace: &Trace) -> std::io::Result<()> {
    let mut line = String::from("t");
    for name in names {
        line.push(',');
        line.push_str(name);
    }
    line.push('\n');
    w.write_all(line.as_bytes())?;
    for i in 0..trace.len() {
        line.clear();
        line.push_str(&trace.t[i].to_string());
        for value in trace.row(i) {
            line.push(',');
            line.push_str(&value.to_string());
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    Ok(())
}
