//! FMI 3.0 Model Exchange: the ten functions an integrator calls (FMI
//! 2.0's, renamed, with the counts of states and event indicators added).

use ::fmi3::types::*;

use super::with;
use crate::instance::Status;
use crate::model::Model;

/// `fmi3EnterContinuousTimeMode`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterContinuousTimeMode";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.enter_continuous_time_mode(F)) }
}

/// `fmi3CompletedIntegratorStep`: never asks for an event or to stop.
///
/// # Safety
/// The two out-pointers are valid for one write; `c` is null or a live instance of this layer's.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi3Instance,
    _no_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    const F: &str = "fmi3CompletedIntegratorStep";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.completed_integrator_step(F, enter_event_mode, terminate_simulation, fmi3False)
        })
    }
}

/// `fmi3SetTime`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn set_time<M: Model>(c: fmi3Instance, t: fmi3Float64) -> fmi3Status {
    const F: &str = "fmi3SetTime";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.set_time(F, t)) }
}

/// `fmi3SetContinuousStates`.
///
/// # Safety
/// `x` has `nx` entries; `c` is null or a live instance of this layer's.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi3Instance,
    x: *const fmi3Float64,
    nx: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetContinuousStates";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.set_continuous_states(F, x, nx)) }
}

/// `fmi3GetContinuousStateDerivatives`.
///
/// # Safety
/// `dx` has `nx` writable entries; `c` is null or a live instance of this layer's.
pub unsafe fn get_continuous_state_derivatives<M: Model>(
    c: fmi3Instance,
    dx: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetContinuousStateDerivatives";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get_reals(
                F,
                &crate::me::READ,
                "nx",
                dx,
                nx,
                M::continuous_states,
                M::get_derivatives,
            )
        })
    }
}

/// `fmi3GetContinuousStates`.
///
/// # Safety
/// See [`get_continuous_state_derivatives`].
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi3Instance,
    x: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetContinuousStates";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get_reals(
                F,
                &crate::me::READ,
                "nx",
                x,
                nx,
                M::continuous_states,
                M::get_continuous_states,
            )
        })
    }
}

/// `fmi3GetNominalsOfContinuousStates`: 1 for every state.
///
/// # Safety
/// See [`get_continuous_state_derivatives`].
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi3Instance,
    x: *mut fmi3Float64,
    nx: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetNominalsOfContinuousStates";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get_reals(
                F,
                &crate::me::READ,
                "nx",
                x,
                nx,
                M::continuous_states,
                |_, out| out.fill(1.0),
            )
        })
    }
}

/// `fmi3GetEventIndicators`: our models have none.
///
/// # Safety
/// See [`get_continuous_state_derivatives`].
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi3Instance,
    z: *mut fmi3Float64,
    ni: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetEventIndicators";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get_reals(F, &crate::me::READ, "ni", z, ni, |_| 0, |_, _| {})
        })
    }
}

/// `fmi3GetNumberOfContinuousStates` and
/// `fmi3GetNumberOfEventIndicators`: the count `count` gives.
///
/// # Safety
/// `n` is valid for one write; `c` is null or a live instance of this layer's.
pub unsafe fn get_number<M: Model>(
    c: fmi3Instance,
    function: &'static str,
    n: *mut usize,
    count: impl Fn(&M) -> usize,
) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |inst| {
            if let Err(s) = inst.require_me(function, &crate::me::READ_COUNT) {
                return s;
            }
            if n.is_null() {
                return inst.error(&format!("{function}: the count's pointer is NULL"));
            }
            // SAFETY: non-null and valid for one write by contract.
            n.write(count(&inst.model));
            Status::Ok
        })
    }
}
