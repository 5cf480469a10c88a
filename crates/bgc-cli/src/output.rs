//! Result files: CSV and JSON tables, numbers in shortest round-trip form, and atomic
//! writes so that an interrupted run never leaves a truncated file that looks complete.
//!
//! CSV: a header `t,<outputs…>`, one row per output instant; a run that stopped early
//! ends with a comment line `# incomplete: <reason> at t = <t>`.
//!
//! JSON: `{"columns": ["t", …], "rows": [[t, y…], …], "complete": bool,
//! "error": null | {"message": "…", "t": …}, "stiff_at": null | t}`; non-finite numbers
//! become `null`. `stiff_at` is when dopri5 found the problem stiff (`Stats::stiff_at`).

use std::io::{self, Write};
use std::path::Path;

/// A finished (or stopped) table of results, with names already mapped.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column names, `t` first for time series.
    pub columns: Vec<String>,
    /// Row-major values, `columns.len()` per row.
    pub rows: Vec<Vec<f64>>,
    /// Why the run stopped early (with names), and when.
    pub incomplete: Option<Incomplete>,
    /// When dopri5's stiffness test fired, if it did (a warning: the run went on).
    pub stiff_at: Option<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Incomplete {
    pub reason: String,
    pub t: f64,
}

/// Rust's shortest round-trip form; exponent notation where the plain form is long
/// (`1e-12` rather than eleven zeros and a one), as Rust's `{:?}` does.
pub fn fmt_number(x: f64) -> String {
    let magnitude = x.abs();
    if magnitude != 0.0 && magnitude.is_finite() && !(1e-4..1e16).contains(&magnitude) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

pub fn write_csv(w: &mut dyn Write, table: &Table) -> io::Result<()> {
    writeln!(w, "{}", table.columns.join(","))?;
    for row in &table.rows {
        let cells: Vec<String> = row.iter().map(|&x| fmt_number(x)).collect();
        writeln!(w, "{}", cells.join(","))?;
    }
    if let Some(stop) = &table.incomplete {
        writeln!(
            w,
            "# incomplete: {} at t = {}",
            stop.reason,
            fmt_number(stop.t)
        )?;
    }
    Ok(())
}

pub fn to_json(table: &Table) -> serde_json::Value {
    let error = match &table.incomplete {
        Some(stop) => serde_json::json!({ "message": stop.reason, "t": stop.t }),
        None => serde_json::Value::Null,
    };
    serde_json::json!({
        "columns": table.columns,
        "rows": table.rows,
        "complete": table.incomplete.is_none(),
        "error": error,
        "stiff_at": table.stiff_at,
    })
}

pub fn write_json(w: &mut dyn Write, table: &Table) -> io::Result<()> {
    serde_json::to_writer_pretty(&mut *w, &to_json(table))?;
    writeln!(w)
}

/// Write `table` as CSV, or as JSON when the path ends in `.json`.
pub fn write_table_file(path: &Path, table: &Table) -> io::Result<()> {
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    write_atomically(path, |w| {
        if is_json {
            write_json(w, table)
        } else {
            write_csv(w, table)
        }
    })
}

/// The error of creating a temporary file without the temporary's name, which
/// `tempfile` appends ("at path \"/out/.tmpXjEpEU\"") and which means nothing to the
/// user: the caller names the file they asked for.
pub fn without_temp_path(err: io::Error) -> io::Error {
    // tempfile keeps the OS error only as text inside its wrapper.
    let text = err.to_string();
    match text.split_once(" at path \"") {
        Some((cause, _)) => io::Error::new(err.kind(), cause.to_string()),
        None => err,
    }
}

/// Write through a temporary file in the same folder, then rename it over `path`, so
/// readers see either the old file or the whole new one, never a partial write.
///
/// A path that names something other than a regular file or a folder (`/dev/null`, a
/// FIFO, a terminal) is written in place: renaming over it would replace the device
/// with a regular file, and for `-o /dev/null` run as root that breaks every program
/// on the machine that reads or writes `/dev/null` afterwards. A symbolic link is
/// followed, so the file it points to is replaced, not the link.
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    if let Ok(meta) = std::fs::metadata(path)
        && !meta.is_file()
        && !meta.is_dir()
    {
        let mut out = io::BufWriter::new(std::fs::OpenOptions::new().write(true).open(path)?);
        fill(&mut out)?;
        return out.flush();
    }
    let resolved;
    let path = match std::fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => {
            resolved = std::fs::canonicalize(path)?;
            resolved.as_path()
        }
        _ => path,
    };
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // A result file is an ordinary file: the usual 0644 (less the umask), not the
    // temporary file's private 0600.
    let mut builder = tempfile::Builder::new();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(without_temp_path)?;
    {
        let mut buffered = io::BufWriter::new(tmp.as_file_mut());
        fill(&mut buffered)?;
        buffered.flush()?;
    }
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    /// `-o /dev/null` must leave `/dev/null` a device. Tested on a FIFO, which is
    /// safe to create in a temporary folder: the rename would have replaced it too.
    #[cfg(unix)]
    #[test]
    fn a_fifo_is_written_in_place_and_stays_a_fifo() {
        use std::io::Read;
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("mkfifo not available: skipped");
            return;
        }
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || {
                let mut text = String::new();
                std::fs::File::open(&fifo)
                    .unwrap()
                    .read_to_string(&mut text)
                    .unwrap();
                text
            })
        };
        super::write_atomically(&fifo, |w| w.write_all(b"t,x\n0,1\n")).unwrap();
        assert_eq!(reader.join().unwrap(), "t,x\n0,1\n");
        let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(kind.is_fifo(), "replaced by {kind:?}");
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_is_followed_and_its_target_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("real.csv");
        let link = dir.path().join("link.csv");
        std::fs::write(&target, "old").unwrap();
        std::os::unix::fs::symlink(&target, &link).unwrap();
        super::write_atomically(&link, |w| w.write_all(b"new")).unwrap();
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    }

    use super::*;

    fn table(incomplete: Option<Incomplete>) -> Table {
        Table {
            columns: vec!["t".into(), "x".into()],
            rows: vec![vec![0.0, 1.0], vec![0.1, 0.5e-12], vec![0.2, -3.25]],
            incomplete,
            stiff_at: None,
        }
    }

    #[test]
    fn numbers_round_trip_in_short_form() {
        assert_eq!(fmt_number(0.1), "0.1");
        assert_eq!(fmt_number(1.0), "1");
        assert_eq!(fmt_number(5e-13), "5e-13");
        assert_eq!(fmt_number(1.0 / 3.0).parse::<f64>().unwrap(), 1.0 / 3.0);
        assert_eq!(fmt_number(6.02e23).parse::<f64>().unwrap(), 6.02e23);
    }

    #[test]
    fn csv_has_header_rows_and_incomplete_marker() {
        let mut buf = Vec::new();
        write_csv(&mut buf, &table(None)).unwrap();
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            "t,x\n0,1\n0.1,5e-13\n0.2,-3.25\n"
        );

        let mut buf = Vec::new();
        let stop = Incomplete {
            reason: "state `mass.p` became NaN".into(),
            t: 0.25,
        };
        write_csv(&mut buf, &table(Some(stop))).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(
            text.ends_with("0.2,-3.25\n# incomplete: state `mass.p` became NaN at t = 0.25\n"),
            "{text}"
        );
    }

    #[test]
    fn json_marks_completeness() {
        let done = to_json(&table(None));
        assert_eq!(done["columns"], serde_json::json!(["t", "x"]));
        assert_eq!(done["rows"][2][1], -3.25);
        assert_eq!(done["complete"], true);
        assert!(done["error"].is_null());
        assert!(done["stiff_at"].is_null());
        let stopped = to_json(&table(Some(Incomplete {
            reason: "interrupted".into(),
            t: 0.2,
        })));
        assert_eq!(stopped["complete"], false);
        assert_eq!(stopped["error"]["t"], 0.2);
        let stiff = to_json(&Table {
            stiff_at: Some(0.0125),
            ..table(None)
        });
        assert_eq!(stiff["stiff_at"], 0.0125);
    }

    #[test]
    fn atomic_write_leaves_old_file_when_filling_fails() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("out.csv");
        std::fs::write(&path, "old\n").unwrap();
        let failed = write_atomically(&path, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("disk on fire"))
        });
        assert!(failed.is_err());
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old\n");
        // No temporary file is left behind either.
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);

        write_table_file(&path, &table(None)).unwrap();
        assert!(
            std::fs::read_to_string(&path)
                .unwrap()
                .starts_with("t,x\n0,1\n")
        );
    }
}
