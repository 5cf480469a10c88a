//! The simulation progress bar and the Ctrl-C flag.
//!
//! The bar appears only when stderr is a terminal and the run has already taken a
//! second, so quick runs and piped output stay clean.

use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Bar resolution: simulated time is shown in thousandths of the run.
const TICKS: u64 = 1000;

#[derive(Debug)]
pub struct Progress {
    t0: f64,
    t_end: f64,
    started: Instant,
    enabled: bool,
    bar: Option<ProgressBar>,
}

impl Progress {
    pub fn new(t0: f64, t_end: f64) -> Progress {
        Progress {
            t0,
            t_end,
            started: Instant::now(),
            enabled: std::io::stderr().is_terminal(),
            bar: None,
        }
    }

    /// The solver reached simulated time `t`.
    pub fn update(&mut self, t: f64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() {
            if self.started.elapsed() < Duration::from_secs(1) {
                return;
            }
            let bar = ProgressBar::new(TICKS);
            let style = ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {msg}")
                .expect("the template is a valid indicatif template")
                .progress_chars("=> ");
            bar.set_style(style);
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            let fraction = ((t - self.t0) / (self.t_end - self.t0)).clamp(0.0, 1.0);
            bar.set_position((fraction * TICKS as f64) as u64);
            bar.set_message(format!("t = {t:.4}"));
        }
    }

    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

/// A flag that Ctrl-C sets, for `Options::cancel`. If no handler can be installed
/// (one already exists), the run simply cannot be interrupted cleanly.
pub fn cancel_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler_flag = Arc::clone(&flag);
    // Failure only means Ctrl-C keeps its default (immediate exit) behaviour.
    let _ = ctrlc::set_handler(move || handler_flag.store(true, Ordering::SeqCst));
    flag
}
