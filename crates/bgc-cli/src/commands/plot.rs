//! `bgc plot A.csv B.csv … --columns heave,pitch -o out.png`: overlay columns of
//! several CSV files (from `bgc sim`, `freq` or `sweep`), one panel per column, one
//! curve per file — e.g. the passive and the semi-active vehicle on the same axes.

use std::path::{Path, PathBuf};

use clap::Args;

use crate::error::CliError;
use crate::plot::{self, Panel};

#[derive(Clone, Debug, Args)]
pub struct PlotArgs {
    /// CSV files with a header row (lines starting with `#` are skipped).
    #[arg(required = true, value_name = "CSV")]
    pub files: Vec<PathBuf>,
    /// The columns to draw, one panel each (comma-separated or repeated).
    #[arg(long, value_delimiter = ',', required = true, value_name = "NAMES")]
    pub columns: Vec<String>,
    /// The x column. Default: the first column of each file.
    #[arg(long, value_name = "NAME")]
    pub x: Option<String>,
    /// Legend names, one per file in order (default: the file names).
    #[arg(long = "label", value_name = "NAME")]
    pub labels: Vec<String>,
    /// Logarithmic x axis (frequency responses).
    #[arg(long)]
    pub log_x: bool,
    /// The plot's title.
    #[arg(long, default_value = "")]
    pub title: String,
    /// The image (`.png` or `.svg`).
    #[arg(short = 'o', long = "output", value_name = "OUT", required = true)]
    pub out: PathBuf,
}

/// A CSV table: its header and numeric rows.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTable {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl CsvTable {
    fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

/// Parse CSV text of numbers (`NaN`, `inf` allowed); `Err` names the bad line.
pub fn parse_csv(text: &str) -> Result<CsvTable, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let Some((_, header)) = lines.next() else {
        return Err("the file is empty".into());
    };
    let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let mut rows = Vec::new();
    for (number, line) in lines {
        let row: Vec<f64> = line
            .split(',')
            .map(|cell| cell.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("line {}: not a row of numbers: `{line}`", number + 1))?;
        if row.len() != columns.len() {
            return Err(format!(
                "line {}: {} values for {} columns",
                number + 1,
                row.len(),
                columns.len()
            ));
        }
        rows.push(row);
    }
    Ok(CsvTable { columns, rows })
}

pub fn run(args: &PlotArgs) -> Result<(), CliError> {
    if !args.labels.is_empty() && args.labels.len() != args.files.len() {
        return Err(CliError::usage(format!(
            "{} --label for {} files: give one per file, or none",
            args.labels.len(),
            args.files.len()
        )));
    }
    let mut tables = Vec::with_capacity(args.files.len());
    for path in &args.files {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::usage(format!("cannot read `{}`: {e}", path.display())))?;
        let table =
            parse_csv(&text).map_err(|e| CliError::usage(format!("`{}`: {e}", path.display())))?;
        tables.push(table);
    }
    let names: Vec<String> = if args.labels.is_empty() {
        args.files.iter().map(|p| file_label(p)).collect()
    } else {
        args.labels.clone()
    };
    let panels = panels(&tables, &names, args)?;
    plot::plot(&args.out, &args.title, &panels).map_err(|e| CliError::plot(&args.out, e))?;
    crate::note!("plot written to {}", args.out.display());
    Ok(())
}

fn file_label(path: &Path) -> String {
    path.file_stem().map_or_else(
        || path.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

fn panels(tables: &[CsvTable], names: &[String], args: &PlotArgs) -> Result<Vec<Panel>, CliError> {
    let missing = |file: &Path, table: &CsvTable, column: &str| {
        CliError::usage(format!(
            "`{}` has no column `{column}` (columns: {})",
            file.display(),
            table.columns.join(", ")
        ))
    };
    let x_label = args.x.clone().unwrap_or_else(|| {
        tables
            .first()
            .and_then(|t| t.columns.first().cloned())
            .unwrap_or_default()
    });
    let mut panels: Vec<Panel> = args
        .columns
        .iter()
        .map(|column| Panel {
            x_label: x_label.clone(),
            y_label: column.clone(),
            curves: Vec::new(),
            log_x: args.log_x,
        })
        .collect();
    for ((table, file), name) in tables.iter().zip(&args.files).zip(names) {
        let x = match &args.x {
            Some(x) => table.column(x).ok_or_else(|| missing(file, table, x))?,
            None => 0,
        };
        for (panel, column) in panels.iter_mut().zip(&args.columns) {
            let y = table
                .column(column)
                .ok_or_else(|| missing(file, table, column))?;
            let points = table.rows.iter().map(|r| (r[x], r[y])).collect();
            panel.curves.push((name.clone(), points));
        }
    }
    Ok(panels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_with_comments_and_nan() {
        let table = parse_csv("t,x,v\n0,1,NaN\n0.5,2,-3e-2\n# run 1 failed\n").unwrap();
        assert_eq!(table.columns, ["t", "x", "v"]);
        assert_eq!(table.rows.len(), 2);
        assert!(table.rows[0][2].is_nan());
        assert_eq!(table.rows[1], [0.5, 2.0, -0.03]);
    }

    #[test]
    fn bad_rows_are_named() {
        assert_eq!(
            parse_csv("t,x\n0,1\n1,abc\n").unwrap_err(),
            "line 3: not a row of numbers: `1,abc`"
        );
        assert_eq!(
            parse_csv("t,x\n0\n").unwrap_err(),
            "line 2: 1 values for 2 columns"
        );
        assert!(parse_csv("# only a comment\n").is_err());
    }

    #[test]
    fn one_panel_per_column_one_curve_per_file() {
        let a = parse_csv("t,heave\n0,0\n1,2\n").unwrap();
        let b = parse_csv("t,heave\n0,0\n1,1\n").unwrap();
        let args = PlotArgs {
            files: vec!["passive.csv".into(), "rs.csv".into()],
            columns: vec!["heave".into()],
            x: None,
            labels: Vec::new(),
            log_x: false,
            title: String::new(),
            out: "out.png".into(),
        };
        let names = vec!["passive".to_string(), "rs".to_string()];
        let panels = panels(&[a.clone(), b], &names, &args).unwrap();
        assert_eq!(panels.len(), 1);
        assert_eq!(panels[0].curves.len(), 2);
        assert_eq!(
            panels[0].curves[1],
            ("rs".to_string(), vec![(0.0, 0.0), (1.0, 1.0)])
        );
        let bad = PlotArgs {
            columns: vec!["pitch".into()],
            ..args
        };
        assert_eq!(panels_err(&[a], &bad), 2);
    }

    fn panels_err(tables: &[CsvTable], args: &PlotArgs) -> u8 {
        panels(tables, &["a".to_string()], args).unwrap_err().code
    }
}
