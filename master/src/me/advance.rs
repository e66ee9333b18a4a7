//! One communication step of a Model Exchange FMU: solver steps, each
//! followed by `fmi2CompletedIntegratorStep` and the event indicators,
//! and the events they reveal handled in time order.

use ode::{Rhs, Solver};

use super::{Event, EventKind, Integrator, MeError, Outcome, Pending, EVENTS_LISTED};
use super::{MAX_EVENTS_AT_ONE_INSTANT, MAX_STEPS_PER_COMMUNICATION_STEP};
use crate::cosim::time_text;
use crate::import::{CallError, Instance};

/// The FMU as the solver's right-hand side: time and states set, the
/// derivatives read and checked.
pub(super) struct Derivatives<'a> {
    pub(super) inst: &'a mut Instance,
    pub(super) names: &'a [String],
}

impl Rhs for Derivatives<'_> {
    type Error = MeError;

    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), MeError> {
        place(self.inst, t, x)?;
        if !x.is_empty() {
            self.inst.get_derivatives(dx)?;
        }
        if let Some((i, v)) = dx.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(MeError::Failed(format!(
                "the state derivative '{}' is {v} at t = {}",
                self.names.get(i).map_or("?", |s| s.as_str()),
                time_text(t)
            )));
        }
        Ok(())
    }
}

/// The FMU at time `t` with the continuous states `x` (an FMU without
/// states is given only the time).
pub(super) fn place(inst: &mut Instance, t: f64, x: &[f64]) -> Result<(), CallError> {
    inst.set_time(t)?;
    if !x.is_empty() {
        inst.set_continuous_states(x)?;
    }
    Ok(())
}

/// A solver failure as the runner reports it.
fn solver_error(e: ode::Error<MeError>) -> MeError {
    match e {
        ode::Error::Rhs(e) => e,
        other => MeError::Failed(other.to_string()),
    }
}

/// Whether an event indicator changed its domain (`z > 0` against
/// `z <= 0`, as FMI defines a state event).
pub(super) fn crossed(a: f64, b: f64) -> bool {
    (a > 0.0) != (b > 0.0)
}

impl Integrator {
    /// Takes the FMU from communication point `t` to `t + h` (its inputs,
    /// set at `t`, held). At the end the FMU's time is `t + h` and its
    /// states are the solution there, so its outputs can be read; or the
    /// FMU asked to terminate, at the time returned.
    pub fn advance(&mut self, inst: &mut Instance, t: f64, h: f64) -> Result<Outcome, MeError> {
        if let Some(te) = self.terminated {
            return Ok(Outcome::Terminated(te));
        }
        let mut target = t + h;
        // The run's stop time, when `t + h` rounds to a neighbour of it.
        if let Some(stop) = self.horizon {
            if (target - stop).abs() <= 4.0 * f64::EPSILON * stop.abs() {
                target = stop;
            }
        }
        let mut solver = match self.solver.take() {
            Some(mut s) => {
                if self.held_inputs {
                    s.refresh(&mut self.rhs(inst)).map_err(solver_error)?;
                }
                s
            }
            None => self.start_solver(inst, t, &self.x_work, self.step_limit(t, target))?,
        };
        let r = self.advance_with(inst, &mut solver, t, target);
        self.solver = Some(solver);
        r
    }

    /// A solver from states `x` at `t`, at the runner's method and
    /// tolerances, evaluating no later than `limit`.
    fn start_solver(
        &self,
        inst: &mut Instance,
        t: f64,
        x: &[f64],
        limit: f64,
    ) -> Result<Solver, MeError> {
        let tol = self.tolerances()?;
        Solver::new(self.options.method, tol, t, x, limit, &mut self.rhs(inst))
            .map_err(solver_error)
    }

    /// The right-hand side over `inst`.
    fn rhs<'a>(&'a self, inst: &'a mut Instance) -> Derivatives<'a> {
        Derivatives {
            inst,
            names: &self.derivative_names,
        }
    }

    /// The latest time a step from `now` may reach on its way to
    /// `target`: the target itself when inputs are set there, the next
    /// time event, the horizon.
    fn step_limit(&self, now: f64, target: f64) -> f64 {
        let mut limit = if self.held_inputs {
            target
        } else {
            self.horizon.unwrap_or(target).max(target)
        };
        if let Some(te) = self.next_time_event.filter(|te| *te > now) {
            limit = limit.min(te);
        }
        limit
    }

