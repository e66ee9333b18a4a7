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
pub(crate) const GET_PHASES: [Phase; 7] = [
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::ClockActivationMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// What a value reference the access accepted names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    /// The variable of this base type and FMI 2.0 reference.
    Var(BaseType, u32),
    /// FMI 3.0's independent variable (time).
    Time,
}

/// The type a getter or setter serves: its name in messages, its base
/// type, how its references map to the table's (`find`, checking:
/// the FMI 2.0 reference of a reference of this type, or none; `known`,
/// the same map for a reference `find` accepted, without the check, so
/// that the second pass over the references costs what FMI 2.0's does),
/// the reference of the independent variable when this type reads it
/// (FMI 3.0's `time`, a Float64), and whether it takes Enumerations
/// (FMI 3.0 reads them through fmi3GetInt64, FMI 2.0 through
/// fmi2GetInteger beside Integers).
///
/// `find` answers a plain reference, not a [`Target`]: the common case,
/// a variable of this type, is then a shift and a comparison before the
/// table's lookup, and `time` one comparison on the rare path.
pub(crate) struct Access<F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32> {
    pub(crate) type_name: &'static str,
    pub(crate) base: BaseType,
    pub(crate) find: F,
    pub(crate) known: G,
    pub(crate) time: Option<u32>,
    pub(crate) enumeration: Option<bool>,
    /// FMI 3.0's view: a matrix is one array variable (its first entry's
    /// reference takes all its values; the others' name nothing).
    pub(crate) arrays: bool,
}

impl<F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32> Access<F, G> {
    /// What a reference `find` accepted names.
    #[inline(always)]
    fn target(&self, vr: u32) -> Target {
        if self.time == Some(vr) {
            Target::Time
        } else {
            Target::Var(self.base, (self.known)(vr))
        }
    }
}

/// How many values a reference takes: one, or an array's elements.
#[inline]
fn values_of(arrays: bool, info: Option<&VarInfo>) -> usize {
    match info {
        Some(i) if arrays => i.fmi3_len as usize,
        _ => 1,
    }
}

