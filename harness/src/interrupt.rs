//! SIGINT and SIGTERM for the `harness` binary: the first one sets the run's cancel flag, so
//! that the run stops between two steps, ends its CSV on a complete row, frees its instances
//! and removes its unpacked FMUs; the binary then exits 128 + the signal's number (130 for
//! SIGINT, 143 for SIGTERM). The handlers go back to the default action at once, so a second
//! signal ends the process without waiting for the step in progress.

use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Arc, OnceLock};

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
static SIGNAL: AtomicI32 = AtomicI32::new(0);

extern "C" fn handle(signal: libc::c_int) {
    // Only atomic operations and signal(2), which are async-signal-safe.
    let _ = SIGNAL.compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst);
    if let Some(flag) = FLAG.get() {
        flag.store(true, Ordering::SeqCst);
    }
    for s in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: restoring the default disposition is async-signal-safe.
        unsafe {
            libc::signal(s, libc::SIG_DFL);
        }
    }
}

/// Installs the handlers; `flag` is set by the first signal.
pub fn install(flag: Arc<AtomicBool>) -> std::io::Result<()> {
    if FLAG.set(flag).is_err() {
        return Err(std::io::Error::other(
            "the signal handlers are already installed",
        ));
    }
    for signal in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: a zeroed sigaction is a valid value (empty mask, no flags), filled in
        // below; `handle` has the signature of a plain handler and does only
        // async-signal-safe work.
        let rc = unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = handle as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut())
        };
        if rc != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    Ok(())
}

/// The first signal received, if any: its number and name.
pub fn received() -> Option<(i32, &'static str)> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s if s == libc::SIGINT => Some((s, "SIGINT")),
        s if s == libc::SIGTERM => Some((s, "SIGTERM")),
        s => Some((s, "a signal")),
    }
}
