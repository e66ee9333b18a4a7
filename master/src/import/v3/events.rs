//! Event Mode and early return in FMI 3.0 Co-Simulation, behind the
//! importer's one step.
//!
//! The importer steps on a fixed grid and knows nothing of events. An FMU
//! that declares `hasEventMode` is instantiated with event mode, and with
//! early return when it also declares `mightReturnEarlyFromDoStep` and
//! variable steps; its events are then handled here, inside the step the
//! importer asked for, with the inputs the importer set (held over the
//! step, as a sampled input is):
//!
//! - when fmi3DoStep returns early, at `lastSuccessfulTime` inside the
//!   step, the event it reports is handled there and the step goes on
//!   from that time to the end of the step the importer asked for (the
//!   remaining length computed as fmpy computes it, the step's end less
//!   the time reached, so both make the same calls);
//! - an event (`eventHandlingNeeded`) is handled in Event Mode:
//!   fmi3EnterEventMode, fmi3UpdateDiscreteStates until no further update
//!   is needed (at most [`MAX_EVENT_ITERATIONS`]), fmi3EnterStepMode;
//! - with event mode, initialisation ends in Event Mode (FMI 3.0), so the
//!   same iteration follows fmi3ExitInitializationMode;
//! - a request to terminate, from fmi3DoStep or an update, ends the run
//!   normally at the time reached, as FMI 2.0's fmi2Discard with
//!   fmi2Terminated does.
//!
//! Only the communication points are seen above: the instants of events
//! inside a step are not recorded. `nextEventTime` is not used: in
//! Co-Simulation an FMU announces its events through fmi3DoStep.

use crate::cosim::time_text;
use fmi3::types::*;

use fmi2::types::fmi2Status;

use super::{status, Adapter};

/// The most updates one event may ask for: an iteration that goes on is
/// an error naming the time.
pub(super) const MAX_EVENT_ITERATIONS: usize = 1000;

/// The most early returns within one of the importer's steps.
pub(super) const MAX_EARLY_RETURNS: usize = 100_000;

/// What one fmi3DoStep answered, when the step goes on.
pub(super) struct Stepped {
    /// `eventHandlingNeeded`.
    event: bool,
    /// `earlyReturn`.
    early: bool,
    /// `lastSuccessfulTime`.
    last: f64,
    /// OK or Warning.
    pub(super) status: fmi3Status,
}

impl Adapter {
    /// The calls of one event at time `t`, entered from Step Mode
    /// (`enter`) or already in Event Mode (after initialisation): the
    /// worst status; `terminated` set when the FMU asks to stop.
    pub(super) fn handle_events(&mut self, t: f64, enter: bool) -> fmi3Status {
        self.try_handle_events(t, enter).unwrap_or_else(|s| s)
    }

    /// [`Adapter::handle_events`], with an error as `Err`.
    fn try_handle_events(&mut self, t: f64, enter: bool) -> Result<fmi3Status, fmi3Status> {
        let mut worst = fmi3Status::fmi3OK;
        if enter {
            // SAFETY: a live instance in Step Mode.
            let s = unsafe { (self.f.enter_event_mode)(self.c) };
            worst = self.checked(s, "fmi3EnterEventMode")?;
        }
        let s = self.iterate(t);
        if s.0 > fmi3Status::fmi3Warning.0 {
            return Err(s);
        }
        worst = fmi3Status(worst.0.max(s.0));
        if self.terminated {
            return Ok(worst);
        }
        // SAFETY: a live instance in Event Mode.
        let s = unsafe { (self.f.enter_step_mode)(self.c) };
        Ok(fmi3Status(
            worst.0.max(self.checked(s, "fmi3EnterStepMode")?.0),
        ))
    }

    /// fmi3UpdateDiscreteStates until no further update is needed (at most
    /// [`MAX_EVENT_ITERATIONS`]), in Event Mode at time `t`: the worst
    /// status; `terminated` set when the FMU asks to stop.
    pub(super) fn iterate(&mut self, t: f64) -> fmi3Status {
        let mut worst = fmi3Status::fmi3OK;
        for _ in 0..MAX_EVENT_ITERATIONS {
            let mut flags = [fmi3False; 5];
            let mut next = 0.0;
            let [need, term, nominals, values, defined] = &mut flags;
            // SAFETY: a live instance in Event Mode; valid out-arguments.
            let s = unsafe {
                (self.f.update_discrete_states)(
                    self.c, need, term, nominals, values, defined, &mut next,
                )
            };
            match self.checked(s, "fmi3UpdateDiscreteStates") {
                Ok(s) => worst = fmi3Status(worst.0.max(s.0)),
                Err(s) => return s,
            }
            if flags[1] != fmi3False {
                self.terminated = true;
                self.last_time = t;
                return worst;
            }
            if flags[0] == fmi3False {
                return worst;
            }
        }
        self.refuse(
            "fmi3UpdateDiscreteStates",
            format!(
                "fmi3UpdateDiscreteStates asked for another update {MAX_EVENT_ITERATIONS} times at t = {}: the event iteration does not converge",
                crate::cosim::time_text(t)
            ),
        )
    }

