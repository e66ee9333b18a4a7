//! What an FMU logs: the records, the bounded sink each instance keeps,
//! and the callbacks handed to an FMU (the logger, which reads a `"%s"`
//! call's one argument, and C allocation).

use std::ffi::{c_char, c_void, CStr};
use std::path::Path;
use std::sync::Mutex;

use fmi2::types::*;

/// One line the FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// Status passed with the message.
    pub status: fmi2Status,
    /// Category.
    pub category: String,
    /// The message (the `%s` argument, or the format itself if the FMU did
    /// not use `"%s"`).
    pub message: String,
}

/// How many of an instance's most recent log lines are kept: enough to
/// explain a failure, bounded so that a chatty FMU cannot grow memory over
/// a long run.
pub const LOG_LINES_KEPT: usize = 64;

// Raw access to the C interface, for the ABI tests that call the
// functions directly; hidden from the documentation and outside the
// supported API (no semver promise).
#[doc(hidden)]
/// Where an instance's log lines go: the last [`LOG_LINES_KEPT`] lines.
#[derive(Default)]
pub struct LogSink {
    lines: Mutex<std::collections::VecDeque<LogRecord>>,
    /// The extraction folder (with its trailing separator) and what the
    /// user knows it by (`ADC.fmu:`): an FMU names its resources by the
    /// path it was given, which means nothing once the folder is deleted.
    rename: Option<(String, String)>,
}

impl LogSink {
    /// A sink that writes `dir/...` in messages as `file:...`.
    pub(super) fn renaming(dir: &Path, file: &str) -> Self {
        LogSink {
            lines: Mutex::default(),
            rename: Some((format!("{}/", dir.display()), format!("{file}:"))),
        }
    }

    /// Takes every line logged so far.
    pub fn take(&self) -> Vec<LogRecord> {
        self.lines
            .lock()
            .map(|mut v| std::mem::take(&mut *v).into())
            .unwrap_or_default()
    }

    /// Records a line (FMI 3.0's log callback, and what the importer
    /// itself reports).
    pub(super) fn record(&self, r: LogRecord) {
        self.push(r)
    }

    fn push(&self, mut r: LogRecord) {
        if let Some((dir, file)) = &self.rename {
            if r.message.contains(dir.as_str()) {
                r.message = r.message.replace(dir.as_str(), file);
            }
        }
        if let Ok(mut v) = self.lines.lock() {
            if v.len() == LOG_LINES_KEPT {
                v.pop_front();
            }
            v.push_back(r);
        }
    }
}

/// The logger we hand to FMUs. FMI declares it variadic; Rust cannot
/// define a variadic function, so it is defined with the one argument that
/// a `"%s"` format carries. On the platforms we load binaries for (x86-64
/// and AArch64 Linux), variadic and fixed arguments are passed in the same
/// registers, so this receives the message exactly; a message logged with
/// another format is recorded as its format string, unexpanded.
extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    arg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: `env` is the LogSink we passed as componentEnvironment, alive
    // as long as the instance; strings are NUL-terminated per FMI 2.0, and
    // `arg` is read only when the format says it is a string.
    unsafe {
        let sink = &*(env as *const LogSink);
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        let fmt = text(message);
        let message = printf_message(&fmt, || text(arg));
        sink.push(LogRecord {
            status,
            category: text(category),
            message,
        });
    }
}

/// The text of a log call: the argument of `"%s"`; a format without
/// conversions, with `%%` as `%`; any other format as written, marked (the
/// arguments of a variadic call cannot be read portably from Rust: on our
/// platforms a double travels in another register than a pointer).
fn printf_message(fmt: &str, first_string: impl FnOnce() -> String) -> String {
    if fmt == "%s" {
        return first_string();
    }
    let unescaped = fmt.replace("%%", "");
    if unescaped.contains('%') {
        format!("{fmt} [printf arguments not expanded]")
    } else {
        fmt.replace("%%", "%")
    }
}

pub(super) fn logger_entry() -> unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
) {
    let f: extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        *const c_char,
    ) = logger;
    // SAFETY: see `logger`: on our platforms a call through the variadic
    // type passes the first variadic argument where `logger` reads `arg`.
    unsafe { std::mem::transmute(f) }
}

// Raw access to the C interface, for the ABI tests that call the
// functions directly; hidden from the documentation and outside the
// supported API (no semver promise).
#[doc(hidden)]
/// The callbacks this importer hands to an FMU, logging into `sink`: for
/// drivers that call an FMU's functions themselves (the fuzz harness
/// drives the C ABI of our FMUs in-process with them). `sink` must outlive
/// every instance made with them.
pub fn callbacks_for(sink: &LogSink) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger_entry()),
        allocateMemory: Some(calloc_entry),
        freeMemory: Some(free_entry),
        stepFinished: None,
        componentEnvironment: sink as *const LogSink as *mut c_void,
    }
}

pub(super) unsafe extern "C" fn calloc_entry(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain C allocation as FMI's allocateMemory asks.
    unsafe { libc_calloc(n, size) }
}

pub(super) unsafe extern "C" fn free_entry(p: *mut c_void) {
    // SAFETY: frees what calloc_entry allocated.
    unsafe { libc_free(p) }
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}
