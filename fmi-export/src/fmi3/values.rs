//! FMI 3.0 value access: getters and setters for the thirteen value
//! types, Binary and Clock.
//!
//! FMI 3.0 has one value reference space; `fmi3::refs` maps it onto the
//! table's reference per base type (Float64 are Reals, Int32 Integers,
//! Int64 Enumerations), and [`fmi3::refs::TIME`] is the independent
//! variable, readable as a Float64 and never settable. A matrix of ours
//! is one array (`fmi3::arrays`): its reference takes all its values,
//! row-major, and `nValues` must be the number of values the references
//! take (a scalar's one, an array's its elements). A type our
//! models do not use (Float32, the other integer widths, Binary, Clock)
//! has no references: any reference is refused by name.

use ::fmi3::refs;
use ::fmi3::types::*;
use fmi2::description::BaseType;

use super::with;
use crate::instance::Instance;
use crate::model::Model;
use crate::values::{not_nan, string_given, Access, Target};

/// The access of a type whose references map to `base` (and with
/// `time`, the independent variable).
#[inline]
fn typed(
    type_name: &'static str,
    base: BaseType,
    time: bool,
    enumeration: Option<bool>,
) -> Access<impl Fn(u32) -> Option<u32>, impl Fn(u32) -> u32> {
    // A reference of this type is one shift and one comparison away from
    // its FMI 2.0 reference (`refs::from_fmi3` spelled out for one type).
    let tag = refs::tag(base);
    Access {
        type_name,
        base,
        find: move |r| (r >> refs::SHIFT == tag).then_some(r & refs::MAX_FMI2),
        known: |r| r & refs::MAX_FMI2,
        time: time.then_some(refs::TIME),
        enumeration,
        arrays: true,
    }
}

/// The access of a type no variable of ours has.
#[inline]
fn none(type_name: &'static str) -> Access<impl Fn(u32) -> Option<u32>, impl Fn(u32) -> u32> {
    Access {
        type_name,
        // Never consulted: `find` accepts nothing.
        base: BaseType::Real,
        find: |_| None,
        known: |r| r,
        time: None,
        enumeration: None,
        arrays: true,
    }
}

/// The FMI 2.0 reference of a variable target.
#[inline]
fn vr(t: Target) -> u32 {
    match t {
        Target::Var(_, r) => r,
        _ => 0,
    }
}

/// The shared body of the getters.
///
/// # Safety
/// `vrs` has `nvr` entries and `out` `nv` when non-zero; `c` is null or a live instance
/// of this layer's.
#[allow(clippy::too_many_arguments)]
#[inline]
unsafe fn get<M: Model, T, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
    c: fmi3Instance,
    function: &'static str,
    access: Access<F, G>,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    out: *mut T,
    nv: usize,
    read: impl FnMut(&mut Instance<M>, Target) -> T,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |inst| {
            inst.get(function, access, vrs, nvr, out, nv, read)
        })
    }
}

/// The shared body of the setters.
///
/// # Safety
/// `vrs` has `nvr` entries and `values` `nv` when non-zero; `c` is null or a live instance
/// of this layer's.
#[allow(clippy::too_many_arguments)]
#[inline]
unsafe fn set<M: Model, T: Copy, F: Fn(u32) -> Option<u32>, G: Fn(u32) -> u32>(
    c: fmi3Instance,
    function: &'static str,
    access: Access<F, G>,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    nv: usize,
    check: impl Fn(T) -> Result<(), String>,
    write: impl FnMut(&mut M, u32, T),
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |inst| {
            inst.set(function, access, vrs, nvr, values, nv, check, write)
        })
    }
}

/// `fmi3GetFloat64`: Reals, and `time`.
///
/// # Safety
/// `vrs` has `nvr` entries and `out` `nv` when non-zero; `c` is null
/// or a live instance of this layer's.
pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    out: *mut fmi3Float64,
    nv: usize,
) -> fmi3Status {
    let access = typed("Float64", BaseType::Real, true, None);
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, _, _, _>(
            c,
            "fmi3GetFloat64",
            access,
            vrs,
            nvr,
            out,
            nv,
            |i, t| match t {
                Target::Time => i.time,
                t => i.model.get_real(vr(t)),
            },
        )
    }
}

/// `fmi3SetFloat64`.
///
/// # Safety
/// `vrs` has `nvr` entries and `values` `nv` when non-zero; `c` is
/// null or a live instance of this layer's.
pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    nv: usize,
) -> fmi3Status {
    let access = typed("Float64", BaseType::Real, true, None);
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, _, _, _>(
            c,
            "fmi3SetFloat64",
            access,
            vrs,
            nvr,
            values,
            nv,
            not_nan,
            |m, r, x| m.set_real(r, x),
        )
    }
}

/// `fmi3GetInt32`: Integers.
///
/// # Safety
/// `vrs` has `nvr` entries and `out` `nv` when non-zero; `c` is null
/// or a live instance of this layer's.
pub unsafe fn get_int32<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    out: *mut fmi3Int32,
    nv: usize,
) -> fmi3Status {
    let access = typed("Int32", BaseType::Integer, false, Some(false));
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, _, _, _>(c, "fmi3GetInt32", access, vrs, nvr, out, nv, |i, t| {
            i.model.get_integer(vr(t))
        })
    }
}

/// `fmi3SetInt32`.
///
/// # Safety
/// `vrs` has `nvr` entries and `values` `nv` when non-zero; `c` is
/// null or a live instance of this layer's.
pub unsafe fn set_int32<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    nv: usize,
) -> fmi3Status {
    let access = typed("Int32", BaseType::Integer, false, Some(false));
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, _, _, _>(
            c,
            "fmi3SetInt32",
            access,
            vrs,
            nvr,
            values,
            nv,
            |_| Ok(()),
            |m, r, x| m.set_integer(r, x),
        )
    }
}

