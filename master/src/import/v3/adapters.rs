//! The adapters of value access: the importer's FMI 2.0-shaped getters
//! and setters over an FMI 3.0 binary.
//!
//! A call whose references are all Float64, Int32, Boolean or String
//! scalars is forwarded as it is (`nValues` one per reference); any other
//! goes through `values.rs` (FMI 3.0's other types and arrays), and a
//! clocked FMU's through `clocks.rs` first (a read settles the tick, a
//! set holds clocked inputs between ticks). The Real and Integer bodies
//! are also the importer's direct calls (`*_direct`), without the
//! table's indirect call.

use std::ffi::CStr;

use fmi2::description::access::Class;
use fmi2::types::*;
use fmi3::types::*;

use super::clocks::ClockedCall;
use super::{adapter, status, values, Adapter};

/// The `n` entries at `p` (none when `n` is 0, whatever `p` is).
///
/// # Safety
/// `p` points at `n` readable entries when `n` is not 0.
pub(super) unsafe fn entries<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        // SAFETY: by the contract.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// The `n` writable entries at `p`.
///
/// # Safety
/// `p` points at `n` writable entries when `n` is not 0.
pub(super) unsafe fn entries_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if n == 0 || p.is_null() {
        &mut []
    } else {
        // SAFETY: by the contract.
        unsafe { std::slice::from_raw_parts_mut(p, n) }
    }
}

/// A getter or setter: forwarded unchanged (`nValues` the number of
/// references) when no scalar of the call is another type's or an array
/// element; through [`values`] otherwise, out of line, so that the direct
/// call saves no registers and sets up no frame.
///
/// `$name` is the adapter in the FMI 2.0 table; `$direct` the same body,
/// always inlined, which the importer's [`Instance`](crate::import::Instance)
/// calls for the Reals (the calls a run makes most) without the table's
/// indirect call.
macro_rules! values {
    ($name:ident, $direct:ident, $field:ident, $ptr:ty, $class:expr, $typed:path, $slice:ident) => {
        pub(super) unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            v: $ptr,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { $direct(c, vr, n, v) }
        }

        /// The adapter's body.
        ///
        /// # Safety
        /// As for the adapters: `c` is a live component made by
        /// [`instantiate`](fn@super::instantiate); `vr` and `v` have `n` entries.
        #[inline(always)]
        pub(in crate::import) unsafe fn $direct(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            v: $ptr,
        ) -> fmi2Status {
            // SAFETY: see the adapters' contract.
            let a = unsafe { adapter(c) };
            // SAFETY: `vr` has `n` entries by the FMI 2.0 contract.
            let refs = unsafe { entries(vr, n) };
            if !a.clocked && a.setup.access.direct($class, refs) {
                // SAFETY: `vr` and `v` have `n` entries by the FMI 2.0
                // contract.
                return status(unsafe { (a.f.$field)(a.c, vr, n, v, n) });
            }
            /// The typed path, and a clocked FMU's, out of line.
            ///
            /// # Safety
            /// `v` has `n` entries.
            #[inline(never)]
            unsafe fn typed(a: &mut Adapter, refs: &[u32], v: $ptr, n: usize) -> fmi2Status {
                if a.clocked {
                    // SAFETY: as above.
                    let forward = |a: &mut Adapter, vr: *const u32, v: $ptr, n: usize| {
                        // SAFETY: `vr` and `v` have `n` entries (the
                        // caller's, or a part of them it copied).
                        unsafe { (a.f.$field)(a.c, vr, n, v, n) }
                    };
                    // SAFETY: as above.
                    if let Some(answer) = unsafe { v.before(a, refs, n, forward) } {
                        return status(answer);
                    }
                    if a.setup.access.direct($class, refs) {
                        // SAFETY: as above.
                        return status(unsafe { (a.f.$field)(a.c, refs.as_ptr(), n, v, n) });
                    }
                }
                // SAFETY: as above.
                let values = unsafe { $slice(v, n) };
                status($typed(a, refs, values))
            }
            // SAFETY: as above.
            unsafe { typed(a, refs, v, n) }
        }
    };
}

values!(
    get_real,
    get_real_direct,
    get_float64,
    *mut fmi2Real,
    Class::Real,
    values::get_real,
    entries_mut
);
values!(
    set_real,
    set_real_direct,
    set_float64,
    *const fmi2Real,
    Class::Real,
    values::set_real,
    entries
);
values!(
    get_integer,
    get_integer_direct,
    get_int32,
    *mut fmi2Integer,
    Class::Integer,
    values::get_integer,
    entries_mut
);
values!(
    set_integer,
    set_integer_direct,
    set_int32,
    *const fmi2Integer,
    Class::Integer,
    values::set_integer,
    entries
);

