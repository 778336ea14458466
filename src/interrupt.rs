//! Ctrl-C (SIGINT) for batches: the first one sets a flag that the batch loops check between
//! frames, so the frame being written is finished (writes are atomic: a temporary file renamed
//! when complete) and the command exits with 130; a second one ends the process at once.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// The exit code of a command stopped by Ctrl-C (128 + SIGINT), as shells report it.
pub const EXIT_CODE: u8 = 130;

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    // Only async-signal-safe work here: an atomic swap, and `_exit` on the second signal.
    if REQUESTED.swap(true, Ordering::SeqCst) {
        // SAFETY: `_exit` is async-signal-safe.
        unsafe { libc::_exit(i32::from(EXIT_CODE)) };
    }
}

/// Installs the SIGINT handler (once is enough; later calls do nothing new).
pub fn install() {
    #[cfg(unix)]
    // SAFETY: `on_sigint` only touches an atomic and calls `_exit`, both async-signal-safe; the
    // `sigaction` struct is fully initialised (zeroed, then the handler and flags set).
    unsafe {
        let mut action: libc::sigaction = std::mem::zeroed();
        action.sa_sigaction = on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t;
        action.sa_flags = libc::SA_RESTART;
        libc::sigemptyset(&mut action.sa_mask);
        libc::sigaction(libc::SIGINT, &action, std::ptr::null_mut());
    }
}

/// Whether Ctrl-C was pressed since the handler was installed.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
