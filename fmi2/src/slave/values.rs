//! Value access: the four getters and four setters. Every value
//! reference is looked up, and for setters every value checked, before
//! the first is applied, so a rejected call leaves the instance as it was.

use super::*;

const GET_PHASES: [Phase; 6] = [
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// Shared body of the four getters.
///
/// # Safety
/// `vr` and `out` have `n` entries when `n > 0`; see `with_instance` (the private guard every export goes through).
unsafe fn get<M: Model, T>(
    c: fmi2Component,
    function: &str,
    base: BaseType,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut T,
    mut read: impl FnMut(&mut Instance<M>, u32) -> T,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            if let Err(s) = inst.require(function, &GET_PHASES) {
                return s;
            }
            if n == 0 {
                return fmi2Status::fmi2OK;
            }
            if vr.is_null() || out.is_null() {
                return inst.error(&format!("{function}: vr or value is NULL with nvr = {n}"));
            }
            // SAFETY: both arrays have `n` entries by the contract.
            let vrs = std::slice::from_raw_parts(vr, n);
            for &r in vrs {
                if let Err(s) = inst.lookup(function, base, r) {
                    return s;
                }
            }
            for (i, &r) in vrs.iter().enumerate() {
                let v = read(inst, r);
                // SAFETY: `i < n` and `out` has `n` writable entries.
                out.add(i).write(v);
            }
            fmi2Status::fmi2OK
        })
    }
}

/// Shared body of the four setters: every reference and value is checked
/// before the first is applied.
///
/// # Safety
/// `vr` and `values` have `n` entries when `n > 0`; see `with_instance` (the private guard every export goes through).
#[allow(clippy::too_many_arguments)]
unsafe fn set<M: Model, T: Copy>(
    c: fmi2Component,
    function: &str,
    base: BaseType,
    vr: *const fmi2ValueReference,
    n: usize,
    values: *const T,
    check: impl Fn(T) -> Result<(), String>,
    mut write: impl FnMut(&mut M, u32, T),
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            if matches!(inst.phase, Phase::Terminated | Phase::Error) {
                return inst.error(&format!(
                    "{function} is not allowed in state '{}'",
                    inst.phase.name()
                ));
            }
            if n == 0 {
                return fmi2Status::fmi2OK;
            }
            if vr.is_null() || values.is_null() {
                return inst.error(&format!("{function}: vr or value is NULL with nvr = {n}"));
            }
            // SAFETY: both arrays have `n` entries by the contract.
            let (vrs, vals) = (
                std::slice::from_raw_parts(vr, n),
                std::slice::from_raw_parts(values, n),
            );
            for (&r, &v) in vrs.iter().zip(vals) {
                let info = match inst.lookup(function, base, r) {
                    Ok(i) => i,
                    Err(s) => return s,
                };
                if !info.settable(inst.phase) {
                    let why = match (info.causality, info.variability) {
                        (Causality::Parameter, Variability::Fixed) => "it is a fixed parameter, settable only before fmi2ExitInitializationMode".to_string(),
                        (Causality::Output, _) | (Causality::Local, _) | (Causality::CalculatedParameter, _) => {
                            format!("its causality is {}, which the master cannot set", info.causality.as_str())
                        }
                        _ => format!("its causality {} and variability {} do not allow it", info.causality.as_str(), info.variability.as_str()),
                    };
                    return inst.error(&format!(
                        "{function}: cannot set '{}' in state '{}': {why}",
                        info.name,
                        inst.phase.name()
                    ));
                }
                if let Err(e) = check(v) {
                    return inst
                        .error(&format!("{function}: '{}' {e}; nothing was set", info.name));
                }
            }
            for (&r, &v) in vrs.iter().zip(vals) {
                write(&mut inst.model, r, v);
            }
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2GetReal`.
///
/// # Safety
/// See `get`.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, f64>(c, "fmi2GetReal", BaseType::Real, vr, n, out, |i, r| {
            i.model.get_real(r)
        })
    }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// See `get`.
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, i32>(
            c,
            "fmi2GetInteger",
            BaseType::Integer,
            vr,
            n,
            out,
            |i, r| i.model.get_integer(r),
        )
    }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// See `get`.
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, fmi2Boolean>(
            c,
            "fmi2GetBoolean",
            BaseType::Boolean,
            vr,
            n,
            out,
            |i, r| {
                if i.model.get_boolean(r) {
                    fmi2True
                } else {
                    fmi2False
                }
            },
        )
    }
}

/// `fmi2GetString`: the strings stay valid until the next call on this
/// instance.
///
/// # Safety
/// See `get`.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2GetString", |inst| {
            inst.strings.clear();
            fmi2Status::fmi2OK
        });
        get::<M, fmi2String>(c, "fmi2GetString", BaseType::String, vr, n, out, |i, r| {
            let s = CString::new(i.model.get_string(r).replace('\0', " ")).unwrap_or_default();
            i.strings.push(s);
            i.strings
                .last()
                .map(|s| s.as_ptr())
                .unwrap_or(std::ptr::null())
        })
    }
}

/// NaN is no value and is refused; an infinity is a legal fmi2Real and is
/// passed on (the model's arithmetic then carries it, as IEEE does).
fn not_nan(v: f64) -> Result<(), String> {
    if v.is_nan() {
        Err("would be set to NaN, which is not a number".to_string())
    } else {
        Ok(())
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// See `set`.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, f64>(
            c,
            "fmi2SetReal",
            BaseType::Real,
            vr,
            n,
            v,
            not_nan,
            |m, r, x| m.set_real(r, x),
        )
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// See `set`.
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, i32>(
            c,
            "fmi2SetInteger",
            BaseType::Integer,
            vr,
            n,
            v,
            |_| Ok(()),
            |m, r, x| m.set_integer(r, x),
        )
    }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// See `set`.
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, fmi2Boolean>(
            c,
            "fmi2SetBoolean",
            BaseType::Boolean,
            vr,
            n,
            v,
            |_| Ok(()),
            |m, r, x| m.set_boolean(r, x != fmi2False),
        )
    }
}

/// `fmi2SetString`.
///
/// # Safety
/// See `set`; every string is null or NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded contract; strings are checked non-null before use.
    unsafe {
        set::<M, fmi2String>(
            c,
            "fmi2SetString",
            BaseType::String,
            vr,
            n,
            v,
            |s| {
                if s.is_null() {
                    Err("would be set from a NULL string".to_string())
                } else {
                    Ok(())
                }
            },
            |m, r, s| m.set_string(r, c_str(s).unwrap_or("")),
        )
    }
}
