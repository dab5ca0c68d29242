//! Stopping a long command cleanly on SIGINT (Ctrl-C) and SIGTERM (what
//! Slurm and Kubernetes send): the signal sets one flag that the command
//! checks between races, the command keeps what finished and writes its
//! summary marked incomplete, and the process then exits 130 (SIGINT) or
//! 143 (SIGTERM), 128 + the signal, as a shell reports a process killed by
//! it, so schedulers and scripts see the stop. A second signal while
//! stopping ends the process at once, with the same code. Registered with
//! `signal-hook` (no unsafe code here).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Set by the first SIGINT or SIGTERM.
static STOP: AtomicBool = AtomicBool::new(false);
/// The signal that set [`STOP`] (0: none yet).
static SIGNAL: AtomicUsize = AtomicUsize::new(0);

/// Catches SIGINT and SIGTERM from now on; returns the flag they set.
pub(crate) fn install() -> &'static AtomicBool {
    #[cfg(unix)]
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        use signal_hook::flag;
        // Order matters: the shutdown is armed only once STOP is set, so it
        // is registered before the action that sets it.
        let registered = flag::register_conditional_shutdown(signal, 128 + signal, &STOP)
            .and_then(|_| flag::register_usize(signal, &SIGNAL, signal as usize))
            .and_then(|_| flag::register(signal, &STOP));
        if let Err(e) = registered {
            eprintln!("warning: cannot catch signal {signal} ({e}): a stop will lose the races in flight");
        }
    }
    &STOP
}

/// The exit code of a process stopped by a caught signal: 128 + its
/// number (130 for SIGINT, 143 for SIGTERM); `None` when none came.
pub(crate) fn exit_code() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(128 + s as i32),
    }
}
