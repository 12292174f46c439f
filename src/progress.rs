//! Progress of many runs: a bar on a terminal, a plain line per finished run otherwise
//! (so CI logs stay readable).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};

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
