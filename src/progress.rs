//! Progress of many runs: a bar on a terminal, a plain line per finished run otherwise
//! (so CI logs stay readable).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

pub struct Progress {
    bar: Option<ProgressBar>,
    done: AtomicUsize,
    total: usize,
}

impl Progress {
    pub fn new(total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total as u64);
            if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, {msg}") {
                b.set_style(style);
            }
            b
        });
        Progress { bar, done: AtomicUsize::new(0), total }
    }

    /// One more run finished: `id` with its outcome in a word.
    pub fn done(&self, id: &str, outcome: &str) {
        let n = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        match &self.bar {
            Some(b) => {
                b.set_message(format!("{id} {outcome}"));
                b.inc(1);
            }
            None => eprintln!("[{n}/{}] {id} {outcome}", self.total),
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// The progress of one long computation on a terminal: nothing for its first second, then
/// one line, replaced by each report that follows; nothing at all without a terminal.
pub struct Live {
    start: Instant,
    bar: Mutex<Option<ProgressBar>>,
    terminal: bool,
}

/// How long a computation runs before its progress is shown.
const QUIET: Duration = Duration::from_secs(1);

impl Live {
    pub fn new() -> Live {
        Live { start: Instant::now(), bar: Mutex::new(None), terminal: std::io::stderr().is_terminal() }
    }

    /// The latest report.
    pub fn line(&self, text: &str) {
        if !self.terminal || self.start.elapsed() < QUIET {
            return;
        }
        let mut bar = self.bar.lock().unwrap_or_else(|e| e.into_inner());
        let bar = bar.get_or_insert_with(|| {
            let b = ProgressBar::new_spinner();
            if let Ok(style) = ProgressStyle::with_template("{spinner} {elapsed} {msg}") {
                b.set_style(style);
            }
            b.enable_steady_tick(Duration::from_millis(200));
            b
        });
        bar.set_message(text.to_string());
    }

    /// Clears the line, if one was shown.
    pub fn finish(&self) {
        if let Some(b) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            b.finish_and_clear();
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        self.finish();
    }
}
