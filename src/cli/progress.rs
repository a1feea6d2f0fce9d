//! A one-line progress bar on stderr, drawn only when stderr is a terminal.

use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// Redraws at most every 100 ms; silent when stderr is not a terminal.
#[derive(Debug)]
pub(crate) struct Progress {
    label: String,
    total: f64,
    enabled: bool,
    last: Option<Instant>,
    /// Counting runs (with the time left) since this instant, instead of days.
    runs_since: Option<Instant>,
}

impl Progress {
    /// A bar for `label` going to `total` (days).
    pub fn new(label: &str, total: f64) -> Self {
        Self {
            label: super::escape(label),
            total,
            enabled: std::io::stderr().is_terminal(),
            last: None,
            runs_since: None,
        }
    }

    /// A bar for `label` counting `total` runs, with the time left from the pace so far.
    pub fn runs(label: &str, total: usize) -> Self {
        Self {
            runs_since: Some(Instant::now()),
            ..Self::new(label, total as f64)
        }
    }

    /// Shows progress at `done` days.
    pub fn update(&mut self, done: f64) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        if self
            .last
            .is_some_and(|t| now.duration_since(t) < Duration::from_millis(100))
        {
            return;
        }
        self.last = Some(now);
        let frac = (done / self.total).clamp(0.0, 1.0);
        let width = 30;
        let filled = (frac * width as f64).round() as usize;
        let count = match self.runs_since {
            None => format!("{done:.1}/{:.1} days", self.total),
            Some(since) => {
                let elapsed = now.duration_since(since).as_secs_f64();
                let left = if done > 0.0 {
                    format!(", {:.0} s left", elapsed / done * (self.total - done))
                } else {
                    String::new()
                };
                format!("{done:.0}/{:.0} runs{left}", self.total)
            }
        };
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\r{} [{}{}] {count}\x1b[K",
            self.label,
            "#".repeat(filled),
            ".".repeat(width - filled),
        );
        let _ = err.flush();
    }

    /// Clears the line.
    pub fn finish(&mut self) {
        if self.enabled && self.last.is_some() {
            let mut err = std::io::stderr().lock();
            let _ = write!(err, "\r\x1b[2K");
            let _ = err.flush();
        }
    }
}

/// The bar follows the simulated time of every step and clears its line at the end.
impl crate::sim::Observer for Progress {
    fn observe(&mut self, s: &crate::sim::Snapshot) -> std::io::Result<()> {
        self.update(s.t_days);
        Ok(())
    }

    fn finish(&mut self, _: &crate::sim::RunEnd) -> std::io::Result<()> {
        Progress::finish(self);
        Ok(())
    }
}
