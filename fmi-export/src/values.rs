//! Value access as both standards share it: every value reference is
//! looked up, and for setters every value checked, before the first is
//! applied, so a rejected call leaves the instance as it was.
//!
//! The export layers say how their references find a variable (FMI 2.0:
//! a reference per base type; FMI 3.0: one space, with the independent
//! variable) by the `find` function they pass, and what one value is on
//! their side of the ABI by `read` and `write`.

use fmi2::description::{BaseType, Causality, Variability};

use crate::instance::{Instance, Phase, Status};
use crate::model::Model;
use crate::vars::VarInfo;

/// Where value access is allowed.
pub(crate) const GET_PHASES: [Phase; 6] = [
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// What a value reference names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    /// The variable of this base type and FMI 2.0 reference.
    Var(BaseType, u32),
    /// FMI 3.0's independent variable (time).
    Time,
    /// Nothing of the type asked for.
    None,
}

/// The type a getter or setter serves: its name in messages, how its
/// references map (`find`, checking; `known`, the same map for a
/// reference `find` accepted, without the checks: the second pass over
/// the references costs what FMI 2.0's does), and whether it takes
/// Enumerations (FMI 3.0 reads them through fmi3GetInt64, FMI 2.0
/// through fmi2GetInteger beside Integers).
pub(crate) struct Access<F: Fn(u32) -> Target, G: Fn(u32) -> Target> {
    pub(crate) type_name: &'static str,
    pub(crate) find: F,
    pub(crate) known: G,
    pub(crate) enumeration: Option<bool>,
}

impl<M: Model> Instance<M> {
    /// The variable `vr` names for `access` (with its table entry; none
    /// for `time`), or the error naming it.
    #[inline]
    fn resolve<F: Fn(u32) -> Target, G: Fn(u32) -> Target>(
        &self,
        function: &str,
        access: &Access<F, G>,
        vr: u32,
    ) -> Result<(Target, Option<&VarInfo>), Status> {
        let target = (access.find)(vr);
        let found = match target {
            Target::Var(base, r) => self
                .vars
                .get(base, r)
                .filter(|i| access.enumeration.is_none_or(|e| e == i.enumeration))
                .map(|i| (target, Some(i))),
            Target::Time => Some((target, None)),
            Target::None => None,
        };
        found.ok_or_else(|| self.unknown(function, access.type_name, vr))
    }

    /// The error of a reference that names no variable of the type, out
    /// of the hot path.
    #[cold]
    fn unknown(&self, function: &str, type_name: &str, vr: u32) -> Status {
        self.error(&format!(
            "{function}: unknown value reference {vr} for a{} {type_name} variable",
            if type_name.starts_with(['A', 'E', 'I', 'O']) {
                "n"
            } else {
                ""
            },
        ))
    }

    /// The shared body of the getters.
    ///
    /// # Safety
    /// `vr` and `out` have `n` entries when `n > 0` (or are null).
    #[inline]
    pub(crate) unsafe fn get<T, F: Fn(u32) -> Target, G: Fn(u32) -> Target>(
        &mut self,
        function: &str,
        access: Access<F, G>,
        vr: *const u32,
        n: usize,
        out: *mut T,
        mut read: impl FnMut(&mut Self, Target) -> T,
    ) -> Status {
        if let Err(s) = self.require(function, &GET_PHASES) {
            return s;
        }
        if n == 0 {
            return Status::Ok;
        }
        if vr.is_null() || out.is_null() {
            return self.error(&format!("{function}: vr or value is NULL with nvr = {n}"));
        }
        // SAFETY: both arrays have `n` entries by the contract.
        let vrs = unsafe { std::slice::from_raw_parts(vr, n) };
        for &r in vrs {
            if let Err(s) = self.resolve(function, &access, r) {
                return s;
            }
        }
        for (i, &r) in vrs.iter().enumerate() {
            let v = read(self, (access.known)(r));
            // SAFETY: `i < n` and `out` has `n` writable entries.
            unsafe { out.add(i).write(v) };
        }
        Status::Ok
    }

