//! Model Exchange: the ten functions an integrator calls, over the same
//! instance, variable table and logging as Co-Simulation.
//!
//! The state machine adds two phases to the common ones: fmi2ExitInitializationMode
//! leaves an ME instance in event mode; fmi2EnterContinuousTimeMode and
//! fmi2EnterEventMode move between event mode and continuous-time mode. Our
//! models have no events and no event indicators, so the event iteration
//! ends at once. Every length and value is checked before anything is
//! applied: `nx` must be the number of states, states must be finite, and
//! time may not go back before the last event or completed integrator step
//! (an integrator may revisit times inside its current step, never before
//! it).

use super::*;

const CT: [Phase; 1] = [Phase::ContinuousTimeMode];
const EVENT: [Phase; 1] = [Phase::EventMode];
const EVENT_OR_CT: [Phase; 2] = [Phase::EventMode, Phase::ContinuousTimeMode];
/// Where states, derivatives and nominals may be read.
const READ: [Phase; 5] = [
    Phase::InitializationMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

impl<M: Model> Instance<M> {
    /// The Model Exchange preamble: an ME instance in one of `allowed`.
    fn require_me(&self, function: &str, allowed: &[Phase]) -> Result<(), fmi2Status> {
        if !self.model_exchange {
            return Err(self.error(&format!(
                "{function} is a Model Exchange function, but the instance was created for Co-Simulation"
            )));
        }
        self.require(function, allowed)
    }

    /// Checks `nx` against the number of states.
    fn check_nx(
        &self,
        function: &str,
        what: &str,
        n: usize,
        want: usize,
    ) -> Result<(), fmi2Status> {
        if n == want {
            Ok(())
        } else {
            Err(self.error(&format!(
                "{function}: {what} is {n}, but the model has {want} {}",
                if what == "ni" {
                    "event indicators"
                } else {
                    "continuous states"
                }
            )))
        }
    }
}

/// `fmi2EnterEventMode`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn enter_event_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2EnterEventMode", |inst| {
            if let Err(s) = inst.require_me("fmi2EnterEventMode", &EVENT_OR_CT) {
                return s;
            }
            inst.phase = Phase::EventMode;
            inst.accepted_time = inst.time;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2NewDiscreteStates`: no discrete states, no time events.
///
/// # Safety
/// `info` is valid for one write; see `with_instance` (the private guard every export goes through).
pub unsafe fn new_discrete_states<M: Model>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2NewDiscreteStates", |inst| {
            if let Err(s) = inst.require_me("fmi2NewDiscreteStates", &EVENT) {
                return s;
            }
            if info.is_null() {
                return inst.error("fmi2NewDiscreteStates: fmi2eventInfo is NULL");
            }
            // SAFETY: non-null and valid for one write by contract.
            info.write(fmi2EventInfo::default());
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2EnterContinuousTimeMode`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn enter_continuous_time_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2EnterContinuousTimeMode", |inst| {
            if let Err(s) = inst.require_me("fmi2EnterContinuousTimeMode", &EVENT) {
                return s;
            }
            inst.phase = Phase::ContinuousTimeMode;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2CompletedIntegratorStep`: never asks for an event or to stop.
///
/// # Safety
/// The two out-pointers are valid for one write; see `with_instance` (the private guard every export goes through).
pub unsafe fn completed_integrator_step<M: Model>(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate_simulation: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2CompletedIntegratorStep", |inst| {
            if let Err(s) = inst.require_me("fmi2CompletedIntegratorStep", &CT) {
                return s;
            }
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return inst.error(
                    "fmi2CompletedIntegratorStep: enterEventMode or terminateSimulation is NULL",
                );
            }
            // SAFETY: non-null and valid for one write each by contract.
            enter_event_mode.write(fmi2False);
            terminate_simulation.write(fmi2False);
            inst.accepted_time = inst.time;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// See `with_instance` (the private guard every export goes through).
pub unsafe fn set_time<M: Model>(c: fmi2Component, t: fmi2Real) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SetTime", |inst| {
            if let Err(s) = inst.require_me("fmi2SetTime", &EVENT_OR_CT) {
                return s;
            }
            if !t.is_finite() {
                return inst.error(&format!("fmi2SetTime: time {t} is not finite"));
            }
            if t < inst.accepted_time {
                return inst.error(&format!(
                    "fmi2SetTime: time {t} goes back before {}, the last event or completed integrator step",
                    inst.accepted_time
                ));
            }
            inst.time = t;
            inst.model.set_time(t);
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// `x` has `nx` entries; see `with_instance` (the private guard every export goes through).
pub unsafe fn set_continuous_states<M: Model>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SetContinuousStates", |inst| {
            const F: &str = "fmi2SetContinuousStates";
            if let Err(s) = inst.require_me(F, &CT) {
                return s;
            }
            if let Err(s) = inst.check_nx(F, "nx", nx, inst.model.continuous_states()) {
                return s;
            }
            if nx == 0 {
                return fmi2Status::fmi2OK;
            }
            if x.is_null() {
                return inst.error(&format!("{F}: x is NULL with nx = {nx}"));
            }
            // SAFETY: `nx` readable entries by contract.
            let xs = std::slice::from_raw_parts(x, nx);
            if let Some(i) = xs.iter().position(|v| !v.is_finite()) {
                return inst.error(&format!(
                    "{F}: the continuous state at index {i} would be set to {}, which is not finite; nothing was set",
                    xs[i]
                ));
            }
            inst.model.set_continuous_states(xs);
            fmi2Status::fmi2OK
        })
    }
}

/// The shared body of the four functions that write `n` reals.
///
/// # Safety
/// `out` has `n` writable entries; see `with_instance` (the private guard every export goes through).
unsafe fn get_reals<M: Model>(
    c: fmi2Component,
    function: &'static str,
    what: &str,
    out: *mut fmi2Real,
    n: usize,
    count: impl Fn(&M) -> usize,
    fill: impl Fn(&M, &mut [f64]),
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, function, |inst| {
            if let Err(s) = inst.require_me(function, &READ) {
                return s;
            }
            if let Err(s) = inst.check_nx(function, what, n, count(&inst.model)) {
                return s;
            }
            if n == 0 {
                return fmi2Status::fmi2OK;
            }
            if out.is_null() {
                return inst.error(&format!("{function}: the array is NULL with {what} = {n}"));
            }
            // SAFETY: `n` writable entries by contract.
            fill(&inst.model, std::slice::from_raw_parts_mut(out, n));
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2GetDerivatives`.
///
/// # Safety
/// See `get_reals`.
pub unsafe fn get_derivatives<M: Model>(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_reals::<M>(
            c,
            "fmi2GetDerivatives",
            "nx",
            dx,
            nx,
            M::continuous_states,
            M::get_derivatives,
        )
    }
}

/// `fmi2GetContinuousStates`.
///
/// # Safety
/// See `get_reals`.
pub unsafe fn get_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_reals::<M>(
            c,
            "fmi2GetContinuousStates",
            "nx",
            x,
            nx,
            M::continuous_states,
            M::get_continuous_states,
        )
    }
}

/// `fmi2GetNominalsOfContinuousStates`: 1 for every state (no scaling is
/// known better than the integrator's own).
///
/// # Safety
/// See `get_reals`.
pub unsafe fn get_nominals_of_continuous_states<M: Model>(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_reals::<M>(
            c,
            "fmi2GetNominalsOfContinuousStates",
            "nx",
            x,
            nx,
            M::continuous_states,
            |_, out| out.fill(1.0),
        )
    }
}

/// `fmi2GetEventIndicators`: our models have none.
///
/// # Safety
/// See `get_reals`.
pub unsafe fn get_event_indicators<M: Model>(
    c: fmi2Component,
    z: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_reals::<M>(c, "fmi2GetEventIndicators", "ni", z, ni, |_| 0, |_, _| {}) }
}
