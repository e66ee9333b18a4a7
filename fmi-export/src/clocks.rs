//! FMI 3.0 clocks as an instance keeps them: which input clocks the
//! importer has activated at the current instant, and the rules of
//! Co-Simulation in Event Mode (FMI 3.0, sections 2.3.3 and 4.2.2).
//!
//! A model with clocks counts ticks as it does without them; what
//! changes with `eventModeUsed` is who runs an instant. Without event
//! mode, the model's step runs every instant it passes (the FMI 2.0
//! behaviour, and what a master that ignores clocks gets). With it, the
//! importer runs each instant at the tick: it enters Event Mode, activates
//! the clocks that tick (`fmi3SetClock`, refused for a clock that does
//! not tick now), sets the clocked inputs (refused for an input none of
//! whose clocks is active), and calls `fmi3UpdateDiscreteStates`, which
//! runs the instant through [`Model::update_clocks`] and deactivates the
//! clocks. A step that would pass an instant not run so is refused,
//! naming the clock ([`Model::refuse_step`]), and changes nothing.
//!
//! No clock is found by comparing float times: the model answers whether
//! a clock ticks now from its integer tick counters
//! ([`Model::clock_due`]).

use fmi2::description::{Causality, ModelDescription};

use crate::instance::{Instance, Phase, Status};
use crate::model::Model;
use crate::parts::LOG_CALLS;

/// At most this many clocks: an instance keeps the active ones as bits.
pub const MAX_CLOCKS: usize = 64;

/// One clock of the description.
#[derive(Debug, Clone)]
pub(crate) struct ClockInfo {
    pub(crate) vr: u32,
    pub(crate) name: String,
    pub(crate) input: bool,
    /// The interval and shift, s, for messages.
    pub(crate) interval: Option<f64>,
    pub(crate) shift: f64,
}

/// The clocks of an instance.
#[derive(Debug, Clone, Default)]
pub(crate) struct InstanceClocks {
    pub(crate) clocks: Vec<ClockInfo>,
    /// The importer runs the clocks in Event Mode (`eventModeUsed`).
    pub(crate) used: bool,
    /// Bit `k`: clock `k` is active at the current instant.
    pub(crate) active: u64,
}

impl InstanceClocks {
    /// The clocks of `d` (the first [`MAX_CLOCKS`]: our FMUs'
    /// configurations refuse more).
    pub(crate) fn of(d: &ModelDescription) -> Self {
        InstanceClocks {
            clocks: d
                .clocks
                .clocks
                .iter()
                .take(MAX_CLOCKS)
                .map(|c| ClockInfo {
                    vr: c.value_reference,
                    name: c.name.clone(),
                    input: c.causality == Causality::Input,
                    interval: c.timing.interval(),
                    shift: c.timing.shift(),
                })
                .collect(),
            used: false,
            active: 0,
        }
    }

    /// The position of the clock with reference `vr`.
    pub(crate) fn index(&self, vr: u32) -> Option<usize> {
        self.clocks.iter().position(|c| c.vr == vr)
    }

    /// The clocks' bits of the clocked variables of `d`, per scalar
    /// (empty, and nothing allocated, for a description without clocked
    /// variables: every scalar's bits are then 0).
    pub(crate) fn masks(&self, d: &ModelDescription) -> Vec<u64> {
        if d.clocks.clocked.is_empty() {
            return Vec::new();
        }
        let mut masks = vec![0u64; d.model_variables.len()];
        for c in &d.clocks.clocked {
            let bits = c
                .clocks
                .iter()
                .filter_map(|&vr| self.index(vr))
                .fold(0u64, |m, k| m | 1 << k);
            for m in &mut masks[c.range(d.model_variables.len())] {
                *m |= bits;
            }
        }
        masks
    }

    /// The active clocks, one flag per clock (the first `len` of the
    /// array).
    fn flags(&self) -> ([bool; MAX_CLOCKS], usize) {
        let mut flags = [false; MAX_CLOCKS];
        for (k, f) in flags.iter_mut().enumerate().take(self.clocks.len()) {
            *f = self.active & (1 << k) != 0;
        }
        (flags, self.clocks.len())
    }

    /// The names of the clocks in `mask`, for messages.
    pub(crate) fn names(&self, mask: u64) -> String {
        let names: Vec<String> = self
            .clocks
            .iter()
            .enumerate()
            .filter(|(k, _)| mask & (1 << k) != 0)
            .map(|(_, c)| format!("'{}'", c.name))
            .collect();
        match names.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
            _ => names.join(""),
        }
    }
}

impl<M: Model> Instance<M> {
    /// Whether this is a Co-Simulation instance whose importer runs the
    /// clocks in Event Mode.
    #[inline]
    pub(crate) fn clocked_cs(&self) -> bool {
        self.clocks.used && !self.model_exchange
    }

    /// The refusal of a clock call outside Co-Simulation's Event Mode.
    fn require_clock_event(&self, function: &str) -> Result<(), Status> {
        if self.scheduled {
            return Err(self.error(&format!(
                "{function}: in Scheduled Execution a clock is not set: its partition is run by fmi3ActivateModelPartition"
            )));
        }
        if !self.clocked_cs() {
            return Err(self.error(&format!(
                "{function}: this instance runs no clocks (it was instantiated without eventModeUsed, so its steps run every tick themselves)"
            )));
        }
        self.require(function, &[Phase::EventMode])
    }

    /// The clock `vr` names, or the error naming the reference.
    fn clock(&self, function: &str, vr: u32) -> Result<usize, Status> {
        self.clocks.index(vr).ok_or_else(|| {
            self.error(&format!(
                "{function}: unknown value reference {vr} for a Clock variable"
            ))
        })
    }