    fn advance_with(
        &mut self,
        inst: &mut Instance,
        solver: &mut Solver,
        t: f64,
        target: f64,
    ) -> Result<Outcome, MeError> {
        let n = self.states();
        // At a point where the inputs were set (or the solver began), an
        // indicator may already have changed its domain: an event here.
        if solver.t() == t && solver.last_step().is_none() {
            self.x_work.copy_from_slice(solver.x());
            place(inst, t, &self.x_work)?;
            if !self.z.is_empty() {
                inst.get_event_indicators(&mut self.z_work)?;
                let now = self
                    .z
                    .iter()
                    .zip(&self.z_work)
                    .any(|(a, b)| crossed(*a, *b));
                std::mem::swap(&mut self.z, &mut self.z_work);
                if now {
                    let x = self.x_work.clone();
                    self.handle_event(inst, solver, t, &x, EventKind::State, target)?;
                }
            }
            if self.next_time_event.is_some_and(|te| te <= t) && self.terminated.is_none() {
                let x = solver.x().to_vec();
                self.handle_event(inst, solver, t, &x, EventKind::Time, target)?;
            }
            if let Some(te) = self.terminated {
                return Ok(Outcome::Terminated(te));
            }
        }
        let mut steps = 0u64;
        loop {
            if let Some(p) = self.pending.take() {
                if p.time <= target {
                    self.handle_event(inst, solver, p.time, &p.states, p.kind, target)?;
                    if let Some(te) = self.terminated {
                        return Ok(Outcome::Terminated(te));
                    }
                    continue;
                }
                self.pending = Some(p);
                self.output_at(inst, solver, target)?;
                return Ok(Outcome::Reached);
            }
            if solver.t() >= target {
                self.output_at(inst, solver, target)?;
                return Ok(Outcome::Reached);
            }
            steps += 1;
            if steps > MAX_STEPS_PER_COMMUNICATION_STEP {
                return Err(MeError::Failed(format!(
                    "more than {MAX_STEPS_PER_COMMUNICATION_STEP} solver steps from t = {} to {} ({} reached, last step {:e} s): the model is too stiff for {} (try rosenbrock23) or the tolerance {:e} too tight",
                    time_text(t),
                    time_text(target),
                    time_text(solver.t()),
                    solver.last_step().map_or(0.0, |(a, b)| b - a),
                    self.options.method.name(),
                    self.rtol
                )));
            }
            let limit = self.step_limit(solver.t(), target);
            let step = solver
                .step(&mut self.rhs(inst), limit)
                .map_err(solver_error)?;
            // The FMU at the step's end, told the step is complete.
            place(inst, step.t1, solver.x())?;
            let mut kind = None;
            if self.completed_step_needed {
                let (event, stop) = inst.completed_integrator_step()?;
                if stop {
                    self.terminated = Some(step.t1);
                    self.record(step.t1, EventKind::Step)?;
                    return Ok(Outcome::Terminated(step.t1));
                }
                if event {
                    kind = Some(EventKind::Step);
                }
            }
            let mut te = step.t1;
            if !self.z.is_empty() {
                inst.get_event_indicators(&mut self.z_work)?;
                if let Some(tc) = self.locate(inst, solver, step)? {
                    te = tc;
                    kind = Some(EventKind::State);
                }
            }
            if kind.is_none() && self.next_time_event.is_some_and(|tn| step.t1 >= tn) {
                kind = Some(EventKind::Time);
            }
            let Some(kind) = kind else {
                std::mem::swap(&mut self.z, &mut self.z_work);
                continue;
            };
            let mut x = vec![0.0; n];
            solver.interpolate(te, &mut x);
            if te > target {
                // Past this communication point: its values come first.
                self.pending = Some(Pending {
                    time: te,
                    states: x,
                    kind,
                });
                self.output_at(inst, solver, target)?;
                return Ok(Outcome::Reached);
            }
            self.handle_event(inst, solver, te, &x, kind, target)?;
            if let Some(te) = self.terminated {
                return Ok(Outcome::Terminated(te));
            }
        }
    }

    /// Leaves the FMU at `target` with the solution there (the solver's
    /// own state, or its interpolant when the last step went past).
    fn output_at(
        &mut self,
        inst: &mut Instance,
        solver: &Solver,
        target: f64,
    ) -> Result<(), MeError> {
        solver.interpolate(target, &mut self.x_work);
        Ok(place(inst, target, &self.x_work)?)
    }

    /// An event at `te` with states `x`: Event Mode, the event iteration,
    /// Continuous-Time Mode, the states and indicators read again, the
    /// solver restarted.
    fn handle_event(
        &mut self,
        inst: &mut Instance,
        solver: &mut Solver,
        te: f64,
        x: &[f64],
        kind: EventKind,
        target: f64,
    ) -> Result<(), MeError> {
        place(inst, te, x)?;
        inst.enter_event_mode()?;
        self.record(te, kind)?;
        let changed = self.event_iteration(inst, te)?;
        if self.terminated.is_some() {
            return Ok(());
        }
        inst.enter_continuous_time_mode()?;
        let mut x = x.to_vec();
        if changed && !x.is_empty() {
            inst.get_continuous_states(&mut x)?;
            self.check_states(&x, te)?;
        }
        if !self.z.is_empty() {
            inst.get_event_indicators(&mut self.z)?;
        }
        *solver = self.start_solver(inst, te, &x, self.step_limit(te, target.max(te)))?;
        Ok(())
    }

    /// Lists the event and refuses chattering: more than
    /// [`MAX_EVENTS_AT_ONE_INSTANT`] events in a row, each within
    /// [`Integrator::same_instant`] of the one before (a model that
    /// switches back and forth at one instant, or whose events accumulate
    /// at a Zeno point, as a bouncing ball's do).
    fn record(&mut self, te: f64, kind: EventKind) -> Result<(), MeError> {
        let count = match self.last_event {
            Some((tl, n)) if te - tl <= Self::same_instant(te) => n + 1,
            _ => 1,
        };
        self.last_event = Some((te, count));
        if count > MAX_EVENTS_AT_ONE_INSTANT {
            return Err(MeError::Failed(format!(
                "{count} events in a row, each less than {:e} s after the one before, up to t = {} (the last a {} event): the events chatter or accumulate at one instant",
                Self::same_instant(te),
                time_text(te),
                kind.name()
            )));
        }
        if self.events.len() < EVENTS_LISTED {
            self.events.push(Event { time: te, kind });
        } else {
            self.events_not_listed += 1;
        }
        Ok(())
    }
}
