//! Ctrl-C for the long verbs (`train`, `distill`): the first finishes the current step and
//! writes a checkpoint, a second quits at once.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

/// The flag a long run polls; installs the Ctrl-C handler on first use. Installing fails only
/// if a handler exists already (a second run in one process): the first is kept.
pub fn stop_flag() -> &'static AtomicBool {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        eprintln!("\nstopping: writing a checkpoint (Ctrl-C again to quit at once)");
    });
    &STOP
}