pub(super) unsafe extern "C" fn get_string(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    if a.clocked {
        if let Some(s) = a.settle_for_read() {
            return status(s);
        }
    }
    // SAFETY: `vr` has `n` entries by the FMI 2.0 contract.
    let refs = unsafe { entries(vr, n) };
    if a.setup.access.direct(Class::String, refs) {
        // SAFETY: `vr` and `v` have `n` entries by the FMI 2.0 contract.
        return status(unsafe { (a.f.get_string)(a.c, vr, n, v, n) });
    }
    // SAFETY: as above.
    let out = unsafe { entries_mut(v, n) };
    let (s, texts) = values::get_string(a, refs);
    // The texts stay with the adapter until its next String get, as an
    // FMU's own strings stay until its next call.
    a.texts = texts;
    for (o, t) in out.iter_mut().zip(&a.texts) {
        *o = t.as_ptr();
    }
    status(s)
}

pub(super) unsafe extern "C" fn set_string(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2String,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    // SAFETY: `vr` has `n` entries by the FMI 2.0 contract.
    let refs = unsafe { entries(vr, n) };
    if a.setup.access.direct(Class::String, refs) {
        // SAFETY: `vr` and `v` have `n` entries by the FMI 2.0 contract.
        return status(unsafe { (a.f.set_string)(a.c, vr, n, v, n) });
    }
    // SAFETY: as above; the importer passes NUL-terminated strings (never
    // null: it makes them from Rust strings).
    let ptrs = unsafe { entries(v, n) };
    let texts: Vec<&CStr> = ptrs
        .iter()
        .map(|p| {
            if p.is_null() {
                c""
            } else {
                // SAFETY: as above.
                unsafe { CStr::from_ptr(*p) }
            }
        })
        .collect();
    status(values::set_string(a, refs, &texts))
}

pub(super) unsafe extern "C" fn get_boolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    if a.clocked {
        if let Some(s) = a.settle_for_read() {
            return status(s);
        }
    }
    // SAFETY: `vr` and `v` have `n` entries by the FMI 2.0 contract.
    let (refs, out) = unsafe { (entries(vr, n), entries_mut(v, n)) };
    let mut flags = vec![false; n];
    let s = if !a.setup.access.direct(Class::Boolean, refs) {
        values::get_boolean(a, refs, &mut flags)
    } else {
        let mut bytes = vec![fmi3False; n];
        // SAFETY: `vr` has `n` entries, `bytes` too.
        let s = unsafe { (a.f.get_boolean)(a.c, vr, n, bytes.as_mut_ptr(), n) };
        for (f, b) in flags.iter_mut().zip(&bytes) {
            *f = *b != fmi3False;
        }
        s
    };
    for (o, f) in out.iter_mut().zip(&flags) {
        *o = fmi2Boolean::from(*f);
    }
    status(s)
}

pub(super) unsafe extern "C" fn set_boolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    v: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: see the adapters' contract.
    let a = unsafe { adapter(c) };
    // SAFETY: `vr` and `v` have `n` entries by the FMI 2.0 contract.
    let (refs, given) = unsafe { (entries(vr, n), entries(v, n)) };
    if !a.setup.access.direct(Class::Boolean, refs) {
        let flags: Vec<bool> = given.iter().map(|b| *b != fmi2False).collect();
        return status(values::set_boolean(a, refs, &flags));
    }
    let bytes: Vec<fmi3Boolean> = given
        .iter()
        .map(|b| (*b != fmi2False) as fmi3Boolean)
        .collect();
    if a.clocked {
        let forward = |a: &mut Adapter, vr: *const u32, v: *const fmi3Boolean, n: usize| {
            // SAFETY: `vr` and `v` have `n` entries (a part of the
            // caller's, copied).
            unsafe { (a.f.set_boolean)(a.c, vr, n, v, n) }
        };
        // SAFETY: `bytes` has `n` entries.
        if let Some(answer) = unsafe { bytes.as_ptr().before(a, refs, n, forward) } {
            return status(answer);
        }
    }
    // SAFETY: `vr` has `n` entries, `bytes` too.
    status(unsafe { (a.f.set_boolean)(a.c, vr, n, bytes.as_ptr(), n) })
}
