//! One instance of an imported FMU with a safe, typed API over its C
//! functions: every call returns a `Result` with the FMU's status and log
//! lines.

use std::ffi::{CStr, CString};
use std::sync::atomic::Ordering;
use std::sync::Arc;

use fmi2::types::*;

use super::*;

/// One instance with a safe, typed API; freed on drop, before its FMU's
/// extracted files are deleted and its binary unloaded.
pub struct Instance {
    pub(super) _files: Arc<super::cache::Unpacked>,
    pub(super) api: Arc<Api>,
    pub(super) c: fmi2Component,
    pub(super) _callbacks: Box<fmi2CallbackFunctions>,
    pub(super) sink: Box<LogSink>,
    /// Calls that returned fmi2Warning since [`Instance::take_warnings`].
    pub(super) warnings: std::cell::Cell<u32>,
    /// Set after this instance returned fmi2Error, cleared by a reset:
    /// FMI 2.0 then allows only fmi2Reset and fmi2FreeInstance (and
    /// getters), so a failed run does not terminate it. (After fmi2Fatal,
    /// which concerns every instance of the FMU, `Api::fatal` says so.)
    pub(super) errored: std::cell::Cell<bool>,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls
// are not concurrent; &mut self on every call guarantees that.
unsafe impl Send for Instance {}

impl Instance {
    /// fmi2OK and fmi2Warning succeed (a warning is counted, its log lines
    /// stay in the sink for [`Instance::take_warnings`]); any other status
    /// is an error carrying the FMU's last log lines.
    pub(super) fn check(
        &self,
        function: &'static str,
        status: fmi2Status,
    ) -> Result<(), CallError> {
        match status {
            fmi2Status::fmi2OK => Ok(()),
            fmi2Status::fmi2Warning => {
                self.warnings.set(self.warnings.get().saturating_add(1));
                Ok(())
            }
            _ => {
                match status {
                    fmi2Status::fmi2Fatal => self.api.fatal.store(true, Ordering::Relaxed),
                    fmi2Status::fmi2Error => self.errored.set(true),
                    _ => {}
                }
                // An FMI 3.0 FMU is called through adapters: name the
                // function it knows.
                let function = if self.api.v3.is_some() {
                    // SAFETY: `c` is our live instance, an adapter's.
                    unsafe { super::v3::failed_function(self.c, function) }
                } else {
                    function
                };
                Err(CallError {
                    function,
                    status,
                    log: self.sink.take(),
                })
            }
        }
    }

    /// The name of the FMI 2.0 function `fmi2_name` as this instance's
    /// FMU knows it (its FMI 3.0 counterpart for an FMI 3.0 FMU), for
    /// messages.
    pub fn function_name(&self, fmi2_name: &'static str) -> &'static str {
        if self.api.v3.is_some() {
            super::v3::name(fmi2_name)
        } else {
            fmi2_name
        }
    }

    /// Whether any call returned fmi2Warning since the last
    /// [`Instance::take_warnings`]; cheap enough to ask after every step.
    pub fn has_warnings(&self) -> bool {
        self.warnings.get() > 0
    }

    /// The number of warning calls since the last time, and the log lines
    /// that came with them.
    pub fn take_warnings(&self) -> (u32, Vec<LogRecord>) {
        let n = self.warnings.replace(0);
        (n, if n > 0 { self.sink.take() } else { Vec::new() })
    }

    // Raw access to the C interface, for the ABI tests that call the
    // functions directly; hidden from the documentation and outside the
    // supported API (no semver promise).
    #[doc(hidden)]
    /// The raw component handle, for tests that make raw calls.
    pub fn raw(&self) -> fmi2Component {
        self.c
    }

    /// Log lines since the last call that returned them.
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.sink.take()
    }

