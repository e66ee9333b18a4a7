//! The Co-Simulation step and status functions.

use super::*;

/// `fmi2DoStep`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2DoStep", |inst| {
            // An ME instance never reaches StepComplete, so the common path
            // pays for one phase check; the refusal says which interface.
            if inst.phase != Phase::StepComplete {
                if inst.model_exchange {
                    return inst.error(
                        "fmi2DoStep is a Co-Simulation function, but the instance was created for Model Exchange",
                    );
                }
                return inst.refuse("fmi2DoStep", &[Phase::StepComplete]);
            }
            if !(h.is_finite() && h > 0.0) {
                return inst.error(&format!(
                    "fmi2DoStep: communicationStepSize {h} must be positive and finite"
                ));
            }
            // Communication points are compared with a tolerance relative to
            // the time scale: masters accumulate t in floating point.
            let tol = 1e-9 * inst.time.abs().max(h).max(1.0);
            if !t.is_finite() || (t - inst.time).abs() > tol {
                return inst.error(&format!(
                    "fmi2DoStep: currentCommunicationPoint {t} does not match the FMU's time {}",
                    inst.time
                ));
            }
            // `step_limit` is the stop time plus a relative 1e-9 (infinite
            // when none was defined): one comparison per step.
            if t + h > inst.step_limit {
                return inst.past_stop(t, h);
            }
            if inst.debug_logging {
                inst.log(
                    fmi2Status::fmi2OK,
                    LOG_CALLS,
                    &format!("fmi2DoStep: t = {t}, h = {h}"),
                );
            }
            match inst.model.do_step(t, h) {
                Ok(()) => {
                    inst.time = t + h;
                    fmi2Status::fmi2OK
                }
                Err(e) => {
                    inst.phase = Phase::Error;
                    inst.error(&format!("fmi2DoStep at t = {t}: {e}"))
                }
            }
        })
    }
}

impl<M: Model> Instance<M> {
    /// The refusal of a step past the stop time, out of the hot path.
    #[cold]
    fn past_stop(&self, t: f64, h: f64) -> fmi2Status {
        let stop = self.stop_time.unwrap_or(f64::INFINITY);
        self.error(&format!(
            "fmi2DoStep: the step from {t} by {h} ends at {}, past the stop time {stop} given to fmi2SetupExperiment",
            t + h
        ))
    }
}

/// The functions this framework does not provide: log and return fmi2Error.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn unsupported<M: Model>(c: fmi2Component, function: &str, why: &str) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            inst.error(&format!("{function} is not supported: {why}"))
        })
    }
}

/// `fmi2GetStatus` and friends: only the real status (last successful
/// time) and the boolean one (terminated: never) are available.
///
/// # Safety
/// `out` is valid for one write; see `with_instance` (the private guard every export goes through).
pub unsafe fn get_status<M: Model, T>(
    c: fmi2Component,
    function: &str,
    kind: fmi2StatusKind,
    out: *mut T,
    value: impl FnOnce(&Instance<M>, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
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
                    fmi2Status::fmi2OK
                }
                None => {
                    inst.log(
                        fmi2Status::fmi2Discard,
                        LOG_WARNING,
                        &format!(
                            "{function}: status kind {} is not available (steps are synchronous)",
                            kind.0
                        ),
                    );
                    fmi2Status::fmi2Discard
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
