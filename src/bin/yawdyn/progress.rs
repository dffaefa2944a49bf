//! The sweep's progress on stderr: on a terminal a bar (one tick per point, with rate and
//! ETA); otherwise (CI, batch jobs, redirected output) a plain line every few seconds:
//! `progress: 1200/10000 points (12.0 %), 5.0 s, ETA 36.7 s` (`cells` for a map, `initial
//! states` for basins, `members` for an ensemble). Nothing with `--quiet`.
//! `YAWDYN_PROGRESS_SECS` sets the interval of the plain lines (default 5 s).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The default interval of the plain progress lines.
const LINE_INTERVAL: Duration = Duration::from_secs(5);

/// A sweep's progress (see the module docs).
pub struct Progress {
    bar: ProgressBar,
    lines: Option<Lines>,
}

struct Lines {
    total: u64,
    unit: &'static str,
    pos: AtomicU64,
    /// Points that were done before this run started (a resumed run).
    first: u64,
    start: Instant,
    last: Mutex<Instant>,
    every: Duration,
}

impl Progress {
    /// Progress over `total` items (`unit`: "points", "cells", ...) of which `done` are done
    /// already.
    pub fn new(total: u64, done: u64, quiet: bool, unit: &'static str) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let lines = (!quiet && !terminal).then(|| {
            let every = std::env::var("YAWDYN_PROGRESS_SECS")
                .ok()
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|s| s.is_finite() && *s >= 0.0)
                .map_or(LINE_INTERVAL, Duration::from_secs_f64);
            let now = Instant::now();
            Lines {
                total,
                unit,
                pos: AtomicU64::new(done),
                first: done,
                start: now,
                last: Mutex::new(now),
                every,
            }
        });
        let bar = progress_bar(total, quiet, unit);
        bar.set_position(done);
        Self { bar, lines }
    }

    /// One more point done.
    pub fn inc(&self) {
        self.bar.inc(1);
        let Some(l) = &self.lines else { return };
        let pos = l.pos.fetch_add(1, Ordering::Relaxed) + 1;
        let mut last = l.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.elapsed() < l.every || pos >= l.total {
            return;
        }
        *last = Instant::now();
        let t = l.start.elapsed().as_secs_f64();
        let rate = (pos - l.first) as f64 / t.max(1e-9);
        let eta = (l.total - pos) as f64 / rate.max(1e-9);
        eprintln!(
            "progress: {pos}/{} {} ({:.1} %), {t:.1} s, ETA {eta:.1} s",
            l.total,
            l.unit,
            100.0 * pos as f64 / l.total.max(1) as f64
        );
    }

    /// Clears the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A progress bar over `total` items (`unit`). Hidden (every call a no-op) when `quiet` is set or
/// stderr is not a terminal (CI, pipes, redirected output).
pub fn progress_bar(total: u64, quiet: bool, unit: &str) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(&format!(
        "{{spinner}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {unit} ({{per_sec}}, ETA {{eta}}) {{msg}}"
    ))
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    pb.set_style(style);
    pb
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quiet_bar_is_hidden() {
        let pb = progress_bar(10, true, "points");
        assert!(pb.is_hidden());
        pb.inc(1);
        pb.finish_and_clear();
        let p = Progress::new(10, 3, true, "cells");
        assert!(p.lines.is_none());
        p.inc();
        p.finish();
    }
}
