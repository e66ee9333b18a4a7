//! Model Exchange as both standards share it: the calls an integrator
//! makes, over the same instance, variable table and logging as
//! Co-Simulation.
//!
//! The state machine adds two phases: leaving initialisation puts a Model
//! Exchange instance in event mode, and entering continuous-time mode and
//! event mode moves between the two. Our models have no events and no
//! event indicators, so the event iteration ends at once. Every length and
//! value is checked before anything is applied: `nx` must be the number of
//! states, states must be finite, and time may not go back before the
//! last event (an integrator may revisit times inside the steps it
//! completed, to locate an event or interpolate).

use crate::instance::{Instance, Phase, Status};
use crate::model::Model;

pub(crate) const CT: [Phase; 1] = [Phase::ContinuousTimeMode];
pub(crate) const EVENT: [Phase; 1] = [Phase::EventMode];
pub(crate) const EVENT_OR_CT: [Phase; 2] = [Phase::EventMode, Phase::ContinuousTimeMode];
/// Where FMI 2.0 lets the derivatives be read: not in Initialization
/// Mode.
pub(crate) const DERIVATIVES_FMI2: [Phase; 4] = [
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];
/// Where FMI 2.0 lets the nominals be read: from instantiation on, but
/// not in Initialization Mode.
pub(crate) const NOMINALS_FMI2: [Phase; 5] = [
    Phase::Instantiated,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];
/// Where states and event indicators may be read (and, in FMI 3.0,
/// derivatives and nominals).
pub(crate) const READ: [Phase; 5] = [
    Phase::InitializationMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

impl<M: Model> Instance<M> {
    /// The Model Exchange preamble: an ME instance in one of `allowed`.
    pub(crate) fn require_me(&self, function: &str, allowed: &[Phase]) -> Result<(), Status> {
        if !self.model_exchange {
            return Err(self.error(&format!(
                "{function} is a Model Exchange function, but the instance was created for {}",
                self.interface_name()
            )));
        }
        self.require(function, allowed)
    }

    /// Checks `nx` (or `ni`) against the number of states (or event
    /// indicators).
    pub(crate) fn check_nx(
        &self,
        function: &str,
        what: &str,
        n: usize,
        want: usize,
    ) -> Result<(), Status> {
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

    /// Enters event mode.
    pub(crate) fn enter_event_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.require_me(function, &EVENT_OR_CT) {
            return s;
        }
        self.phase = Phase::EventMode;
        self.accepted_time = self.time;
        self.iteration_pending = true;
        Status::Ok
    }

    /// Enters continuous-time mode.
    pub(crate) fn enter_continuous_time_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.require_me(function, &EVENT) {
            return s;
        }
        if self.iteration_pending {
            let iterate = match self.std {
                crate::instance::Standard::Fmi2 => "fmi2NewDiscreteStates",
                crate::instance::Standard::Fmi3 => "fmi3UpdateDiscreteStates",
            };
            return self.error(&format!(
                "{function}: the event iteration is not complete: call {iterate} until it needs no more"
            ));
        }
        self.phase = Phase::ContinuousTimeMode;
        Status::Ok
    }

    /// An integrator step ended at the current time: the time is
    /// accepted, and the two answers (enter event mode, terminate) are
    /// `no`, the standard's false: our models have no events.
    ///
    /// # Safety
    /// Each out-pointer is null or valid for one write.
    pub(crate) unsafe fn completed_integrator_step<B: Copy>(
        &mut self,
        function: &str,
        enter_event_mode: *mut B,
        terminate_simulation: *mut B,
        no: B,
    ) -> Status {
        if let Err(s) = self.require_me(function, &CT) {
            return s;
        }
        if enter_event_mode.is_null() || terminate_simulation.is_null() {
            return self.error(&format!(
                "{function}: enterEventMode or terminateSimulation is NULL"
            ));
        }
        // SAFETY: non-null and valid for one write each by contract.
        unsafe {
            enter_event_mode.write(no);
            terminate_simulation.write(no);
        }
        Status::Ok
    }

    /// Sets the time.
    pub(crate) fn set_time(&mut self, function: &str, t: f64) -> Status {
        if let Err(s) = self.require_me(function, &EVENT_OR_CT) {
            return s;
        }
        if !t.is_finite() {
            return self.error(&format!("{function}: time {t} is not finite"));
        }
        // An integrator may go back inside a completed step (to locate an
        // event, or to give values between its steps), never before the
        // last event: the discrete state is that event's.
        if t < self.accepted_time {
            return self.error(&format!(
                "{function}: time {t} goes back before {}, the last event",
                self.accepted_time
            ));
        }
        // A time past the stop time is accepted: fmpy's CVode evaluates the
        // derivatives up to one internal step past it before it
        // interpolates back, and a refusal would end such runs. Results
        // past the stop time are what nobody asks for, not what the FMU
        // computes wrongly.
        self.time = t;
        self.model.set_time(t);
        Status::Ok
    }

    /// Sets the continuous states.
    ///
    /// # Safety
    /// `x` has `nx` readable entries, or is null.
    pub(crate) unsafe fn set_continuous_states(
        &mut self,
        function: &str,
        x: *const f64,
        nx: usize,
    ) -> Status {
        if let Err(s) = self.require_me(function, &CT) {
            return s;
        }
        if let Err(s) = self.check_nx(function, "nx", nx, self.model.continuous_states()) {
            return s;
        }
        if nx == 0 {
            return Status::Ok;
        }
        if x.is_null() {
            return self.error(&format!("{function}: x is NULL with nx = {nx}"));
        }
        // SAFETY: `nx` readable entries by contract.
        let xs = unsafe { std::slice::from_raw_parts(x, nx) };
        if let Some(i) = xs.iter().position(|v| !v.is_finite()) {
            return self.error(&format!(
                "{function}: the continuous state at index {i} would be set to {}, which is not finite; nothing was set",
                xs[i]
            ));
        }
        self.model.set_continuous_states(xs);
        Status::Ok
    }

    /// The shared body of the calls that write `n` reals (states,
    /// derivatives, nominals, event indicators): `what` names the count.
    ///
    /// # Safety
    /// `out` has `n` writable entries, or is null.
    #[allow(clippy::too_many_arguments)]
    pub(crate) unsafe fn get_reals(
        &self,
        function: &str,
        allowed: &[Phase],
        what: &str,
        out: *mut f64,
        n: usize,
        count: impl Fn(&M) -> usize,
        fill: impl Fn(&M, &mut [f64]),
    ) -> Status {
        if let Err(s) = self.require_me(function, allowed) {
            return s;
        }
        if let Err(s) = self.check_nx(function, what, n, count(&self.model)) {
            return s;
        }
        if n == 0 {
            return Status::Ok;
        }
        if out.is_null() {
            return self.error(&format!("{function}: the array is NULL with {what} = {n}"));
        }
        // SAFETY: `n` writable entries by contract.
        fill(&self.model, unsafe {
            std::slice::from_raw_parts_mut(out, n)
        });
        Status::Ok
    }
}

/// Where the counts of states and event indicators may be read: FMI 3.0
/// allows it in every phase but the fatal one.
pub(crate) const READ_COUNT: [Phase; 6] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];