/// `fmi3GetInt64`: Enumerations (FMI 3.0 reads them as Int64).
///
/// # Safety
/// `vrs` has `nvr` entries and `out` `nv` when non-zero; `c` is null
/// or a live instance of this layer's.
pub unsafe fn get_int64<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    out: *mut fmi3Int64,
    nv: usize,
) -> fmi3Status {
    let access = typed("Int64", BaseType::Integer, false, Some(true));
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, _, _, _>(c, "fmi3GetInt64", access, vrs, nvr, out, nv, |i, t| {
            i64::from(i.model.get_integer(vr(t)))
        })
    }
}

/// `fmi3SetInt64`: an Enumeration's item, which the model holds as a
/// 32-bit integer (FMI 2.0's Enumeration), so a value outside that range
/// is refused.
///
/// # Safety
/// `vrs` has `nvr` entries and `values` `nv` when non-zero; `c` is
/// null or a live instance of this layer's.
pub unsafe fn set_int64<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int64,
    nv: usize,
) -> fmi3Status {
    let access = typed("Int64", BaseType::Integer, false, Some(true));
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, _, _, _>(
            c,
            "fmi3SetInt64",
            access,
            vrs,
            nvr,
            values,
            nv,
            |x| {
                i32::try_from(x).map(|_| ()).map_err(|_| {
                    format!(
                        "would be set to {x}, outside the 32-bit range of the enumeration's items"
                    )
                })
            },
            |m, r, x| m.set_integer(r, x as i32),
        )
    }
}

/// `fmi3GetBoolean`.
///
/// # Safety
/// `vrs` has `nvr` entries and `out` `nv` when non-zero; `c` is null
/// or a live instance of this layer's.
pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    out: *mut fmi3Boolean,
    nv: usize,
) -> fmi3Status {
    let access = typed("Boolean", BaseType::Boolean, false, None);
    // SAFETY: forwarded contract.
    unsafe {
        get::<M, _, _, _>(c, "fmi3GetBoolean", access, vrs, nvr, out, nv, |i, t| {
            if i.model.get_boolean(vr(t)) {
                fmi3True
            } else {
                fmi3False
            }
        })
    }
}

/// `fmi3SetBoolean`: any non-zero byte is true, as C's `bool` reads it.
///
/// # Safety
/// `vrs` has `nvr` entries and `values` `nv` when non-zero; `c` is
/// null or a live instance of this layer's.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    nv: usize,
) -> fmi3Status {
    let access = typed("Boolean", BaseType::Boolean, false, None);
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, _, _, _>(
            c,
            "fmi3SetBoolean",
            access,
            vrs,
            nvr,
            values,
            nv,
            |_| Ok(()),
            |m, r, x| m.set_boolean(r, x != fmi3False),
        )
    }
}

/// `fmi3GetString`: the strings stay valid until the next call on this
/// instance.
///
/// # Safety
/// `vrs` has `nvr` entries and `out` `nv` when non-zero; `c` is null
/// or a live instance of this layer's.
pub unsafe fn get_string<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    out: *mut fmi3String,
    nv: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetString";
    let access = typed("String", BaseType::String, false, None);
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.strings.clear();
            inst.get(F, access, vrs, nvr, out, nv, |i, t| {
                let s = i.model.get_string(vr(t));
                i.keep_string(s)
            })
        })
    }
}

/// `fmi3SetString`.
///
/// # Safety
/// `vrs` has `nvr` entries and `values` `nv` when non-zero, each string
/// null or NUL-terminated; `c` is null or a live instance of this layer's.
pub unsafe fn set_string<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3String,
    nv: usize,
) -> fmi3Status {
    let access = typed("String", BaseType::String, false, None);
    // SAFETY: forwarded contract; strings are checked non-null before use.
    unsafe {
        set::<M, _, _, _>(
            c,
            "fmi3SetString",
            access,
            vrs,
            nvr,
            values,
            nv,
            string_given,
            |m, r, s| m.set_string(r, crate::instance::c_str(s).unwrap_or("")),
        )
    }
}

/// A getter of a type our models have no variable of (Float32, Int8,
/// UInt8, Int16, UInt16, UInt32, UInt64): every reference is unknown.
///
/// # Safety
/// `vrs` has `nvr` entries and `out` `nv` when non-zero; `c` is null
/// or a live instance of this layer's.
pub unsafe fn get_none<M: Model, T>(
    c: fmi3Instance,
    function: &'static str,
    type_name: &'static str,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    out: *mut T,
    nv: usize,
) -> fmi3Status {
    // SAFETY: forwarded contract; `read` is never reached, since no
    // reference resolves.
    unsafe {
        get::<M, T, _, _>(c, function, none(type_name), vrs, nvr, out, nv, |_, _| {
            unreachable!("no {type_name} variable resolves")
        })
    }
}

/// A setter of a type our models have no variable of.
///
/// # Safety
/// `vrs` has `nvr` entries and `values` `nv` when non-zero; `c` is
/// null or a live instance of this layer's.
pub unsafe fn set_none<M: Model, T: Copy>(
    c: fmi3Instance,
    function: &'static str,
    type_name: &'static str,
    vrs: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    nv: usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        set::<M, T, _, _>(
            c,
            function,
            none(type_name),
            vrs,
            nvr,
            values,
            nv,
            |_| Ok(()),
            |_, _, _| {},
        )
    }
}
