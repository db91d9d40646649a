//! Ctrl-C for the long verbs (`train`, `distill`): the first finishes the current step and
//! writes a checkpoint, a second quits at once.

use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
/// What the first stop signal prints instead of the default line (a rank of an MPI job).
static NOTE: Mutex<Option<String>> = Mutex::new(None);

/// The line the first Ctrl-C or SIGTERM prints from now on.
pub fn set_stop_note(note: String) {
    *NOTE.lock().unwrap_or_else(|e| e.into_inner()) = Some(note);
}

/// The flag a long run polls; installs the Ctrl-C handler on first use. Installing fails only
/// if a handler exists already (a second run in one process): the first is kept.
pub fn stop_flag() -> &'static AtomicBool {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(130);
        }
        match NOTE.lock().unwrap_or_else(|e| e.into_inner()).as_deref() {
            Some(note) => eprintln!("\n{note}"),
            None => eprintln!("\nstopping: writing a checkpoint (Ctrl-C again to quit at once)"),
        }
    });
    &STOP
}
