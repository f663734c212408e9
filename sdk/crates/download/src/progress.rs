//! A one-line progress bar on stderr, drawn only on terminals.
//!
//! Hand-written (about 60 lines) rather than a progress crate: one bar, redrawn at most
//! ten times a second, is all a downloader needs. Logs and CI output (not a terminal) get
//! nothing, so they are not filled with carriage returns.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

use crate::spec::Progress;

/// Redraw interval.
const REDRAW: Duration = Duration::from_millis(100);
/// Bar width in characters.
const WIDTH: usize = 30;

/// The bar of one transfer.
pub(crate) struct ProgressBar {
    enabled: bool,
    label: String,
    total: Option<u64>,
    started: Instant,
    start_bytes: u64,
    last_draw: Option<Instant>,
}

impl ProgressBar {
    /// A bar for `label` (the file name); `total` bytes if known.
    pub(crate) fn new(policy: Progress, label: &str, total: Option<u64>, start_bytes: u64) -> Self {
        let enabled = policy == Progress::Auto && std::io::stderr().is_terminal();
        Self {
            enabled,
            label: label.to_string(),
            total,
            started: Instant::now(),
            start_bytes,
            last_draw: None,
        }
    }

    /// Shows `done` bytes (redrawn at most every 100 ms).
    pub(crate) fn update(&mut self, done: u64) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if self.last_draw.is_some_and(|t| now - t < REDRAW) {
            return;
        }
        self.last_draw = Some(now);
        let line = render(&self.label, done, self.total, self.rate(done, now));
        let mut err = std::io::stderr().lock();
        // A failed write to stderr is not worth failing a download for.
        let _ = write!(err, "\r{line}\x1b[K");
        let _ = err.flush();
    }

    /// Ends the line.
    pub(crate) fn finish(&mut self, done: u64) {
        if !self.enabled {
            return;
        }
        self.last_draw = None;
        self.update(done);
        let _ = writeln!(std::io::stderr());
    }

    fn rate(&self, done: u64, now: Instant) -> f64 {
        let secs = (now - self.started).as_secs_f64();
        if secs <= 0.0 {
            0.0
        } else {
            done.saturating_sub(self.start_bytes) as f64 / secs
        }
    }
}

/// `name [#####-----]  45%  12.3/27.0 MiB  3.4 MiB/s`.
pub(crate) fn render(label: &str, done: u64, total: Option<u64>, bytes_per_s: f64) -> String {
    let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
    let speed = bytes_per_s / (1024.0 * 1024.0);
    match total {
        Some(total) if total > 0 => {
            let frac = (done as f64 / total as f64).clamp(0.0, 1.0);
            let filled = (frac * WIDTH as f64).round() as usize;
            format!(
                "{label} [{}{}] {:>3.0}% {:.1}/{:.1} MiB {:.1} MiB/s",
                "#".repeat(filled),
                "-".repeat(WIDTH - filled),
                frac * 100.0,
                mib(done),
                mib(total),
                speed
            )
        }
        _ => format!("{label} {:.1} MiB {:.1} MiB/s", mib(done), speed),
    }
}

#[cfg(test)]
mod tests {
    use super::render;

    #[test]
    fn bar_shows_fraction_and_sizes() {
        let s = render("f.bin", 512 * 1024, Some(1024 * 1024), 1024.0 * 1024.0);
        assert_eq!(
            s,
            format!(
                "f.bin [{}{}]  50% 0.5/1.0 MiB 1.0 MiB/s",
                "#".repeat(15),
                "-".repeat(15)
            )
        );
        assert_eq!(render("g", 0, None, 0.0), "g 0.0 MiB 0.0 MiB/s");
    }
}
