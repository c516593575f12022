//! Ctrl-C during a headless session (a race served live runs for minutes): the first stops
//! the session where it is, so its results so far are printed and its recording is closed
//! there and kept, instead of a temporary file left behind; a second ends the program at once.
// Signal dispositions, the user id and the environment at start-up are libc calls (or
// unsafe std ones) with no safe wrapper; each block says why it is sound.
#![allow(unsafe_code)]

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// A session ended by Ctrl-C (exit code 130, as a shell reports a program it interrupted).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Interrupted(pub String);

#[cfg(unix)]
extern "C" fn on_interrupt(_: libc::c_int) {
    REQUESTED.store(true, Ordering::SeqCst);
    // SAFETY: signal() is async-signal-safe; the default action makes a second Ctrl-C end
    // the program.
    unsafe {
        libc::signal(libc::SIGINT, libc::SIG_DFL);
    }
}

/// From now on, Ctrl-C asks the session to stop (see [`requested`]) rather than killing it.
pub fn catch() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic and resets the disposition, both
    // async-signal-safe.
    unsafe {
        libc::signal(
            libc::SIGINT,
            on_interrupt as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
    }
}

/// Whether Ctrl-C was pressed since [`catch`].
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
