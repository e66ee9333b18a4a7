//! The FMI 2.0 export layer: the C functions of FMI 2.0 as thin calls into
//! the version-neutral instance.
//!
//! Layering, outermost first:
//! 1. the export macro ([`crate::export_fmi2!`]) emits the 34 `extern "C"`
//!    symbols (44 with Model Exchange), each a one-line call into this
//!    module;
//! 2. the functions here take FMI 2.0's arguments apart: FMI 2.0's
//!    `fmi2Instantiate` with its `file:` URI and callback structure, its
//!    variadic logger, `fmi2SetupExperiment`, the status functions and
//!    the `fmi2Status` code;
//! 3. the neutral instance (`instance.rs`) checks pointers, catches panics (a panic
//!    becomes `fmi2Fatal` and a log line, never an unwind across the ABI)
//!    and runs the state machine and variable table both standards share;
//! 4. the [`Model`] holds the equations and never sees a raw pointer.

use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use ::fmi2::types::*;

use crate::instance::{
    self, c_str, category_names, with_instance, Instance, Logger, Standard, Status,
};
use crate::model::{InstantiateContext, Model};
use crate::parts::{LOG_CALLS, LOG_ERROR};

/// FMI 2.0's function types, which the export macro checks its exports
/// against.
pub use ::fmi2::functions;
/// FMI 2.0's C types, for the export macro.
pub use ::fmi2::types;

mod cosim;
mod export;
mod me;
mod state;
mod values;

pub use cosim::*;
pub use me::*;
pub use state::*;
pub use values::*;

/// The FMI 2.0 code of a status.
#[inline]
pub(crate) fn code(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status::fmi2OK,
        Status::Warning => fmi2Status::fmi2Warning,
        Status::Discard => fmi2Status::fmi2Discard,
        Status::Error => fmi2Status::fmi2Error,
        Status::Fatal => fmi2Status::fmi2Fatal,
    }
}

/// Runs `f` on the FMI 2.0 instance behind `c` (see
/// `instance::with_instance`) and returns its FMI 2.0 code.
///
/// # Safety
/// `c` is null or a component made by [`instantiate`] for this `M`.
#[inline]
pub(crate) unsafe fn with<M: Model>(
    c: fmi2Component,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    code(unsafe { with_instance::<M>(c, function, f) })
}

/// Sends one message through the master's logger, as `"%s"` with the
/// message as its argument so that `%` in a message is never interpreted.
pub(crate) fn emit(
    callbacks: &fmi2CallbackFunctions,
    name: &CStr,
    status: Status,
    category: &str,
    message: &str,
) {
    let Some(logger) = callbacks.logger else {
        return;
    };
    let clean = |s: &str| CString::new(s.replace('\0', " ")).unwrap_or_default();
    let (category, message) = (clean(category), clean(message));
    // SAFETY: the logger was supplied by the master for exactly this use;
    // every pointer passed is a valid NUL-terminated string that outlives
    // the call, and the format "%s" consumes exactly the one vararg given.
    unsafe {
        logger(
            callbacks.componentEnvironment,
            name.as_ptr(),
            code(status),
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        );
    }
}

/// Turns a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`)
/// into a path, decoding `%XX` escapes; on Windows `file:///C:/a/b` is
/// `C:/a/b` (see [`path_text_from_uri`]).
pub fn path_from_uri(uri: &str) -> Option<PathBuf> {
    path_text_from_uri(uri, cfg!(windows)).map(PathBuf::from)
}

/// The path text of a `file:` URI, with Windows rules or not (one function
/// for both, so that the Windows forms are tested on any host). Under
/// Windows rules the slash before a drive letter goes (`/C:/a` is `C:/a`),
/// and a drive in the host's place (`file://C:/a`, which some tools write)
/// is taken as the drive.
pub fn path_text_from_uri(uri: &str, windows: bool) -> Option<String> {
    let rest = uri.strip_prefix("file:")?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        let slash = r.find('/')?;
        let host = &r[..slash];
        let drive = windows && host.len() == 2 && host.ends_with(':');
        if drive {
            r
        } else if host.is_empty() || host == "localhost" {
            &r[slash..]
        } else {
            return None;
        }
    } else {
        rest
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out).ok()?;
    let b = text.as_bytes();
    if windows && b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        return Some(text[1..].to_string());
    }
    Some(text)
}

/// `fmi2Instantiate`.
///
/// # Safety
/// Pointer arguments are null or valid for the call, as FMI 2.0 requires.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    const F: &str = "fmi2Instantiate";
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    // SAFETY: non-null, and the master guarantees it points to a callback
    // structure; we copy it, as the standard allows the master to free it.
    let callbacks = unsafe { *functions };
    if callbacks.logger.is_none() {
        return std::ptr::null_mut();
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: each is null or a NUL-terminated string (FMI 2.0).
        let (name, guid, location) = unsafe {
            (
                c_str(instance_name),
                c_str(fmu_guid),
                c_str(resource_location),
            )
        };
        let c_name = |n: &str| CString::new(n.replace('\0', " ")).unwrap_or_default();
        let fail = |n: &str, msg: String| {
            emit(&callbacks, &c_name(n), Status::Error, LOG_ERROR, &msg);
        };
        let Some(name) = name else {
            fail("?", format!("{F}: instanceName is NULL"));
            return std::ptr::null_mut();
        };
        let model_exchange = match fmu_type {
            fmi2Type::fmi2CoSimulation => false,
            fmi2Type::fmi2ModelExchange => true,
            other => {
                fail(
                    name,
                    format!(
                        "{F}: fmuType {} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)",
                        other.0
                    ),
                );
                return std::ptr::null_mut();
            }
        };
        let Some(guid) = guid else {
            fail(name, format!("{F}: fmuGUID is NULL"));
            return std::ptr::null_mut();
        };
        let ctx = InstantiateContext {
            instance_name: name,
            resource_dir: location.and_then(path_from_uri),
        };
        let Some((model, description)) =
            instance::create::<M>(Standard::Fmi2, F, &ctx, guid, model_exchange, &|m| {
                fail(name, m)
            })
        else {
            return std::ptr::null_mut();
        };
        let logger = Logger::Fmi2 {
            callbacks,
            name: c_name(name),
        };
        let inst = Instance::new(
            model,
            &description,
            logger,
            logging_on != fmi2False,
            model_exchange,
            Standard::Fmi2,
        );
        inst.log(Status::Ok, LOG_CALLS, &format!("{F}: GUID {guid}"));
        Box::into_raw(Box::new(inst)) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`: a null component is ignored.
///
/// # Safety
/// `c` is null or a component made by [`instantiate`], given up here.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: forwarded contract.
    unsafe { instance::free::<M>(c, "fmi2FreeInstance") }
}

/// `fmi2SetDebugLogging`.
///
/// # Safety
/// `categories` points to `n` strings when `n > 0`; `c` is null or a live instance of this layer's.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| match category_names(inst, F, n, categories) {
            Ok(names) => inst.set_debug_logging(F, on != fmi2False, &names),
            Err(s) => s,
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetupExperiment";
    let stop = (stop_time_defined != fmi2False).then_some(stop_time);
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.setup(F, start_time, stop)) }
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterInitializationMode";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.enter_initialization(F)) }
}

/// `fmi2ExitInitializationMode`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2ExitInitializationMode";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.exit_initialization(F)) }
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2Terminate";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.terminate(F)) }
}

/// `fmi2Reset`: back to the freshly instantiated state.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, "fmi2Reset", |inst| inst.reset()) }
}
