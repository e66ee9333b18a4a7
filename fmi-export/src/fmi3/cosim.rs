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
            // Four tests and branches, each refusal out of line and naming
            // its argument: with one shared refusal the compiler packed the
            // pointers into vector registers, 20 instructions a step for a
            // test that a correct master never fails.
            if event_handling_needed.is_null() {
                return null_out_argument(inst, "eventHandlingNeeded");
            }
            if terminate_simulation.is_null() {
                return null_out_argument(inst, "terminateSimulation");
            }
            if early_return.is_null() {
                return null_out_argument(inst, "earlyReturn");
            }
            if last_successful_time.is_null() {
                return null_out_argument(inst, "lastSuccessfulTime");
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

/// The refusal of fmi3DoStep with a null out-argument, out of the hot path.
#[cold]
#[inline(never)]
fn null_out_argument<M: Model>(inst: &mut crate::instance::Instance<M>, name: &str) -> Status {
    inst.error(&format!(
        "fmi3DoStep: the out-argument {name} is NULL (fmi3DoStep writes all four of eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime)"
    ))
}

/// `fmi3EnterStepMode`: an instance that runs its clocks in Event Mode
/// leaves it; any other has no event mode to leave.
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
            if inst.clocked_cs() {
                return inst.enter_step_mode(F);
            }
            inst.error(&format!("{F}: this instance has no event mode to leave (the FMU declares hasEventMode false, or it was instantiated without eventModeUsed, so fmi3ExitInitializationMode enters step mode)"))
        })
    }
}
