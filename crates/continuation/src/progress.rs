//! A count of the points accepted by every run in this process, for progress displays.
//!
//! The tracer adds one per accepted point of any curve kind; a display (the CLI's progress
//! bar) reads [`points_accepted`] before a run and while it goes, from another thread. The
//! count is process-wide, like [`interrupt`](crate::interrupt): runs going at the same
//! time (a family's members) add to the same count.

use std::sync::atomic::{AtomicUsize, Ordering};

static ACCEPTED: AtomicUsize = AtomicUsize::new(0);

/// Points accepted by every run since the process started.
pub fn points_accepted() -> usize {
    ACCEPTED.load(Ordering::Relaxed)
}

/// Counts one accepted point.
pub(crate) fn accept() {
    ACCEPTED.fetch_add(1, Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_count_only_grows() {
        let before = points_accepted();
        accept();
        accept();
        assert!(points_accepted() >= before + 2);
    }
}
