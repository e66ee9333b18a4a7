//! The C types of FMI 3.0 under their official names (fmi3PlatformTypes.h
//! and fmi3FunctionTypes.h), laid out as C lays them out.
//!
//! `fmi3Boolean` and `fmi3Clock` are C's `bool`, one byte; they are `u8`
//! here, not Rust's `bool`, so that a master or FMU passing a byte other
//! than 0 or 1 is a value to judge (any non-zero is true, as C reads it),
//! not undefined behaviour. The C enums are received as the integers they
//! are, for the same reason.

#![allow(non_camel_case_types, non_upper_case_globals)]

use std::ffi::{c_char, c_int, c_void};

/// Opaque handle of one instance.
pub type fmi3Instance = *mut c_void;
/// Opaque pointer the master passes back to its callbacks.
pub type fmi3InstanceEnvironment = *mut c_void;
/// Opaque handle of a saved FMU state.
pub type fmi3FMUState = *mut c_void;
/// Value reference of a variable (one space for every type).
pub type fmi3ValueReference = u32;
/// 32-bit float.
pub type fmi3Float32 = f32;
/// 64-bit float.
pub type fmi3Float64 = f64;
/// 8-bit signed integer.
pub type fmi3Int8 = i8;
/// 8-bit unsigned integer.
pub type fmi3UInt8 = u8;
/// 16-bit signed integer.
pub type fmi3Int16 = i16;
/// 16-bit unsigned integer.
pub type fmi3UInt16 = u16;
/// 32-bit signed integer.
pub type fmi3Int32 = i32;
/// 32-bit unsigned integer.
pub type fmi3UInt32 = u32;
/// 64-bit signed integer.
pub type fmi3Int64 = i64;
/// 64-bit unsigned integer.
pub type fmi3UInt64 = u64;
/// C's `bool`: 0 is false, anything else true.
pub type fmi3Boolean = u8;
/// Character of a string.
pub type fmi3Char = c_char;
/// Zero-terminated UTF-8 string.
pub type fmi3String = *const fmi3Char;
/// Byte of binary data or a serialized state.
pub type fmi3Byte = u8;
/// Binary value: a pointer to its bytes (the length travels beside it).
pub type fmi3Binary = *const fmi3Byte;
/// Clock value, C's `bool` (active or not).
pub type fmi3Clock = u8;

/// `fmi3True`.
pub const fmi3True: fmi3Boolean = 1;
/// `fmi3False`.
pub const fmi3False: fmi3Boolean = 0;
/// `fmi3ClockActive`.
pub const fmi3ClockActive: fmi3Clock = 1;
/// `fmi3ClockInactive`.
pub const fmi3ClockInactive: fmi3Clock = 0;

/// Status returned by the functions and given to the log callback.
#[repr(transparent)]
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct fmi3Status(pub c_int);

impl fmi3Status {
    /// All well.
    pub const fmi3OK: fmi3Status = fmi3Status(0);
    /// Something is not quite right, but the computation can go on.
    pub const fmi3Warning: fmi3Status = fmi3Status(1);
    /// The call did not do what was asked; the master may do otherwise.
    pub const fmi3Discard: fmi3Status = fmi3Status(2);
    /// The call failed; the instance may be reset or freed.
    pub const fmi3Error: fmi3Status = fmi3Status(3);
    /// The instance is unusable.
    pub const fmi3Fatal: fmi3Status = fmi3Status(4);

    /// The official name, or `None` for a value outside the enum.
    pub fn name(self) -> Option<&'static str> {
        [
            "fmi3OK",
            "fmi3Warning",
            "fmi3Discard",
            "fmi3Error",
            "fmi3Fatal",
        ]
        .get(usize::try_from(self.0).ok()?)
        .copied()
    }
}

impl std::fmt::Debug for fmi3Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.name() {
            Some(n) => f.write_str(n),
            None => write!(f, "out-of-range status {}", self.0),
        }
    }
}

/// `fmi3DependencyKind`, as its integer.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi3DependencyKind(pub c_int);

impl fmi3DependencyKind {
    /// `fmi3Independent`.
    pub const fmi3Independent: fmi3DependencyKind = fmi3DependencyKind(0);
    /// `fmi3Constant`.
    pub const fmi3Constant: fmi3DependencyKind = fmi3DependencyKind(1);
    /// `fmi3Fixed`.
    pub const fmi3Fixed: fmi3DependencyKind = fmi3DependencyKind(2);
    /// `fmi3Tunable`.
    pub const fmi3Tunable: fmi3DependencyKind = fmi3DependencyKind(3);
    /// `fmi3Discrete`.
    pub const fmi3Discrete: fmi3DependencyKind = fmi3DependencyKind(4);
    /// `fmi3Dependent`.
    pub const fmi3Dependent: fmi3DependencyKind = fmi3DependencyKind(5);
}

/// `fmi3IntervalQualifier`, as its integer.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct fmi3IntervalQualifier(pub c_int);

impl fmi3IntervalQualifier {
    /// `fmi3IntervalNotYetKnown`.
    pub const fmi3IntervalNotYetKnown: fmi3IntervalQualifier = fmi3IntervalQualifier(0);
    /// `fmi3IntervalUnchanged`.
    pub const fmi3IntervalUnchanged: fmi3IntervalQualifier = fmi3IntervalQualifier(1);
    /// `fmi3IntervalChanged`.
    pub const fmi3IntervalChanged: fmi3IntervalQualifier = fmi3IntervalQualifier(2);
}

/// `fmi3LogMessageCallback(instanceEnvironment, status, category,
/// message)`: not variadic, unlike FMI 2.0's logger.
pub type fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String)>;

/// `fmi3ClockUpdateCallback(instanceEnvironment)`.
pub type fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(fmi3InstanceEnvironment)>;

/// `fmi3IntermediateUpdateCallback(instanceEnvironment,
/// intermediateUpdateTime, intermediateVariableSetRequested,
/// intermediateVariableGetAllowed, intermediateStepFinished,
/// canReturnEarly, earlyReturnRequested, earlyReturnTime)`.
pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
>;

/// `fmi3LockPreemptionCallback()`.
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;

/// `fmi3UnlockPreemptionCallback()`.
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
