//! Stopping a run on a signal: SIGINT (Ctrl-C), SIGTERM (what `timeout`,
//! schedulers and CI runners send) and SIGHUP (a closed terminal) end a
//! `dfc simulate` or `dfc sweep` the way a user expects of Ctrl-C: the run
//! stops at its next communication point, the rows so far are flushed,
//! every instance is terminated and freed, every unpacked FMU folder is
//! removed (their owners are dropped on the way out), and the exit status
//! is 128 plus the signal's number, as a shell reports a process a signal
//! ended. A second signal while the first is handled ends the process at
//! once, for a user whose run does not come back.
//!
//! The handlers only store the signal's number (what is safe in a signal
//! handler); the runs watch it through [`master::cosim::StopRequest`].
//! Commands other than `simulate` and `sweep` keep the default actions.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use master::cosim::StopRequest;

/// The signals that stop a run on this platform.
#[cfg(unix)]
pub const SIGNALS: [(i32, &str); 3] = [
    (signal_hook::consts::SIGINT, "SIGINT"),
    (signal_hook::consts::SIGTERM, "SIGTERM"),
    (signal_hook::consts::SIGHUP, "SIGHUP"),
];
/// The signals that stop a run on this platform.
#[cfg(not(unix))]
pub const SIGNALS: [(i32, &str); 2] = [
    (signal_hook::consts::SIGINT, "SIGINT"),
    (signal_hook::consts::SIGTERM, "SIGTERM"),
];

/// Installs the handlers; the returned request turns non-zero (the
/// signal's number) when one arrives.
pub fn on_signals() -> std::io::Result<StopRequest> {
    let request = StopRequest::new();
    let seen = Arc::new(AtomicBool::new(false));
    for (signal, _) in SIGNALS {
        // Registered first, so it runs before `seen` is set: a second
        // signal finds it set and ends the process (status 128 + signal).
        signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, seen.clone())?;
        signal_hook::flag::register(signal, seen.clone())?;
        signal_hook::flag::register_usize(signal, request.0.clone(), signal as usize)?;
    }
    Ok(request)
}

/// The name of a signal number (`SIGTERM`), or its number.
pub fn name(signal: usize) -> String {
    SIGNALS
        .iter()
        .find(|(s, _)| *s as usize == signal)
        .map_or_else(|| format!("signal {signal}"), |(_, n)| n.to_string())
}

/// The exit status that says a signal stopped the process.
pub fn exit_status(signal: usize) -> u8 {
    u8::try_from(128 + signal).unwrap_or(u8::MAX)
}
