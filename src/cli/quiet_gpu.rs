//! A quiet start for the commands that render. Mesa's Vulkan device-select
//! layer (an implicit layer of `mesa-vulkan-drivers`) looks for a Wayland
//! display while the adapters are listed, and libwayland then prints
//! "error: XDG_RUNTIME_DIR is invalid or not set in the environment" on
//! every headless render, which a user reads as a failure. The layer's own
//! off switch is `NODEVICE_SELECT=1` in the environment, but setting a
//! variable in the running process needs `unsafe` (`set_var`), which this
//! crate forbids. So a command that renders, started with neither
//! `XDG_RUNTIME_DIR` nor `NODEVICE_SELECT` set, runs itself again as a
//! child with `NODEVICE_SELECT=1`, the same arguments and the same standard
//! streams, and exits with the child's code. The child runs in a process
//! group of its own, so a terminal's Ctrl-C reaches only this parent, which
//! forwards each SIGINT and SIGTERM to the child once: the child stops as
//! the command does (exit 130 or 143, nothing half-written). The child
//! asks the kernel to kill it when this parent dies (`PR_SET_PDEATHSIG`),
//! so a parent killed outright (SIGKILL) takes the child with it, as the
//! one process it stands for would have been.

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use signal_hook::consts::{SIGINT, SIGTERM};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::Command;
use std::time::Duration;

/// Set in the child, so it never re-runs itself again.
const CHILD_MARK: &str = "GREYHOUND_SIM_QUIET_CHILD";

/// In the child: dies with its parent. Called first thing.
pub(crate) fn die_with_parent() {
    if std::env::var_os(CHILD_MARK).is_none() {
        return;
    }
    let parent = nix::unistd::getppid();
    let _ = nix::sys::prctl::set_pdeathsig(Signal::SIGKILL);
    // The parent may have died before the request took effect.
    if nix::unistd::getppid() != parent {
        std::process::exit(137);
    }
}

/// Runs this command again with the device-select layer off, where its
/// message would otherwise be printed; `None` where it would not (or the
/// child cannot be started: the command then runs here, message and all).
pub(crate) fn rerun() -> Option<i32> {
    let set = |name: &str| std::env::var_os(name).is_some();
    if set("XDG_RUNTIME_DIR") || set("NODEVICE_SELECT") || set(CHILD_MARK) {
        return None;
    }
    let exe = std::env::current_exe().ok()?;
    // Caught before the child starts, so no stop is lost.
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).ok()?;
    let mut child = Command::new(exe)
        .args(std::env::args_os().skip(1))
        .env("NODEVICE_SELECT", "1")
        .env(CHILD_MARK, "1")
        .process_group(0)
        .spawn()
        .ok()?;
    let pid = Pid::from_raw(i32::try_from(child.id()).ok()?);
    loop {
        for signal in signals.pending() {
            if let Ok(signal) = Signal::try_from(signal) {
                let _ = kill(pid, signal);
            }
        }
        match child.try_wait() {
            Ok(Some(status)) => return Some(status.code().unwrap_or_else(|| 128 + status.signal().unwrap_or(0))),
            Ok(None) => std::thread::sleep(Duration::from_millis(10)),
            Err(_) => return Some(1),
        }
    }
}
