//! SIGINT/SIGTERM/SIGHUP as a flag the loops poll: a process stops between two frames,
//! flushes its records and leaves the bus cleanly, and says which signal stopped it. A
//! recorder whose writer died (a full disk, a panic) raises the same flag in a process that
//! armed it, so the flight ends within a frame and the sink's `finish` reports the cause;
//! [`stop_cause`] tells the two apart.

use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU8, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);
/// Set by [`install_stop_handler`]: a process's recorder failure stops its loop. Off in
/// test binaries that run loops in threads without it (their sinks still report the failure).
static RECORDER_FAILURE_STOPS: AtomicBool = AtomicBool::new(false);
/// Why [`STOP`] was raised first: one of the `CAUSE_*` values.
static CAUSE: AtomicU8 = AtomicU8::new(CAUSE_NONE);
/// The first stop signal that arrived (0: none).
static SIGNAL: AtomicI32 = AtomicI32::new(0);

const CAUSE_NONE: u8 = 0;
const CAUSE_SIGNAL: u8 = 1;
const CAUSE_RECORDER: u8 = 2;

/// Why a stop was requested.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopCause {
    /// SIGINT, SIGTERM or SIGHUP (Ctrl-C, the launcher, the launcher's death:
    /// `die_with_parent`); [`stop_signal`] says which.
    Signal,
    /// A record writer died or stalled: the sink's `finish` names the file and the error.
    RecorderFailed,
}

extern "C" fn on_signal(sig: libc::c_int) {
    let _ = CAUSE.compare_exchange(
        CAUSE_NONE,
        CAUSE_SIGNAL,
        Ordering::Relaxed,
        Ordering::Relaxed,
    );
    // Only the first is kept: a second Ctrl-C after a SIGTERM does not rename the ending.
    let _ = SIGNAL.compare_exchange(0, sig, Ordering::Relaxed, Ordering::Relaxed);
    STOP.store(true, Ordering::Relaxed);
}

/// Routes SIGINT, SIGTERM and SIGHUP (a closed terminal) to [`stop_requested`], and arms a
/// recorder failure to stop it.
pub fn install_stop_handler() {
    RECORDER_FAILURE_STOPS.store(true, Ordering::Relaxed);
    let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
    // SAFETY: the handler only stores to atomics, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler);
        libc::signal(libc::SIGTERM, handler);
        libc::signal(libc::SIGHUP, handler);
    }
}

/// A recorder's writer died or stalled: stops the loops if [`install_stop_handler`] armed it.
pub(crate) fn recorder_failed() {
    if RECORDER_FAILURE_STOPS.load(Ordering::Relaxed) {
        let _ = CAUSE.compare_exchange(
            CAUSE_NONE,
            CAUSE_RECORDER,
            Ordering::Relaxed,
            Ordering::Relaxed,
        );
        STOP.store(true, Ordering::Relaxed);
    }
}

/// True once SIGINT, SIGTERM or SIGHUP arrived, or a recorder failed (armed processes).
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Why the stop was requested (the first cause), if it was.
pub fn stop_cause() -> Option<StopCause> {
    match CAUSE.load(Ordering::Relaxed) {
        CAUSE_SIGNAL => Some(StopCause::Signal),
        CAUSE_RECORDER => Some(StopCause::RecorderFailed),
        _ => None,
    }
}

/// The environment variable through which `zulu fly` gives its children its pid.
pub const LAUNCHER_PID_ENV: &str = "ZULU_LAUNCHER_PID";

/// The process dies with its launcher: SIGTERM (a clean stop: records flushed) when the
/// parent exits, however it exits (SIGKILL included). `launcher_pid`: the pid the launcher
/// gave ([`LAUNCHER_PID_ENV`]); without it, the parent at the time of the call. Returns
/// false if the parent is already gone (it died before the request took effect: the
/// caller ends at once). Call it first thing in `main`, after [`install_stop_handler`].
pub fn die_with_parent(launcher_pid: Option<i32>) -> bool {
    // SAFETY: getppid(2) and prctl(2) with PR_SET_PDEATHSIG take no pointers.
    let before = unsafe { libc::getppid() };
    let set = unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong) };
    // The race: a parent that died before the prctl sends no signal; we were reparented
    // (to init or a subreaper), which getppid shows.
    let after = unsafe { libc::getppid() };
    let expected = launcher_pid.unwrap_or(before);
    let _ = set; // fails only for an invalid signal number
    after == expected
}

/// The first stop signal that arrived, if any.
pub fn stop_signal() -> Option<libc::c_int> {
    match SIGNAL.load(Ordering::Relaxed) {
        0 => None,
        s => Some(s),
    }
}

/// "stopped by SIGTERM" (the signal that stopped this process), for its end reason.
pub fn stop_reason() -> String {
    match stop_signal() {
        Some(s) => format!("stopped by {}", signal_name(s)),
        None => "stopped by signal".into(),
    }
}

/// The name of signal `sig` (`SIGTERM`), or `signal N` for one without a name here.
pub fn signal_name(sig: libc::c_int) -> String {
    let name = match sig {
        libc::SIGHUP => "SIGHUP",
        libc::SIGINT => "SIGINT (Ctrl-C)",
        libc::SIGQUIT => "SIGQUIT",
        libc::SIGILL => "SIGILL",
        libc::SIGTRAP => "SIGTRAP",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGKILL => "SIGKILL",
        libc::SIGUSR1 => "SIGUSR1",
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGUSR2 => "SIGUSR2",
        libc::SIGPIPE => "SIGPIPE",
        libc::SIGALRM => "SIGALRM",
        libc::SIGTERM => "SIGTERM",
        libc::SIGXCPU => "SIGXCPU",
        libc::SIGXFSZ => "SIGXFSZ",
        _ => return format!("signal {sig}"),
    };
    name.into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signals_are_named() {
        assert_eq!(signal_name(libc::SIGTERM), "SIGTERM");
        assert_eq!(signal_name(libc::SIGINT), "SIGINT (Ctrl-C)");
        assert_eq!(signal_name(libc::SIGHUP), "SIGHUP");
        assert_eq!(signal_name(libc::SIGKILL), "SIGKILL");
        assert_eq!(signal_name(77), "signal 77");
    }
}
