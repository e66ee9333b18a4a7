//! FMI 3.0 clocks: fmi3SetClock and fmi3GetClock over the neutral clock
//! calls (`crate::clocks`), and the answer of the interval and shift
//! functions, which our constant clocks do not need.

use ::fmi3::types::*;

use super::with;
use crate::instance::Status;
use crate::model::Model;

/// Why the interval and shift functions refuse: our clocks are constant
/// (their intervals and shifts are in the description, and FMI 3.0 lets
/// an importer neither set nor need to read them), or there are none.
pub const CONSTANT_CLOCKS: &str = "the FMU's clocks, if it has any, are constant: their intervals and shifts are the description's intervalDecimal and shiftDecimal";

/// The `n` references of a clock call, or the status to answer it with
/// at once (OK for none, the error of a NULL array).
///
/// # Safety
/// `vrs` has `n` entries when `n > 0` and it is not null.
unsafe fn references<'a, M: Model>(
    inst: &crate::Instance<M>,
    function: &str,
    vrs: *const fmi3ValueReference,
    n: usize,
    values_null: bool,
) -> Result<&'a [u32], Status> {
    if n == 0 {
        return Err(Status::Ok);
    }
    if vrs.is_null() || values_null {
        return Err(inst.error(&format!(
            "{function}: valueReferences or values is NULL with nValueReferences = {n}"
        )));
    }
    // SAFETY: `n` entries by the contract.
    Ok(unsafe { std::slice::from_raw_parts(vrs, n) })
}

/// `fmi3SetClock`.
///
/// # Safety
/// `vrs` and `values` have `n` entries when `n > 0`; `c` is null or a
/// live instance of this layer's.
pub unsafe fn set_clock<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    n: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    const F: &str = "fmi3SetClock";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            let vrs = match references(inst, F, vrs, n, values.is_null()) {
                Ok(v) => v,
                Err(s) => return s,
            };
            // SAFETY: `n` entries by the contract.
            let values = std::slice::from_raw_parts(values, n);
            let on: Vec<bool> = values.iter().map(|&v| v != fmi3ClockInactive).collect();
            inst.set_clocks(F, vrs, &on)
        })
    }
}

/// `fmi3GetClock`.
///
/// # Safety
/// `vrs` and `values` have `n` entries when `n > 0`; `c` is null or a
/// live instance of this layer's.
pub unsafe fn get_clock<M: Model>(
    c: fmi3Instance,
    vrs: *const fmi3ValueReference,
    n: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    const F: &str = "fmi3GetClock";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            let vrs = match references(inst, F, vrs, n, values.is_null()) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let mut on = vec![false; n];
            let s = inst.get_clocks(F, vrs, &mut on);
            if s == Status::Ok {
                for (k, v) in on.into_iter().enumerate() {
                    // SAFETY: `k < n` writable entries by the contract.
                    values.add(k).write(if v {
                        fmi3ClockActive
                    } else {
                        fmi3ClockInactive
                    });
                }
            }
            s
        })
    }
}
