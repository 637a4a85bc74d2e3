//! Progress bars for long work, on standard error: the stage, a bar with the fraction done,
//! the count, the rate and the elapsed time (indicatif). Drawn only when standard error is a
//! terminal; otherwise nothing is printed, so logs and pipes stay clean.
//!
//! Library code reports progress through plain callbacks (`stage, done, total`); a
//! [`Progress`] is what the commands pass them.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A progress bar on standard error, hidden when standard error is not a terminal.
pub struct Progress {
    bar: ProgressBar,
    /// The stage shown; a new stage restarts the count and the rate.
    stage: Mutex<String>,
}

impl Progress {
    /// A bar that draws on a terminal and stays silent otherwise.
    pub fn new() -> Self {
        let target = if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = ProgressBar::with_draw_target(None, target).with_style(bar_style());
        if !bar.is_hidden() {
            bar.enable_steady_tick(Duration::from_millis(200));
        }
        Progress {
            bar,
            stage: Mutex::new(String::new()),
        }
    }

    /// `done` of `total` items of `stage` are finished.
    pub fn update(&self, stage: &str, done: usize, total: usize) {
        let mut current = self.stage.lock().unwrap_or_else(|e| e.into_inner());
        if *current != stage {
            stage.clone_into(&mut current);
            self.bar.reset();
            self.bar.set_style(bar_style());
            self.bar.set_message(stage.to_owned());
        }
        self.bar.set_length(total as u64);
        // Parallel workers may report out of order: the count never goes back.
        if done as u64 > self.bar.position() {
            self.bar.set_position(done as u64);
        }
    }

    /// A stage whose size is unknown: a spinner with the elapsed time until the next update
    /// or [`Progress::finish`].
    pub fn working(&self, stage: &str) {
        let mut current = self.stage.lock().unwrap_or_else(|e| e.into_inner());
        stage.clone_into(&mut current);
        self.bar.reset();
        self.bar.set_style(spinner_style());
        self.bar.set_message(stage.to_owned());
    }

    /// Removes the bar from the terminal.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Runs `run` (continuation runs of the engine) with a spinner showing `stage`, the points
/// accepted so far ([`continuation::progress`]), their rate and the elapsed time; the
/// size of a continuation is not known before it ends, so there is no fraction.
pub fn counting_points<T>(stage: &str, run: impl FnOnce() -> T) -> T {
    let progress = Progress::new();
    if progress.bar.is_hidden() {
        return run();
    }
    progress.bar.set_style(points_style());
    progress.bar.set_message(stage.to_owned());
    let start = continuation::progress::points_accepted();
    let done = std::sync::atomic::AtomicBool::new(false);
    std::thread::scope(|scope| {
        scope.spawn(|| {
            while !done.load(std::sync::atomic::Ordering::Relaxed) {
                let points = continuation::progress::points_accepted() - start;
                progress.bar.set_position(points as u64);
                std::thread::sleep(Duration::from_millis(100));
            }
        });
        let result = run();
        done.store(true, std::sync::atomic::Ordering::Relaxed);
        result
    })
}

/// Spinner, stage, points, rate and elapsed time.
fn points_style() -> ProgressStyle {
    ProgressStyle::with_template("{spinner} {msg}: {pos} points ({per_sec}, {elapsed})")
        .unwrap_or_else(|_| ProgressStyle::default_spinner())
}

/// Stage, bar, count, rate and elapsed time.
fn bar_style() -> ProgressStyle {
    ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({per_sec}, {elapsed})")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}

/// Spinner, stage and elapsed time.
fn spinner_style() -> ProgressStyle {
    ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
        .unwrap_or_else(|_| ProgressStyle::default_spinner())
}

impl Default for Progress {
    fn default() -> Self {
        Progress::new()
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hidden_bar_counts_stages_and_never_goes_back() {
        let p = Progress {
            bar: ProgressBar::hidden(),
            stage: Mutex::new(String::new()),
        };
        assert!(p.bar.is_hidden());
        p.update("sweep", 3, 10);
        p.update("sweep", 2, 10);
        assert_eq!(p.bar.position(), 3);
        assert_eq!(p.bar.length(), Some(10));
        p.update("Monte Carlo", 1, 4);
        assert_eq!((p.bar.position(), p.bar.length()), (1, Some(4)));
        assert_eq!(p.bar.message(), "Monte Carlo");
        p.working("explore");
        assert_eq!(p.bar.position(), 0);
        p.finish();
    }
}