    /// One fmi3DoStep from `now` over `length`, or the answer to give the
    /// importer at once: the failure, an early return this master did not
    /// allow, or a request to terminate (fmi2Discard, `terminated` set).
    /// The last successful time is kept for fmi2GetRealStatus.
    #[inline(always)]
    pub(super) fn do_step_once(
        &mut self,
        now: f64,
        length: f64,
        no_prior: bool,
    ) -> Result<Stepped, fmi2Status> {
        let (mut event, mut terminate, mut early, mut last) =
            (fmi3False, fmi3False, fmi3False, now);
        // SAFETY: a live instance; the four out-arguments are valid.
        let s = unsafe {
            (self.f.do_step)(
                self.c,
                now,
                length,
                no_prior as fmi3Boolean,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        if s.0 > fmi3Status::fmi3Warning.0 {
            self.failed = Some("fmi3DoStep");
            return Err(status(s));
        }
        self.last_time = last;
        let early = early != fmi3False;
        if early && !self.setup.early_return {
            return Err(status(self.refuse(
                "fmi3DoStep",
                format!("fmi3DoStep returned early at t = {}, though this master instantiated it with earlyReturnAllowed false", time_text(last)),
            )));
        }
        if terminate != fmi3False {
            self.terminated = true;
            return Err(fmi2Status::fmi2Discard);
        }
        Ok(Stepped {
            event: event != fmi3False,
            early,
            last,
            status: s,
        })
    }

    /// The importer's step from `t` over `h` with event mode: fmi3DoStep,
    /// with the events and early returns inside it handled.
    #[inline(never)]
    pub(super) fn step_with_events(&mut self, t: f64, h: f64, no_prior: bool) -> fmi2Status {
        if self.terminated {
            // The FMU asked to stop while initialising (Event Mode).
            return fmi2Status::fmi2Discard;
        }
        if self.scheduled {
            return self.scheduled_step(t, h);
        }
        let mut worst = fmi3Status::fmi3OK;
        // A clocked FMU leaves the tick's Event Mode first.
        let on_tick = if self.clocked {
            match self.clocks_before_step(h) {
                Ok(s) => worst = s,
                Err(_) if self.terminated => return fmi2Status::fmi2Discard,
                Err(s) => return status(s),
            }
            self.step_ends_on_tick()
        } else {
            false
        };
        let end = t + h;
        let (mut now, mut length) = (t, h);
        for _ in 0..MAX_EARLY_RETURNS {
            let Stepped {
                event,
                early,
                last,
                status: s,
            } = match self.do_step_once(now, length, no_prior) {
                Ok(stepped) => stepped,
                Err(answer) => return answer,
            };
            worst = fmi3Status(worst.0.max(s.0));
            let reached = if early { last } else { end };
            if early && !(last > now && last <= end) {
                return status(self.refuse(
                    "fmi3DoStep",
                    format!(
                        "fmi3DoStep returned early at t = {}, outside the step it was asked for ({} to {})",
                        time_text(last),
                        time_text(now),
                        time_text(end)
                    ),
                ));
            }
            // An event at the end of a step that ends on a tick is the
            // tick's: handled with it, once the importer set its inputs.
            let tick = on_tick && (!early || last >= end);
            if self.event_mode && event && !tick {
                let s = self.handle_events(reached, true);
                if s.0 > fmi3Status::fmi3Warning.0 {
                    return status(s);
                }
                worst = fmi3Status(worst.0.max(s.0));
                if self.terminated {
                    return fmi2Status::fmi2Discard;
                }
            }
            if !early || last >= end {
                if self.clocked {
                    if let Err(s) = self.clocks_after_step() {
                        return status(s);
                    }
                }
                return status(worst);
            }
            now = last;
            length = end - last;
        }
        status(self.refuse(
            "fmi3DoStep",
            format!(
                "fmi3DoStep returned early {MAX_EARLY_RETURNS} times in the step from t = {} over {}",
                time_text(t),
                time_text(h)
            ),
        ))
    }
}