impl<M: Model> Instance<M> {
    /// The variable `vr` names for `access` (with its table entry; none
    /// for `time`), or the error naming it.
    #[inline(always)]
    fn resolve<const A: bool, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &self,
        function: &str,
        access: &Access<F, G>,
        vr: u32,
    ) -> Result<(Target, Option<&VarInfo>), Status> {
        let found = if let Some(r) = (access.find)(vr) {
            self.vars
                .get(access.base, r)
                .filter(|i| access.enumeration.is_none_or(|e| e == i.enumeration))
                // An entry of an array other than its first has no
                // reference of its own in FMI 3.0.
                .filter(|i| !A || i.fmi3_len > 0)
                .map(|i| (Target::Var(access.base, r), Some(i)))
        } else if access.time == Some(vr) {
            Some((Target::Time, None))
        } else {
            None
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

    /// The error of a value count that is not what the references take.
    #[cold]
    fn count_error(&self, function: &str, n: usize, nv: usize, total: usize) -> Status {
        if total == n {
            self.error(&format!(
                "{function}: nValues is {nv}, but the {n} value references name scalars, which take {n} values"
            ))
        } else {
            self.error(&format!(
                "{function}: nValues is {nv}, but the {n} value references take {total} values (an array one per element)"
            ))
        }
    }

    /// The number of values the references `vrs` take, each checked, or
    /// the error naming the first that names nothing.
    #[inline(always)]
    fn count<const A: bool, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &self,
        function: &str,
        access: &Access<F, G>,
        vrs: &[u32],
    ) -> Result<usize, Status> {
        let mut total = 0;
        for &r in vrs {
            let (_, info) = self.resolve::<A, F, G>(function, access, r)?;
            total += values_of(A, info);
        }
        Ok(total)
    }

    /// Whether a call through `access` may name arrays: only under FMI
    /// 3.0, and only for an FMU that has one. Every other call takes the
    /// scalar path, where each reference takes one value.
    #[inline(always)]
    fn takes_arrays<F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &self,
        access: &Access<F, G>,
    ) -> bool {
        access.arrays && self.vars.has_arrays()
    }

    /// The `n` references of a call, or the status to answer it with at
    /// once: OK for no reference and no value, the count's error for
    /// values without references, the error of a NULL array.
    ///
    /// # Safety
    /// `vr` has `n` entries when `n > 0` and it is not null.
    #[inline]
    unsafe fn references<'a>(
        &self,
        function: &str,
        vr: *const u32,
        n: usize,
        values_null: bool,
        nv: usize,
    ) -> Result<&'a [u32], Status> {
        if n == 0 {
            return Err(if nv == 0 {
                Status::Ok
            } else {
                self.count_error(function, 0, nv, 0)
            });
        }
        if vr.is_null() || values_null {
            return Err(self.error(&format!("{function}: vr or value is NULL with nvr = {n}")));
        }
        // SAFETY: `vr` has `n` entries by the contract.
        Ok(unsafe { std::slice::from_raw_parts(vr, n) })
    }

    /// The shared body of the getters: `nv` values for the `n`
    /// references (FMI 2.0: one each; FMI 3.0: an array's elements).
    ///
    /// # Safety
    /// `vr` has `n` entries and `out` `nv` when not zero (or are null).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) unsafe fn get<T, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &mut self,
        function: &str,
        access: Access<F, G>,
        vr: *const u32,
        n: usize,
        out: *mut T,
        nv: usize,
        read: impl FnMut(&mut Self, Target) -> T,
    ) -> Status {
        // SAFETY (both): forwarded contract.
        if self.takes_arrays(&access) {
            unsafe { self.get_with::<true, T, F, G>(function, access, vr, n, out, nv, read) }
        } else {
            unsafe { self.get_with::<false, T, F, G>(function, access, vr, n, out, nv, read) }
        }
    }

    /// [`Instance::get`], with `A` whether references may name arrays.
    ///
    /// # Safety
    /// As for [`Instance::get`].
    #[inline]
    #[allow(clippy::too_many_arguments)]
    unsafe fn get_with<const A: bool, T, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &mut self,
        function: &str,
        access: Access<F, G>,
        vr: *const u32,
        n: usize,
        out: *mut T,
        nv: usize,
        mut read: impl FnMut(&mut Self, Target) -> T,
    ) -> Status {
        if let Err(s) = self.require(function, &GET_PHASES) {
            return s;
        }
        // SAFETY: forwarded contract.
        let vrs = match unsafe { self.references(function, vr, n, out.is_null(), nv) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        let total = match self.count::<A, F, G>(function, &access, vrs) {
            Ok(t) => t,
            Err(s) => return s,
        };
        if total != nv {
            return self.count_error(function, n, nv, total);
        }
        if total == n {
            for (i, &r) in vrs.iter().enumerate() {
                let v = read(self, access.target(r));
                // SAFETY: `i < n = nv` and `out` has `nv` writable entries.
                unsafe { out.add(i).write(v) };
            }
            return Status::Ok;
        }
        let mut at = 0;
        for &r in vrs {
            let target = access.target(r);
            let len = match target {
                Target::Var(base, r2) => values_of(true, self.vars.get(base, r2)),
                _ => 1,
            };
            for k in 0..len as u32 {
                let t = match target {
                    Target::Var(base, r2) => Target::Var(base, r2 + k),
                    t => t,
                };
                let v = read(self, t);
                // SAFETY: the lengths sum to `nv`, and `out` has `nv`
                // writable entries.
                unsafe { out.add(at).write(v) };
                at += 1;
            }
        }
        Status::Ok
    }

    /// The shared body of the setters: every reference and value is
    /// checked before the first is applied; `nv` values for the `n`
    /// references (FMI 2.0: one each; FMI 3.0: an array's elements).
    ///
    /// # Safety
    /// `vr` has `n` entries and `values` `nv` when not zero (or are null).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(crate) unsafe fn set<T: Copy, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &mut self,
        function: &str,
        access: Access<F, G>,
        vr: *const u32,
        n: usize,
        values: *const T,
        nv: usize,
        check: impl Fn(T) -> Result<(), String>,
        write: impl FnMut(&mut M, u32, T),
    ) -> Status {
        // SAFETY (both): forwarded contract.
        if self.takes_arrays(&access) {
            unsafe {
                self.set_with::<true, T, F, G>(function, access, vr, n, values, nv, check, write)
            }
        } else {
            unsafe {
                self.set_with::<false, T, F, G>(function, access, vr, n, values, nv, check, write)
            }
        }
    }

    /// [`Instance::set`], with `A` whether references may name arrays.
    ///
    /// # Safety
    /// As for [`Instance::set`].
    #[inline]
    #[allow(clippy::too_many_arguments)]
    unsafe fn set_with<const A: bool, T: Copy, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &mut self,
        function: &str,
        access: Access<F, G>,
        vr: *const u32,
        n: usize,
        values: *const T,
        nv: usize,
        check: impl Fn(T) -> Result<(), String>,
        mut write: impl FnMut(&mut M, u32, T),
    ) -> Status {
        if matches!(self.phase, Phase::Terminated | Phase::Error) {
            return self.error(&format!(
                "{function} is not allowed in state '{}'",
                self.phase.name(self.std)
            ));
        }
        // SAFETY: forwarded contract.
        let vrs = match unsafe { self.references(function, vr, n, values.is_null(), nv) } {
            Ok(v) => v,
            Err(s) => return s,
        };
        // SAFETY: `values` has `nv` entries by the contract (not null, as
        // `references` checked, when there is a reference).
        let vals = unsafe { std::slice::from_raw_parts(values, nv) };
        // One lookup per reference: each is resolved (an unknown one is
        // refused at once), counted, and checked; a reference that cannot
        // be set, or a value that does not fit, is refused after the count,
        // which comes first.
        let mut total = 0;
        let mut refused: Option<String> = None;
        for &r in vrs {
            let info = match self.resolve::<A, F, G>(function, &access, r) {
                Ok((_, info)) => info,
                Err(s) => return s,
            };
            let at = total;
            total += values_of(A, info);
            if refused.is_some() {
                continue;
            }
            let Some(info) = info else {
                refused = Some(format!(
                    "{function}: cannot set 'time': it is the independent variable, which only the master's steps advance"
                ));
                continue;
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
                refused = Some(format!(
                    "{function}: cannot set '{}' in state '{}': {why}",
                    self.name_of(&access, info),
                    self.phase.name(self.std)
                ));
                continue;
            }
            // A clocked input is set at its clock's tick when the importer
            // runs the clocks (FMI 3.0, 2.2.8): one test for the others.
            if info.clocks != 0
                && self.clocks.used
                && matches!(self.phase, Phase::StepComplete | Phase::EventMode)
                && info.clocks & self.clocks.active == 0
            {
                refused =
                    Some(self.clocked_refusal(function, self.name_of(&access, info), info.clocks));
                continue;
            }
            // Values past `nv` are the count's error, reported below. A
            // scalar, the common case even where there are arrays, checks
            // its one value without a slice.
            let bad = if total == at + 1 {
                vals.get(at).and_then(|&v| check(v).err())
            } else {
                let mut bad = None;
                for &v in vals.get(at..total).unwrap_or(&[]) {
                    if let Err(e) = check(v) {
                        bad = Some(e);
                        break;
                    }
                }
                bad
            };
            if let Some(e) = bad {
                refused = Some(format!(
                    "{function}: '{}' {e}; nothing was set",
                    self.name_of(&access, info)
                ));
            }
        }
        if total != nv {
            return self.count_error(function, n, nv, total);
        }
        if let Some(message) = refused {
            return self.error(&message);
        }
        // Every reference here names a variable: `time` was refused above.
        if total == n {
            for (&r, &v) in vrs.iter().zip(vals) {
                write(&mut self.model, (access.known)(r), v);
            }
            return Status::Ok;
        }
        let mut at = 0;
        for &r in vrs {
            let r2 = (access.known)(r);
            let len = values_of(true, self.vars.get(access.base, r2));
            for k in 0..len {
                write(&mut self.model, r2 + k as u32, vals[at + k]);
            }
            at += len;
        }
        Status::Ok
    }

    /// A variable's name as the access's standard knows it: an array's
    /// in FMI 3.0 (`A`, not its first entry `A[1,1]`).
    fn name_of<'a, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
        &self,
        access: &Access<F, G>,
        info: &'a VarInfo,
    ) -> &'a str {
        if access.arrays {
            info.fmi3_name.as_deref().unwrap_or(&info.name)
        } else {
            &info.name
        }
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
