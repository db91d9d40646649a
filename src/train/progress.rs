//! Progress output: a bar on a terminal, else a line every few iterations.

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

/// Iterations between two progress lines when stderr is not a terminal.
const LINE_EVERY: usize = 10;

pub struct Progress {
    enabled: bool,
    bar: Option<ProgressBar>,
    total: usize,
    start: usize,
    started: Instant,
}

impl Progress {
    /// Progress of a run from iteration `start` to `total`; silent unless `enabled`.
    pub fn new(enabled: bool, total: usize, start: usize) -> Self {
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let bar = ProgressBar::new(total as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] it {pos}/{len} eta {eta} | {msg}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            bar.set_position(start as u64);
            bar
        });
        Progress {
            enabled,
            bar,
            total,
            start,
            started: Instant::now(),
        }
    }

    /// Reports `message` after `iteration` iterations.
    pub fn report(&self, iteration: usize, message: String) {
        match &self.bar {
            Some(bar) => {
                bar.set_position(iteration as u64);
                bar.set_message(message);
            }
            None if self.enabled
                && (iteration.is_multiple_of(LINE_EVERY) || iteration == self.total) =>
            {
                let eta = self.started.elapsed().as_secs_f64() / (iteration - self.start) as f64
                    * (self.total - iteration) as f64;
                eprintln!(
                    "iteration {iteration}/{} | {message} | eta {eta:.0} s",
                    self.total
                );
            }
            None => {}
        }
    }

    /// Prints a line above the bar (or as is, without one).
    pub fn println(&self, line: &str) {
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }

    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
