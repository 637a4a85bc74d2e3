//! Ctrl-C during `continue` and `explore`: the first one asks the engine to stop
//! ([`continuation::interrupt::request`]) so that the run ends at its next accepted point
//! and what was computed is written; a second one quits at once.

use anyhow::Result;

/// Exit status of a run ended by Ctrl-C (128 + SIGINT, as a shell reports it).
pub const INTERRUPTED_EXIT: i32 = 130;

/// Installs the Ctrl-C handler for a run that honours interrupts.
pub fn install() -> Result<()> {
    continuation::interrupt::clear();
    ctrlc::set_handler(|| {
        if continuation::interrupt::requested() {
            eprintln!("interrupted again: quitting without writing");
            std::process::exit(INTERRUPTED_EXIT);
        }
        continuation::interrupt::request();
        eprintln!(
            "interrupted: stopping at the next point and writing what was computed \
             (Ctrl-C again quits at once)"
        );
    })?;
    Ok(())
}

/// Whether the run was interrupted by Ctrl-C.
pub fn requested() -> bool {
    continuation::interrupt::requested()
}
