//! FMI 2.0 Co-Simulation: the step, and the status functions FMI 3.0
//! dropped.

use fmi2::types::*;

use super::with;
use crate::instance::{Instance, Phase, Status};
use crate::model::Model;
use crate::parts::LOG_WARNING;

/// `fmi2DoStep`.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
#[inline]
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, "fmi2DoStep", |inst| inst.do_step("fmi2DoStep", t, h)) }
}

/// The functions this framework does not provide: log and return
/// fmi2Error.
///
/// # Safety
/// `c` is null or a live instance of this layer's.
pub unsafe fn unsupported<M: Model>(c: fmi2Component, function: &str, why: &str) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |inst| {
            inst.error(&format!("{function} is not supported: {why}"))
        })
    }
}

/// `fmi2GetStatus` and friends: only the real status (last successful
/// time) and the boolean one (terminated: never) are available.
///
/// # Safety
/// `out` is valid for one write; `c` is null or a live instance of this layer's.
pub unsafe fn get_status<M: Model, T>(
    c: fmi2Component,
    function: &str,
    kind: fmi2StatusKind,
    out: *mut T,
    value: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, function, |inst| {
            // FMI 2.0 (4.2.3): the statuses are those of a slave that has
            // been stepped: after initialisation, or terminated or failed.
            if let Err(s) = inst.require(
                function,
                &[Phase::StepComplete, Phase::Terminated, Phase::Error],
            ) {
                return s;
            }
            if out.is_null() {
                return inst.error(&format!("{function}: value is NULL"));
            }
            match value(inst, kind) {
                Some(v) => {
                    // SAFETY: non-null and valid for one write by contract.
                    out.write(v);
                    Status::Ok
                }
                None => {
                    inst.log(
                        Status::Discard,
                        LOG_WARNING,
                        &format!(
                            "{function}: status kind {} is not available (steps are synchronous)",
                            kind.0
                        ),
                    );
                    Status::Discard
                }
            }
        })
    }
}

/// The value of `fmi2GetRealStatus`.
pub fn real_status<M: Model>(inst: &Instance<M>, kind: fmi2StatusKind) -> Option<f64> {
    (kind == fmi2StatusKind::fmi2LastSuccessfulTime).then_some(inst.time)
}

/// The value of `fmi2GetBooleanStatus`.
pub fn boolean_status<M: Model>(_inst: &Instance<M>, kind: fmi2StatusKind) -> Option<fmi2Boolean> {
    (kind == fmi2StatusKind::fmi2Terminated).then_some(fmi2False)
}