    /// `fmi2SetDebugLogging` for the named categories (all when empty).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), CallError> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap_or_default())
            .collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ptrs` holds `ptrs.len()` valid strings alive for the call.
        let s = unsafe {
            (self.api.set_debug_logging)(self.c, on as fmi2Boolean, ptrs.len(), ptrs.as_ptr())
        };
        self.check("fmi2SetDebugLogging", s)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        self.setup_experiment_with(None, start, stop)
    }

    /// `fmi2SetupExperiment` with a tolerance (an FMU with an internal
    /// solver uses it; its DefaultExperiment suggests one).
    pub fn setup_experiment_with(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe {
            (self.api.setup_experiment)(
                self.c,
                tolerance.is_some() as fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.enter_initialization_mode)(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.exit_initialization_mode)(self.c) };
        self.check("fmi2ExitInitializationMode", s)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), CallError> {
        if let Some(refused) = self.refused_after_fatal("fmi2Terminate") {
            return Err(refused);
        }
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.terminate)(self.c) };
        self.check("fmi2Terminate", s)
    }

    /// `fmi2Reset` (allowed after fmi2Error, which it clears; refused
    /// without a call after fmi2Fatal from any instance of the FMU).
    pub fn reset(&mut self) -> Result<(), CallError> {
        if let Some(refused) = self.refused_after_fatal("fmi2Reset") {
            return Err(refused);
        }
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.reset)(self.c) };
        self.check("fmi2Reset", s)?;
        self.errored.set(false);
        Ok(())
    }

    /// Whether the FMU (any instance) returned fmi2Fatal.
    pub fn is_fatal(&self) -> bool {
        self.api.fatal.load(Ordering::Relaxed)
    }

    /// Whether this instance returned fmi2Error since it was made or
    /// reset.
    pub fn is_errored(&self) -> bool {
        self.errored.get()
    }

    /// The refusal of `function` without calling it, after fmi2Fatal from
    /// any instance of the FMU.
    fn refused_after_fatal(&self, function: &'static str) -> Option<CallError> {
        self.is_fatal().then(|| CallError {
            function,
            status: fmi2Status::fmi2Fatal,
            log: vec![LogRecord {
                status: fmi2Status::fmi2Error,
                category: "importer".to_string(),
                message: format!("{function} not called: {AFTER_FATAL}"),
            }],
        })
    }

    /// `fmi2SetReal`.
    #[inline]
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError> {
        let n = vr.len().min(values.len());
        let s = if self.api.v3.is_some() {
            self.fmi3_set_real(vr.as_ptr(), n, values.as_ptr())
        } else {
            // SAFETY: both slices have at least `n` entries.
            unsafe { (self.api.set_real)(self.c, vr.as_ptr(), n, values.as_ptr()) }
        };
        self.check("fmi2SetReal", s)
    }

    /// `fmi2GetReal` into `out` (as many values as `vr`).
    #[inline]
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        let s = if self.api.v3.is_some() {
            self.fmi3_get_real(vr.as_ptr(), n, out.as_mut_ptr())
        } else {
            // SAFETY: both slices have at least `n` entries.
            unsafe { (self.api.get_real)(self.c, vr.as_ptr(), n, out.as_mut_ptr()) }
        };
        self.check("fmi2GetReal", s)
    }

    /// `fmi2SetInteger`.
    #[inline]
    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        let n = vr.len().min(values.len());
        let s = if self.api.v3.is_some() {
            self.fmi3_set_integer(vr.as_ptr(), n, values.as_ptr())
        } else {
            // SAFETY: both slices have at least `n` entries.
            unsafe { (self.api.set_integer)(self.c, vr.as_ptr(), n, values.as_ptr()) }
        };
        self.check("fmi2SetInteger", s)
    }

    /// `fmi2GetInteger`.
    #[inline]
    pub fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        let s = if self.api.v3.is_some() {
            self.fmi3_get_integer(vr.as_ptr(), n, out.as_mut_ptr())
        } else {
            // SAFETY: both slices have at least `n` entries.
            unsafe { (self.api.get_integer)(self.c, vr.as_ptr(), n, out.as_mut_ptr()) }
        };
        self.check("fmi2GetInteger", s)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vr: &[u32], values: &[bool]) -> Result<(), CallError> {
        let v: Vec<fmi2Boolean> = values.iter().map(|&b| b as fmi2Boolean).collect();
        let n = vr.len().min(v.len());
        // SAFETY: both slices have at least `n` entries.
        let s = unsafe { (self.api.set_boolean)(self.c, vr.as_ptr(), n, v.as_ptr()) };
        self.check("fmi2SetBoolean", s)
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, vr: &[u32], out: &mut [bool]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        let mut v = vec![fmi2False; n];
        // SAFETY: `vr` and `v` have at least `n` entries.
        let s = unsafe { (self.api.get_boolean)(self.c, vr.as_ptr(), n, v.as_mut_ptr()) };
        for (o, b) in out.iter_mut().zip(&v) {
            *o = *b != fmi2False;
        }
        self.check("fmi2GetBoolean", s)
    }

    /// `fmi2SetString`. A value holding a NUL byte cannot be passed as a C
    /// string: the call is refused before the FMU sees any value, so that
    /// none of them is set.
    pub fn set_string(&mut self, vr: &[u32], values: &[String]) -> Result<(), CallError> {
        let mut owned = Vec::with_capacity(values.len());
        for v in values {
            match CString::new(v.as_str()) {
                Ok(c) => owned.push(c),
                Err(_) => {
                    return Err(CallError {
                        function: "fmi2SetString",
                        status: fmi2Status::fmi2Error,
                        log: vec![LogRecord {
                            status: fmi2Status::fmi2Error,
                            category: "master".to_string(),
                            message: format!("the value {v:?} holds a NUL byte"),
                        }],
                    })
                }
            }
        }
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let n = vr.len().min(ptrs.len());
        // SAFETY: both slices have at least `n` entries; the strings live in
        // `owned` until after the call.
        let s = unsafe { (self.api.set_string)(self.c, vr.as_ptr(), n, ptrs.as_ptr()) };
        self.check("fmi2SetString", s)
    }

    /// `fmi2GetString`, copied into `out` at once (the FMU's pointers are
    /// only valid until its next call). Text that is not UTF-8 is read
    /// lossily; a null pointer is an error of the FMU's.
    pub fn get_string(&mut self, vr: &[u32], out: &mut [String]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        let mut ptrs: Vec<fmi2String> = vec![std::ptr::null(); n];
        // SAFETY: `vr` and `ptrs` have at least `n` entries.
        let s = unsafe { (self.api.get_string)(self.c, vr.as_ptr(), n, ptrs.as_mut_ptr()) };
        self.check("fmi2GetString", s)?;
        for (o, &p) in out.iter_mut().zip(&ptrs) {
            if p.is_null() {
                return Err(CallError {
                    function: "fmi2GetString",
                    status: fmi2Status::fmi2Error,
                    log: vec![LogRecord {
                        status: fmi2Status::fmi2Error,
                        category: "master".to_string(),
                        message: "the FMU returned a null string".to_string(),
                    }],
                });
            }
            // SAFETY: the FMU returned fmi2OK with a non-null pointer to a
            // NUL-terminated string, valid until its next call; it is
            // copied before any other call.
            *o = unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
        }
        Ok(())
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: whether the FMU asks to
    /// stop (after fmi2DoStep returned fmi2Discard).
    pub fn terminated(&mut self) -> Result<bool, CallError> {
        let status = optional(self.api.get_boolean_status, "fmi2GetBooleanStatus")?;
        let mut v = fmi2False;
        // SAFETY: `c` is our live instance; `v` is valid for the write.
        let s = unsafe { status(self.c, fmi2StatusKind::fmi2Terminated, &mut v) };
        self.check("fmi2GetBooleanStatus", s)?;
        Ok(v != fmi2False)
    }

    /// `fmi2DoStep`. A step that returns fmi2Pending (asynchronous) is
    /// waited for: fmi2GetStatus(fmi2DoStepStatus) is polled, with growing
    /// pauses, until it reports the step's final status; after
    /// [`ASYNC_STEP_TIMEOUT`] the step is cancelled (fmi2CancelStep) and is
    /// an error.
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        let s = if self.api.v3.is_some() {
            self.fmi3_step(t, h)
        } else {
            // SAFETY: `c` is our live instance.
            unsafe { (self.api.do_step)(self.c, t, h, fmi2False) }
        };
        if s == fmi2Status::fmi2Pending {
            return self.wait_for_step();
        }
        self.check("fmi2DoStep", s)
    }

    /// An FMI 3.0 FMU's step, called directly rather than through the
    /// table's adapter (the step is the call a run makes most), and out of
    /// line so that the FMI 2.0 step stays as short as it was.
    #[inline(never)]
    fn fmi3_step(&mut self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: `c` is our live instance, an adapter's.
        unsafe { super::v3::step(self.c, t, h, false) }
    }
}

/// An FMI 3.0 FMU's Real and Integer access, called directly rather than
/// through the table's adapters (with the step, the calls a run makes
/// most), each out of line so that the FMI 2.0 calls stay as short as
/// they were.
macro_rules! fmi3_values {
    ($($name:ident($ptr:ty) => $direct:ident;)*) => {
        impl Instance {
            $(
                #[inline(never)]
                fn $name(&mut self, vr: *const u32, n: usize, v: $ptr) -> fmi2Status {
                    // SAFETY: `c` is our live instance, an adapter's; the
                    // caller's slices have `n` entries at `vr` and `v`.
                    unsafe { super::v3::$direct(self.c, vr, n, v) }
                }
            )*
        }
    };
}

fmi3_values! {
    fmi3_set_real(*const f64) => set_real_direct;
    fmi3_get_real(*mut f64) => get_real_direct;
    fmi3_set_integer(*const i32) => set_integer_direct;
    fmi3_get_integer(*mut i32) => get_integer_direct;
}

impl Instance {
    #[cold]
    fn wait_for_step(&mut self) -> Result<(), CallError> {
        let status = optional(self.api.get_status, "fmi2GetStatus")?;
        let started = std::time::Instant::now();
        let mut pause = std::time::Duration::from_micros(50);
        loop {
            let mut step = fmi2Status::fmi2Pending;
            // SAFETY: `c` is our live instance; `step` is valid for the write.
            let s = unsafe { status(self.c, fmi2StatusKind::fmi2DoStepStatus, &mut step) };
            self.check("fmi2GetStatus", s)?;
            if step != fmi2Status::fmi2Pending {
                return self.check("fmi2DoStep", step);
            }
            if started.elapsed() > ASYNC_STEP_TIMEOUT {
                if let Some(cancel) = self.api.cancel_step {
                    // SAFETY: `c` is our live instance.
                    let _ = unsafe { cancel(self.c) };
                }
                let mut log = self.sink.take();
                log.push(LogRecord {
                    status: fmi2Status::fmi2Error,
                    category: "importer".to_string(),
                    message: format!(
                        "the asynchronous step was still pending after {} s and was cancelled",
                        ASYNC_STEP_TIMEOUT.as_secs()
                    ),
                });
                return Err(CallError {
                    function: "fmi2DoStep",
                    status: fmi2Status::fmi2Pending,
                    log,
                });
            }
            std::thread::sleep(pause);
            pause = (pause * 2).min(std::time::Duration::from_millis(20));
        }
    }

    /// Saves the FMU state and serializes it.
    pub fn save_state(&mut self) -> Result<Vec<u8>, CallError> {
        let get = optional(self.api.get_fmu_state, "fmi2GetFMUstate")?;
        let size_of = optional(
            self.api.serialized_fmu_state_size,
            "fmi2SerializedFMUstateSize",
        )?;
        let serialize = optional(self.api.serialize_fmu_state, "fmi2SerializeFMUstate")?;
        let free = optional(self.api.free_fmu_state, "fmi2FreeFMUstate")?;
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `state` is a valid out-pointer; the FMU allocates it and
        // we free it below with the same instance.
        unsafe {
            let s = get(self.c, &mut state);
            self.check("fmi2GetFMUstate", s)?;
            let mut size = 0usize;
            let s = size_of(self.c, state, &mut size);
            let result = self.check("fmi2SerializedFMUstateSize", s).and_then(|()| {
                let mut buf = vec![0u8; size];
                let s = serialize(self.c, state, buf.as_mut_ptr() as *mut fmi2Byte, size);
                self.check("fmi2SerializeFMUstate", s).map(|()| buf)
            });
            let s = free(self.c, &mut state);
            let freed = self.check("fmi2FreeFMUstate", s);
            let buf = result?;
            freed.map(|()| buf)
        }
    }

    /// Restores a state serialized by [`Instance::save_state`].
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), CallError> {
        let deserialize = optional(self.api.de_serialize_fmu_state, "fmi2DeSerializeFMUstate")?;
        let set_state = optional(self.api.set_fmu_state, "fmi2SetFMUstate")?;
        let free = optional(self.api.free_fmu_state, "fmi2FreeFMUstate")?;
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` is readable for its length; the state the FMU
        // allocates is freed before returning.
        unsafe {
            let s = deserialize(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut state,
            );
            self.check("fmi2DeSerializeFMUstate", s)?;
            let s = set_state(self.c, state);
            let set = self.check("fmi2SetFMUstate", s);
            let s = free(self.c, &mut state);
            set.and_then(|()| self.check("fmi2FreeFMUstate", s))
        }
    }
}

/// An optional function, or the error of calling one the FMU lacks.
pub(super) fn optional<T>(f: Option<T>, name: &'static str) -> Result<T, CallError> {
    f.ok_or_else(|| CallError {
        function: name,
        status: fmi2Status::fmi2Error,
        log: vec![LogRecord {
            status: fmi2Status::fmi2Error,
            category: "importer".to_string(),
            message: format!("{name}: the FMU's binary does not export it"),
        }],
    })
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.is_fatal() {
            // After fmi2Fatal the FMU may be in any state; FMI 2.0 forbids
            // every further call, so the instance is leaked on purpose.
            return;
        }
        // SAFETY: `c` is our live instance and is not used after this.
        unsafe { (self.api.free_instance)(self.c) }
    }
}