    /// `fmi3SetClock`: each clock checked (an input clock, ticking now
    /// when activated) before any is changed.
    pub(crate) fn set_clocks(&mut self, function: &str, vrs: &[u32], on: &[bool]) -> Status {
        if let Err(s) = self.require_clock_event(function) {
            return s;
        }
        let mut active = self.clocks.active;
        for (&vr, &on) in vrs.iter().zip(on) {
            let k = match self.clock(function, vr) {
                Ok(k) => k,
                Err(s) => return s,
            };
            let c = &self.clocks.clocks[k];
            if !c.input {
                return self.error(&format!(
                    "{function}: the clock '{}' is not an input clock: the FMU activates it",
                    c.name
                ));
            }
            if on && !self.model.clock_due(k) {
                let ticks = match c.interval {
                    Some(i) => format!(
                        "it ticks every {} s from {} s",
                        fmi2::time_text(i),
                        fmi2::time_text(self.start_time + c.shift)
                    ),
                    None => "its instant here has run".to_string(),
                };
                return self.error(&format!(
                    "{function}: the clock '{}' does not tick at t = {} s, or its instant there has run: {ticks}",
                    c.name,
                    fmi2::time_text(self.time)
                ));
            }
            if on {
                active |= 1 << k;
            } else {
                active &= !(1 << k);
            }
        }
        self.clocks.active = active;
        if self.debug_logging {
            self.log(
                Status::Ok,
                LOG_CALLS,
                &format!(
                    "{function}: active at t = {} s: {}",
                    fmi2::time_text(self.time),
                    self.clocks.names(active)
                ),
            );
        }
        Status::Ok
    }

    /// `fmi3GetClock`: whether each clock is active now.
    pub(crate) fn get_clocks(&mut self, function: &str, vrs: &[u32], out: &mut [bool]) -> Status {
        if let Err(s) = self.require(function, &crate::values::GET_PHASES) {
            return s;
        }
        let mut ks = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            match self.clock(function, vr) {
                Ok(k) => ks.push(k),
                Err(s) => return s,
            }
        }
        for (o, k) in out.iter_mut().zip(ks) {
            *o = self.clocks.active & (1 << k) != 0;
        }
        Status::Ok
    }

    /// `fmi3UpdateDiscreteStates` in Co-Simulation's Event Mode: the
    /// model runs the instant of the active clocks, which are then
    /// deactivated. A refusal (the model's) changes nothing.
    pub(crate) fn update_clocks(&mut self, function: &str) -> Status {
        if let Err(s) = self.require_clock_event(function) {
            return s;
        }
        if self.clocks.active == 0 {
            return Status::Ok;
        }
        let (active, n) = self.clocks.flags();
        if let Err(e) = self.model.update_clocks(&active[..n]) {
            return self.error(&format!(
                "{function} at t = {} s: {e}",
                fmi2::time_text(self.time)
            ));
        }
        self.clocks.active = 0;
        Status::Ok
    }

    /// `fmi3EnterEventMode` in Co-Simulation with event mode: from Step
    /// Mode, at the current communication point.
    pub(crate) fn enter_cs_event_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.require(function, &[Phase::StepComplete]) {
            return s;
        }
        self.phase = Phase::EventMode;
        Status::Ok
    }

    /// `fmi3EnterStepMode`: from Event Mode; clocks still active are
    /// deactivated (their instant has not run, and the next step says
    /// so).
    pub(crate) fn enter_step_mode(&mut self, function: &str) -> Status {
        if let Err(s) = self.require(function, &[Phase::EventMode]) {
            return s;
        }
        self.clocks.active = 0;
        self.phase = Phase::StepComplete;
        Status::Ok
    }

    /// The refusal of a set of a clocked input none of whose clocks is
    /// active, when the importer runs the clocks.
    #[cold]
    pub(crate) fn clocked_refusal(&self, function: &str, name: &str, mask: u64) -> String {
        let phase = if self.phase == Phase::EventMode {
            "none of its clocks is active"
        } else {
            "the FMU is not in Event Mode"
        };
        format!(
            "{function}: cannot set '{name}' at t = {} s: it is clocked by {}, and {phase} (with eventModeUsed a clocked input is set at its clock's tick, after fmi3SetClock)",
            fmi2::time_text(self.time),
            self.clocks.names(mask)
        )
    }
}

/// For a model's [`Model::refuse_step`]: the refusal of the step from
/// `t` by `h`, when `found` is the first instant in it that the importer
/// did not run, as its clock's number (among `names`) and its tick
/// (ticks of `tick` s from `start`).
pub fn missed_instant(
    names: &[String],
    found: Option<(usize, u64)>,
    (start, tick): (f64, f64),
    t: f64,
    h: f64,
) -> Option<String> {
    let (k, at) = found?;
    let name = names.get(k).map_or("?", String::as_str);
    Some(missed_tick(name, start + at as f64 * tick, t, h))
}

/// The error text of a step that would pass an instant of `clock` at
/// `at` (s) which the importer did not run in Event Mode.
fn missed_tick(clock: &str, at: f64, t: f64, h: f64) -> String {
    if at <= t {
        format!(
            "the clock '{clock}' ticks at t = {} s and its instant has not run: with eventModeUsed the importer activates it in Event Mode (fmi3SetClock, then fmi3UpdateDiscreteStates) before the step",
            fmi2::time_text(at)
        )
    } else {
        format!(
            "the step from t = {} s to {} s passes the tick of the clock '{clock}' at t = {} s: with eventModeUsed each tick is a communication point, handled in Event Mode",
            fmi2::time_text(t),
            fmi2::time_text(t + h),
            fmi2::time_text(at)
        )
    }
}
