//! FMI 2.0 Model Exchange: the ten functions an integrator calls, over the
//! neutral calls of [`crate::me`].

use fmi2::types::*;

use super::with;
use crate::instance::Status;
use crate::me::EVENT;
use crate::model::Model;

/// `fmi2EnterEventMode`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterEventMode";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.enter_event_mode(F)) }
}

/// `fmi2NewDiscreteStates`: no discrete states, no time events.
///
/// # Safety
/// `info` is valid for one write; `c` is null or a live instance of this layer's.
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if let Err(s) = inst.require_me(F, &EVENT) {
                return s;
            }
            if info.is_null() {
                return inst.error(&format!("{F}: fmi2eventInfo is NULL"));
            }
            // SAFETY: non-null and valid for one write by contract.
            info.write(fmi2EventInfo::default());
            // Our models have no discrete states: none is needed after
            // this call, so Continuous-Time Mode may follow.
            inst.iteration_pending = false;
            Status::Ok
        })
    }
}

/// `fmi2EnterContinuousTimeMode`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterContinuousTimeMode";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.enter_continuous_time_mode(F)) }
}

/// `fmi2CompletedIntegratorStep`: never asks for an event or to stop.
///
/// # Safety
/// The two out-pointers are valid for one write; `c` is null or a live instance of this layer's.
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.completed_integrator_step(F, enter_event_mode, terminate_simulation, fmi2False)
        })
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn set_time<M: Model>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    const F: &str = "fmi2SetTime";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.set_time(F, t)) }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// `x` has `nx` entries; `c` is null or a live instance of this layer's.
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.set_continuous_states(F, x, nx)) }
}

/// `fmi2GetDerivatives`.
///
/// # Safety
/// `dx` has `nx` writable entries; `c` is null or a live instance of this layer's.
pub unsafe fn get_derivatives<M: Model>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    const F: &str = "fmi2GetDerivatives";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get_reals(
                F,
                &crate::me::DERIVATIVES_FMI2,
                "nx",
                dx,
                nx,
                M::continuous_states,
                M::get_derivatives,
            )
        })
    }
}

/// `fmi2GetContinuousStates`.
///
/// # Safety
/// See [`get_derivatives`].
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    const F: &str = "fmi2GetContinuousStates";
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

/// `fmi2GetNominalsOfContinuousStates`: 1 for every state (no scaling is
/// known better than the integrator's own).
///
/// # Safety
/// See [`get_derivatives`].
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    const F: &str = "fmi2GetNominalsOfContinuousStates";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get_reals(
                F,
                &crate::me::NOMINALS_FMI2,
                "nx",
                x,
                nx,
                M::continuous_states,
                |_, out| out.fill(1.0),
            )
        })
    }
}

/// `fmi2GetEventIndicators`: our models have none.
///
/// # Safety
/// See [`get_derivatives`].
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    const F: &str = "fmi2GetEventIndicators";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            inst.get_reals(F, &crate::me::READ, "ni", z, ni, |_| 0, |_, _| {})
        })
    }
}
