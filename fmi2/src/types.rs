//! The C types of FMI 2.0 under their official names (fmi2TypesPlatform.h
//! and fmi2FunctionTypes.h), laid out `#[repr(C)]` so that pointers to them
//! cross the ABI unchanged. The test suite compiles the generated header
//! against the official one, which proves the correspondence.

#![allow(non_camel_case_types, non_snake_case, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// Opaque handle of one instance.
pub type fmi2Component = *mut c_void;
/// Opaque pointer the master passes back to its callbacks.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Opaque handle of a saved FMU state.
pub type fmi2FMUstate = *mut c_void;
/// Value reference of a variable.
pub type fmi2ValueReference = c_uint;
/// Real number.
pub type fmi2Real = f64;
/// Integer number.
pub type fmi2Integer = c_int;
/// Boolean: 0 is false, anything else true.
pub type fmi2Boolean = c_int;
/// Character of a string.
pub type fmi2Char = c_char;
/// Zero-terminated string.
pub type fmi2String = *const fmi2Char;
/// Byte of a serialized state.
pub type fmi2Byte = c_char;

/// `fmi2True`.
pub const fmi2True: fmi2Boolean = 1;
/// `fmi2False`.
pub const fmi2False: fmi2Boolean = 0;

/// Status returned by every function: the C enum `fmi2Status`, received
/// as the integer it is, so that a buggy FMU returning (or logging with) a
/// value outside the enum is an error to report, not undefined behaviour.
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct fmi2Status(pub c_int);

impl fmi2Status {
    /// All well.
    pub const fmi2OK: fmi2Status = fmi2Status(0);
    /// Something is not quite right, but the computation can go on.
    pub const fmi2Warning: fmi2Status = fmi2Status(1);
    /// The step was not taken; the master may retry with another.
    pub const fmi2Discard: fmi2Status = fmi2Status(2);
    /// The call failed; the instance may be reset or freed.
    pub const fmi2Error: fmi2Status = fmi2Status(3);
    /// The instance is unusable.
    pub const fmi2Fatal: fmi2Status = fmi2Status(4);
    /// An asynchronous step is still running.
    pub const fmi2Pending: fmi2Status = fmi2Status(5);

    /// The official name, or `None` for a value outside the enum.
    pub fn name(self) -> Option<&'static str> {
        [
            "fmi2OK",
            "fmi2Warning",
            "fmi2Discard",
            "fmi2Error",
            "fmi2Fatal",
            "fmi2Pending",
        ]
        .get(usize::try_from(self.0).ok()?)
        .copied()
    }
}

impl std::fmt::Debug for fmi2Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.name() {
            Some(n) => f.write_str(n),
            None => write!(f, "out-of-range status {}", self.0),
        }
    }
}

/// Kind of FMU being instantiated: the C enum `fmi2Type`, received as the
/// integer it is, so that an out-of-range value from a master is an error
/// to report and not undefined behaviour.
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct fmi2Type(pub c_int);

impl fmi2Type {
    /// Model Exchange.
    pub const fmi2ModelExchange: fmi2Type = fmi2Type(0);
    /// Co-Simulation.
    pub const fmi2CoSimulation: fmi2Type = fmi2Type(1);
}

/// Which status `fmi2Get*Status` asks about (the C enum `fmi2StatusKind`,
/// received as an integer for the same reason as [`fmi2Type`]).
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct fmi2StatusKind(pub c_int);

impl fmi2StatusKind {
    /// The status of an asynchronous `fmi2DoStep`.
    pub const fmi2DoStepStatus: fmi2StatusKind = fmi2StatusKind(0);
    /// The pending status string.
    pub const fmi2PendingStatus: fmi2StatusKind = fmi2StatusKind(1);
    /// The time of the last successful step.
    pub const fmi2LastSuccessfulTime: fmi2StatusKind = fmi2StatusKind(2);
    /// Whether the slave wants to terminate.
    pub const fmi2Terminated: fmi2StatusKind = fmi2StatusKind(3);
}

/// The logger: `printf`-style and variadic, so the message is always passed
/// as the argument of a `"%s"` format and never as the format itself.
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
/// `calloc`-like allocator of the master.
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
/// `free`-like deallocator of the master.
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
/// Notification that an asynchronous step finished.
pub type fmi2StepFinished = Option<
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status),
>;

/// The callbacks a master hands to `fmi2Instantiate`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// Required.
    pub logger: fmi2CallbackLogger,
    /// Not used by our FMUs (`canNotUseMemoryManagementFunctions`).
    pub allocateMemory: fmi2CallbackAllocateMemory,
    /// Not used by our FMUs.
    pub freeMemory: fmi2CallbackFreeMemory,
    /// Not used: our steps are synchronous.
    pub stepFinished: fmi2StepFinished,
    /// Passed back to the logger.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// `fmi2GetTypesPlatform()`'s answer.
pub const fmi2TypesPlatform: &[u8] = b"default\0";
/// `fmi2GetVersion()`'s answer.
pub const fmi2Version: &[u8] = b"2.0\0";

/// What `fmi2NewDiscreteStates` reports (Model Exchange).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    /// Another event iteration is needed.
    pub newDiscreteStatesNeeded: fmi2Boolean,
    /// The model asks to stop.
    pub terminateSimulation: fmi2Boolean,
    /// The nominal values of the states changed.
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    /// The values of the states changed.
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    /// `nextEventTime` holds the next time event.
    pub nextEventTimeDefined: fmi2Boolean,
    /// The next time event, when defined.
    pub nextEventTime: fmi2Real,
}
