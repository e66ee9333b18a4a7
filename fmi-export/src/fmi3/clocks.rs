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
            if n == 0 {
                return Status::Ok;
            }
            if vrs.is_null() || values.is_null() {
                return inst.error(&format!(
                    "{F}: valueReferences or values is NULL with nValueReferences = {n}"
                ));
            }
            // SAFETY: `n` entries each by the contract.
            let (vrs, values) = (
                std::slice::from_raw_parts(vrs, n),
                std::slice::from_raw_parts(values, n),
            );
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
            if n == 0 {
                return Status::Ok;
            }
            if vrs.is_null() || values.is_null() {
                return inst.error(&format!(
                    "{F}: valueReferences or values is NULL with nValueReferences = {n}"
                ));
            }
            // SAFETY: `n` entries each by the contract.
            let vrs = std::slice::from_raw_parts(vrs, n);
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
