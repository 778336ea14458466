//! Stopping a batch between frames: the command line sets [`flag`] when a Ctrl-C, SIGTERM or
//! SIGHUP arrives (through the `signal-hook` crate), and the batch loops check it, so the image
//! being written is finished (writes are atomic) and the command exits with 128 + the signal.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// The exit code of a command stopped by Ctrl-C (128 + SIGINT), as shells report it.
pub const EXIT_CODE: u8 = 130;

fn flags() -> &'static (Arc<AtomicBool>, Arc<AtomicUsize>) {
    static FLAGS: OnceLock<(Arc<AtomicBool>, Arc<AtomicUsize>)> = OnceLock::new();
    FLAGS.get_or_init(|| {
        (
            Arc::new(AtomicBool::new(false)),
            Arc::new(AtomicUsize::new(0)),
        )
    })
}

/// Set when a stop was asked for (for a signal handler to set).
pub fn flag() -> Arc<AtomicBool> {
    flags().0.clone()
}

/// The number of the signal that asked (for a signal handler to set); 0 before any.
pub fn signal() -> Arc<AtomicUsize> {
    flags().1.clone()
}

/// Whether a stop was asked for.
pub fn requested() -> bool {
    flags().0.load(Ordering::SeqCst)
}

/// The exit code for the stop: 128 + the signal's number (130 for Ctrl-C).
pub fn exit_code() -> u8 {
    match flags().1.load(Ordering::SeqCst) {
        0 => EXIT_CODE,
        n => (128 + n.min(127)) as u8,
    }
}
