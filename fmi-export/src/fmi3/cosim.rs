//! FMI 3.0 Co-Simulation: fmi3DoStep with its out-arguments, and the two
//! functions of capabilities our FMUs do not declare.

use ::fmi3::types::*;

use super::with;
use crate::instance::Status;
use crate::model::Model;

/// `fmi3DoStep`. Our steps never need event handling, never ask to
/// terminate and never return early, so a completed step answers false
/// three times and the step's end as the last successful time; a refused
/// or failed step writes nothing.
///
/// # Safety
/// The four out-pointers are valid for one write each; `c` is null or a live instance
/// of this layer's.
#[allow(clippy::too_many_arguments)]
#[inline]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return inst.error(&format!(
                    "{F}: eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL"
                ));
            }
            let status = inst.do_step(F, t, h);
            if status == Status::Ok {
                // SAFETY: non-null and valid for one write each by contract.
                event_handling_needed.write(fmi3False);
                terminate_simulation.write(fmi3False);
                early_return.write(fmi3False);
                last_successful_time.write(inst.time);
            }
            status
        })
    }
}

/// `fmi3EnterStepMode`: only an instance in event mode enters step mode,
/// and our Co-Simulation has none.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn enter_step_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3EnterStepMode";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if inst.model_exchange {
                return inst.error(&format!(
                    "{F} is a Co-Simulation function, but the instance was created for Model Exchange"
                ));
            }
            inst.error(&format!("{F}: this instance has no event mode to leave (the FMU declares hasEventMode false, so fmi3ExitInitializationMode enters step mode)"))
        })
    }
}