    /// The shared body of the setters: every reference and value is
    /// checked before the first is applied.
    ///
    /// # Safety
    /// `vr` and `values` have `n` entries when `n > 0` (or are null).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) unsafe fn set<T: Copy, F: Fn(u32) -> Target, G: Fn(u32) -> Target>(
        &mut self,
        function: &str,
        access: Access<F, G>,
        vr: *const u32,
        n: usize,
        values: *const T,
        check: impl Fn(T) -> Result<(), String>,
        mut write: impl FnMut(&mut M, u32, T),
    ) -> Status {
        if matches!(self.phase, Phase::Terminated | Phase::Error) {
            return self.error(&format!(
                "{function} is not allowed in state '{}'",
                self.phase.name(self.std)
            ));
        }
        if n == 0 {
            return Status::Ok;
        }
        if vr.is_null() || values.is_null() {
            return self.error(&format!("{function}: vr or value is NULL with nvr = {n}"));
        }
        // SAFETY: both arrays have `n` entries by the contract.
        let (vrs, vals) = unsafe {
            (
                std::slice::from_raw_parts(vr, n),
                std::slice::from_raw_parts(values, n),
            )
        };
        for (&r, &v) in vrs.iter().zip(vals) {
            let info = match self.resolve(function, &access, r) {
                Ok((_, Some(info))) => info,
                Ok((_, None)) => {
                    return self.error(&format!(
                        "{function}: cannot set 'time': it is the independent variable, which only the master's steps advance"
                    ))
                }
                Err(s) => return s,
            };
            if !info.settable(self.phase) {
                let why = match (info.causality, info.variability) {
                    (Causality::Parameter, Variability::Fixed) => format!(
                        "it is a fixed parameter, settable only before {}",
                        self.function("ExitInitializationMode")
                    ),
                    (Causality::Output, _)
                    | (Causality::Local, _)
                    | (Causality::CalculatedParameter, _) => format!(
                        "its causality is {}, which the master cannot set",
                        info.causality.as_str()
                    ),
                    _ => format!(
                        "its causality {} and variability {} do not allow it",
                        info.causality.as_str(),
                        info.variability.as_str()
                    ),
                };
                return self.error(&format!(
                    "{function}: cannot set '{}' in state '{}': {why}",
                    info.name,
                    self.phase.name(self.std)
                ));
            }
            if let Err(e) = check(v) {
                return self.error(&format!("{function}: '{}' {e}; nothing was set", info.name));
            }
        }
        for (&r, &v) in vrs.iter().zip(vals) {
            if let Target::Var(_, r2) = (access.known)(r) {
                write(&mut self.model, r2, v);
            }
        }
        Status::Ok
    }
}

impl<M: Model> Instance<M> {
    /// Keeps a string a getter returns alive until the next call (both
    /// standards' rule) and gives its C pointer; a NUL inside it, which C
    /// cannot carry, becomes a space.
    pub(crate) fn keep_string(&mut self, s: String) -> *const std::ffi::c_char {
        let c = std::ffi::CString::new(s.replace('\0', " ")).unwrap_or_default();
        self.strings.push(c);
        self.strings.last().map_or(std::ptr::null(), |s| s.as_ptr())
    }
}

/// NaN is no value and is refused; an infinity is a legal real and is
/// passed on (the model's arithmetic then carries it, as IEEE does).
pub(crate) fn not_nan(v: f64) -> Result<(), String> {
    if v.is_nan() {
        Err("would be set to NaN, which is not a number".to_string())
    } else {
        Ok(())
    }
}

/// A string to set must be given: a null pointer is refused.
pub(crate) fn string_given(s: *const std::ffi::c_char) -> Result<(), String> {
    if s.is_null() {
        Err("would be set from a NULL string".to_string())
    } else {
        Ok(())
    }
}
