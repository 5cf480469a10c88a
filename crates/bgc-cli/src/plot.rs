//! Plots with plotters: stacked panels (one per quantity), PNG or SVG by extension,
//! text set in the bundled DejaVu Sans so no system font lookup is needed.

use std::path::Path;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// DejaVu Sans, licence in `assets/DejaVu-LICENSE.txt`.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// One stacked panel: several named curves sharing axes.
#[derive(Clone, Debug)]
pub struct Panel {
    pub x_label: String,
    pub y_label: String,
    /// `(legend name, points)`.
    pub curves: Vec<(String, Vec<(f64, f64)>)>,
    /// Logarithmic x axis (frequency plots); x values must then be positive.
    pub log_x: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("unsupported plot format `{0}` (use .png or .svg)")]
    Format(String),
    #[error("cannot draw the plot: {0}")]
    Draw(String),
    /// Shown after the caller's "cannot write the plot `PATH`: ".
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is a fixed asset: failing to parse it is a build defect, not user input.
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("bundled DejaVu Sans does not parse"));
    });
}

/// Draw `panels` stacked top to bottom under `title`, into `path` (`.png` or `.svg`).
/// The file appears atomically: it is drawn under a temporary name and renamed.
pub fn plot(path: &Path, title: &str, panels: &[Panel]) -> Result<(), PlotError> {
    register_font();
    let ext = format_of(path)?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // An ordinary 0644 file (less the umask) like the CSV, not the temporary's 0600.
    let mut builder = tempfile::Builder::new();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let tmp = builder
        .prefix(".bgc-plot")
        .suffix(&format!(".{ext}"))
        .tempfile_in(dir)
        .map_err(crate::output::without_temp_path)?;
    let size = (1000, 300 * panels.len().max(1) as u32 + 60);
    let drawn = if ext == "png" {
        let root = BitMapBackend::new(tmp.path(), size).into_drawing_area();
        draw(&root, title, panels).and_then(|()| root.present().map_err(|e| e.to_string()))
    } else {
        let root = SVGBackend::new(tmp.path(), size).into_drawing_area();
        draw(&root, title, panels).and_then(|()| root.present().map_err(|e| e.to_string()))
    };
    drawn.map_err(PlotError::Draw)?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// `png` or `svg` from the extension of `path`, else the error a run should stop on
/// before it starts.
pub fn format_of(path: &Path) -> Result<&'static str, PlotError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "png" => Ok("png"),
        "svg" => Ok("svg"),
        _ => Err(PlotError::Format(path.display().to_string())),
    }
}

/// The data range of all curves, widened when flat so the axis is never empty.
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= f64::EPSILON * lo.abs().max(1.0) {
        let pad = lo.abs().max(1.0) * 0.05;
        return (lo - pad, hi + pad);
    }
    let pad = (hi - lo) * 0.05;
    (lo - pad, hi + pad)
}

/// Draw every curve of a panel on an already built chart of any coordinate kind.
macro_rules! draw_curves {
    ($chart:expr, $panel:expr) => {{
        let mut chart = $chart;
        chart
            .configure_mesh()
            .x_desc($panel.x_label.as_str())
            .y_desc($panel.y_label.as_str())
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, (name, points)) in $panel.curves.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let finite = points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite());
            chart
                .draw_series(LineSeries::new(finite, color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }};
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len().max(1), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let points = || panel.curves.iter().flat_map(|(_, p)| p.iter().copied());
        let (x0, x1) = bounds(points().map(|(x, _)| x));
        let (y0, y1) = bounds(points().map(|(_, y)| y));
        let mut builder = ChartBuilder::on(area);
        builder
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70);
        if panel.log_x {
            let (lo, hi) = bounds(points().map(|(x, _)| x).filter(|&x| x > 0.0));
            let lo = if lo > 0.0 { lo } else { hi * 1e-3 };
            let chart = builder
                .build_cartesian_2d((lo..hi).log_scale(), y0..y1)
                .map_err(|e| e.to_string())?;
            draw_curves!(chart, panel);
        } else {
            let chart = builder
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| e.to_string())?;
            draw_curves!(chart, panel);
        }
    }
    Ok(())
}

/// Panels for a time-series table: one per column after `t`.
pub fn time_panels(columns: &[String], rows: &[Vec<f64>]) -> Vec<Panel> {
    (1..columns.len())
        .map(|j| Panel {
            x_label: "time [s]".to_string(),
            y_label: columns[j].clone(),
            curves: vec![(
                columns[j].clone(),
                rows.iter().map(|r| (r[0], r[j])).collect(),
            )],
            log_x: false,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn synthetic() -> (Vec<String>, Vec<Vec<f64>>) {
        let columns = vec!["t".to_string(), "x".to_string(), "v".to_string()];
        let rows = (0..200)
            .map(|i| {
                let t = f64::from(i) * 0.05;
                vec![t, (-0.2 * t).exp() * t.cos(), -(-0.2 * t).exp() * t.sin()]
            })
            .collect();
        (columns, rows)
    }

    #[test]
    fn png_and_svg_are_written() {
        let tmp = tempfile::tempdir().unwrap();
        let (columns, rows) = synthetic();
        let panels = time_panels(&columns, &rows);
        assert_eq!(panels.len(), 2);
        let png = tmp.path().join("plot.png");
        plot(&png, "Oscillator", &panels).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let svg = tmp.path().join("plot.svg");
        plot(&svg, "Oscillator", &panels).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg") && text.contains("Oscillator") && text.contains("time [s]"));
        // Only the two plots: the temporary files were renamed, not left behind.
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 2);
    }

    #[test]
    fn log_axis_and_unknown_format() {
        let tmp = tempfile::tempdir().unwrap();
        let bode = Panel {
            x_label: "w [rad/s]".into(),
            y_label: "magnitude".into(),
            curves: vec![(
                "H".into(),
                (1..50)
                    .map(|i| (f64::from(i), 1.0 / f64::from(i)))
                    .collect(),
            )],
            log_x: true,
        };
        plot(&tmp.path().join("bode.png"), "Bode", &[bode]).unwrap();
        assert!(matches!(
            plot(&tmp.path().join("x.gif"), "t", &[]),
            Err(PlotError::Format(_))
        ));
    }

    #[test]
    fn flat_data_gets_a_nonempty_axis() {
        let (lo, hi) = bounds([2.0, 2.0].into_iter());
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(bounds(std::iter::empty()), (0.0, 1.0));
    }
}
