//! FMI 2.0 value access: the four getters and four setters, each naming
//! its base type (FMI 2.0 gives every base type its own references) and
//! converting `fmi2Boolean` and `fmi2String` at the boundary.

use fmi2::description::BaseType;
use fmi2::types::*;

use super::with;
use crate::instance::c_str;
use crate::model::Model;
use crate::values::{not_nan, string_given, Access, Target};

/// The access of FMI 2.0's getter and setter of `base`: its references
/// are the table's own, Enumerations read beside Integers.
#[inline]
fn access(
    type_name: &'static str,
    base: BaseType,
) -> Access<impl Fn(u32) -> Option<u32>, impl Fn(u32) -> u32> {
    Access {
        type_name,
        base,
        find: Some,
        known: |r| r,
        time: None,
        enumeration: None,
        arrays: false,
    }
}

/// The FMI 2.0 reference behind a target (every FMI 2.0 target is one).
#[inline]
fn vr(t: Target) -> u32 {
    match t {
        Target::Var(_, r) => r,
        _ => 0,
    }
}

/// `fmi2GetReal`.
///
/// # Safety
/// `vr` and `out` have `n` entries when `n > 0`; `c` is null or a live instance of this layer's.
pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetReal";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get(F, access("Real", BaseType::Real), vrs, n, out, n, |i, t| {
                i.model.get_real(vr(t))
            })
        })
    }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// See [`get_real`].
pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetInteger";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get(
                F,
                access("Integer", BaseType::Integer),
                vrs,
                n,
                out,
                n,
                |i, t| i.model.get_integer(vr(t)),
            )
        })
    }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// See [`get_real`].
pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBoolean";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get(
                F,
                access("Boolean", BaseType::Boolean),
                vrs,
                n,
                out,
                n,
                |i, t| {
                    if i.model.get_boolean(vr(t)) {
                        fmi2True
                    } else {
                        fmi2False
                    }
                },
            )
        })
    }
}

/// `fmi2GetString`: the strings stay valid until the next call on this
/// instance.
///
/// # Safety
/// See [`get_real`].
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    out: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.strings.clear();
            inst.get(
                F,
                access("String", BaseType::String),
                vrs,
                n,
                out,
                n,
                |i, t| {
                    let s = i.model.get_string(vr(t));
                    i.keep_string(s)
                },
            )
        })
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// `vr` and `values` have `n` entries when `n > 0`; `c` is null or a live instance of this layer's.
pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetReal";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.set(
                F,
                access("Real", BaseType::Real),
                vrs,
                n,
                v,
                n,
                not_nan,
                |m, r, x| m.set_real(r, x),
            )
        })
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// See [`set_real`].
pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2SetInteger";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.set(
                F,
                access("Integer", BaseType::Integer),
                vrs,
                n,
                v,
                n,
                |_| Ok(()),
                |m, r, x| m.set_integer(r, x),
            )
        })
    }
}

/// `fmi2SetBoolean`.
///
/// # Safety
/// See [`set_real`].
pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2SetBoolean";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.set(
                F,
                access("Boolean", BaseType::Boolean),
                vrs,
                n,
                v,
                n,
                |_| Ok(()),
                |m, r, x| m.set_boolean(r, x != fmi2False),
            )
        })
    }
}

/// `fmi2SetString`.
///
/// # Safety
/// See [`set_real`]; every string is null or NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vrs: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    // SAFETY: forwarded contract; strings are checked non-null before use.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.set(
                F,
                access("String", BaseType::String),
                vrs,
                n,
                v,
                n,
                string_given,
                |m, r, s| m.set_string(r, c_str(s).unwrap_or("")),
            )
        })
    }
}
