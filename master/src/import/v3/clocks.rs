//! FMI 3.0 clocks in Co-Simulation, behind the importer's calls.
//!
//! The importer steps on a fixed grid, sets every input and reads every
//! output at each communication point, and knows nothing of clocks. A
//! clocked FMU's periodic input clocks tick on that grid (the system's
//! step is chosen, or checked, to hold every tick: `cosim::grid`), and
//! this module turns the importer's calls at a tick into FMI 3.0's:
//!
//! - a step that ends on a tick (counted in steps: the clock's interval
//!   and shift are whole numbers of the step, so no tick is found by
//!   comparing times) leaves the FMU in Event Mode with the clocks that
//!   tick there due (fmi3EnterEventMode; after initialisation the FMU is
//!   in Event Mode already, and the clocks with no shift tick there);
//! - the first set of a clocked input, or read, or the next step
//!   activates the due clocks (fmi3SetClock), with the clocked inputs set
//!   since the last tick applied then;
//! - a read, or the next step, after anything was set runs the update
//!   (fmi3UpdateDiscreteStates until it needs no more) and reads the
//!   output clocks (fmi3GetClock, which deactivates them), so the
//!   importer reads the outputs of the tick: a clocked output is a
//!   sample taken at the tick, as the FMI 2.0 converters' direct
//!   feedthrough shows it;
//! - the next step first leaves Event Mode (fmi3EnterStepMode).
//!
//! A clocked input cannot be set while none of its clocks is active (FMI
//! 3.0): between ticks, or at a tick of other clocks only, the value is
//! held here and set at the next tick of one of its clocks, which is what
//! a sampled input means. Clocks this master cannot
//! run (aperiodic input clocks, which only the importer could trigger,
//! countdown and changing output clocks, a periodic clock whose interval
//! the description does not give) are refused when the FMU is opened
//! ([`unsupported`]).

use std::sync::Arc;

use fmi2::description::clocks::IntervalVariability;
use fmi2::description::{Causality, ModelDescription, VariableKind};
use fmi3::types::*;

use super::Adapter;
use crate::cosim::time_text;

/// A periodic input clock as the adapter ticks it.
#[derive(Debug)]
pub(crate) struct InputClock {
    vr: u32,
    name: String,
    interval: f64,
    shift: f64,
    /// Scheduled Execution's order: a lower number first (none: last,
    /// in the description's order).
    priority: Option<u32>,
}

/// What the adapters keep of a clocked FMU's clocks.
#[derive(Debug, Default)]
pub(crate) struct ClockSetup {
    inputs: Vec<InputClock>,
    /// The output clocks' references (triggered clocks).
    outputs: Vec<u32>,
    /// The clocked inputs (Float64, Int32, Boolean scalars) by
    /// reference, each with its clocks' references.
    clocked_inputs: Vec<(u32, Vec<u32>)>,
    /// For references below [`DENSE`], the position of each clocked one
    /// in `clocked_inputs` (`u32::MAX`: not clocked): every set between
    /// ticks looks its references up here, each step.
    positions: Vec<u32>,
}

/// References below this are looked up by index, not searched.
const DENSE: u32 = 4096;

impl ClockSetup {
    /// The clocks of `d`, or `None` when it has none.
    pub(crate) fn of(d: &ModelDescription) -> Option<ClockSetup> {
        if d.clocks.is_empty() {
            return None;
        }
        let mut s = ClockSetup::default();
        for c in &d.clocks.clocks {
            match c.causality {
                Causality::Input => s.inputs.push(InputClock {
                    vr: c.value_reference,
                    name: c.name.clone(),
                    interval: c.timing.interval().unwrap_or(f64::NAN),
                    shift: c.timing.shift(),
                    priority: c.priority,
                }),
                Causality::Output => s.outputs.push(c.value_reference),
                _ => {}
            }
        }
        for c in &d.clocks.clocked {
            for v in &d.model_variables[c.range(d.model_variables.len())] {
                if v.causality == Causality::Input {
                    s.clocked_inputs.push((v.value_reference, c.clocks.clone()));
                }
            }
        }
        s.clocked_inputs.sort_unstable_by_key(|(vr, _)| *vr);
        s.clocked_inputs.dedup_by_key(|(vr, _)| *vr);
        for (p, &(vr, _)) in s.clocked_inputs.iter().enumerate() {
            if vr < DENSE {
                if s.positions.len() <= vr as usize {
                    s.positions.resize(vr as usize + 1, u32::MAX);
                }
                s.positions[vr as usize] = p as u32;
            }
        }
        Some(s)
    }

    /// Each periodic input clock's interval and shift, s, with its name:
    /// the instants the communication grid must hold.
    pub(crate) fn schedules(&self) -> impl Iterator<Item = (&str, f64, f64)> {
        self.inputs
            .iter()
            .map(|c| (c.name.as_str(), c.interval, c.shift))
    }

    /// The position of the clocked input `vr` among them; `None` if it
    /// is not one.
    #[inline]
    fn input_position(&self, vr: u32) -> Option<usize> {
        if vr < DENSE {
            return match self.positions.get(vr as usize) {
                Some(&p) if p != u32::MAX => Some(p as usize),
                _ => None,
            };
        }
        self.clocked_inputs
            .binary_search_by_key(&vr, |(r, _)| *r)
            .ok()
    }
}

/// Why this master cannot run the clocks of `d`, if it cannot.
pub(crate) fn unsupported(d: &ModelDescription) -> Option<String> {
    let clocks = &d.clocks.clocks;
    if clocks.is_empty() {
        return None;
    }
    if !d.co_simulation.as_ref().is_some_and(|c| c.has_event_mode) {
        return Some(format!(
            "the clock '{}' needs Co-Simulation with Event Mode (hasEventMode), which the FMU does not declare: a clock is activated in Event Mode",
            clocks[0].name
        ));
    }
    for c in clocks {
        let what = match c.causality {
            Causality::Input if !c.interval_variability.is_periodic() => format!(
                "the {} input clock '{}' is not supported: its ticks are the importer's to choose, and this master has no rule for them",
                c.interval_variability, c.name
            ),
            Causality::Input if c.timing.interval().is_none() => format!(
                "the {} input clock '{}' gives no interval in the description, and this master does not set clock intervals",
                c.interval_variability, c.name
            ),
            Causality::Output if c.interval_variability != IntervalVariability::Triggered => {
                format!(
                    "the {} output clock '{}' is not supported: this master reads triggered output clocks only",
                    c.interval_variability, c.name
                )
            }
            _ => continue,
        };
        return Some(what);
    }
    // Unclocked arrays and other types take the importer's typed path as
    // in any FMU; a clocked one would need holding and setting by type
    // and element, which this master does not do.
    let clocked = d
        .clocks
        .clocked
        .iter()
        .flat_map(|c| &d.model_variables[c.range(d.model_variables.len())]);
    for v in clocked {
        if let Some(e) = d.access.get(v.value_reference) {
            return Some(format!(
                "the clocked variable '{}' ({}{}) is not supported: this master runs clocks on Float64, Int32, Boolean and String scalars only",
                e.variable,
                e.ty.name(),
                if e.len > 1 { ", an array" } else { "" }
            ));
        }
        if v.causality == Causality::Input && matches!(v.kind, VariableKind::String { .. }) {
            return Some(format!(
                "the clocked String input '{}' is not supported: this master holds clocked Float64, Int32 and Boolean inputs only",
                v.name
            ));
        }
    }
    None
}

/// Why this master cannot run `d`'s clocks as Scheduled Execution's
/// partitions, if it cannot: each input clock must be periodic with its
/// interval given (the ticks are activated on the communication grid),
/// and there may be no output clock (this master has no task to wake on
/// one).
pub(crate) fn unsupported_scheduled(d: &ModelDescription) -> Option<String> {
    for c in &d.clocks.clocks {
        let what = match c.causality {
            Causality::Input if !c.interval_variability.is_periodic() || c.timing.interval().is_none() => format!(
                "the {} input clock '{}' is not supported in Scheduled Execution: this master activates periodic partitions whose interval the description gives",
                c.interval_variability, c.name
            ),
            Causality::Output => format!(
                "the output clock '{}' is not supported in Scheduled Execution: this master activates input clocks' partitions only",
                c.name
            ),
            _ => continue,
        };
        return Some(what);
    }
    None
}

/// A clocked input's value set between ticks, held for the next.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Held {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl From<f64> for Held {
    fn from(x: f64) -> Held {
        Held::Real(x)
    }
}

impl From<i32> for Held {
    fn from(n: i32) -> Held {
        Held::Integer(n)
    }
}

impl From<fmi3Boolean> for Held {
    fn from(b: fmi3Boolean) -> Held {
        Held::Boolean(b != fmi3False)
    }
}

/// The clock state of one instance (its clocks are the setup's).
#[derive(Debug, Default)]
pub(crate) struct ClockState {
    /// Per input clock, its interval and first tick in steps, fixed by
    /// the first step (its length `step`).
    every: Vec<(u64, u64)>,
    /// Per input clock, the communication point of its next tick, in
    /// steps (counted on, so no step divides).
    next: Vec<u64>,
    step: f64,
    /// The communication point reached, in steps from the start.
    at: u64,
    /// The FMU is in Event Mode, at a tick or after initialisation.
    in_event: bool,
    /// The input clocks that tick now, not yet activated.
    due: Vec<u32>,
    /// The input clocks activated at this tick: the clocked inputs of
    /// any of them are set now, the others held.
    active: Vec<u32>,
    /// Something was set (or clocks activated) since the last update.
    dirty: bool,
    /// The clocked inputs set since the last tick of one of their clocks,
    /// by their position in the setup's (a slot each, so that holding a
    /// value between ticks, every step, neither hashes nor allocates).
    held: Vec<Option<Held>>,
}

/// The clocks of an FMU with none.
static NO_CLOCKS: ClockSetup = ClockSetup {
    inputs: Vec::new(),
    outputs: Vec::new(),
    clocked_inputs: Vec::new(),
    positions: Vec::new(),
};

/// The clocks `setup` keeps (none for an FMU without).
fn clocks_of(setup: &super::Setup) -> &ClockSetup {
    setup.clocks.as_ref().unwrap_or(&NO_CLOCKS)
}

/// A value call's pointer, by what a clocked FMU's call does before it
/// is forwarded: a read ([`*mut`](pointer)) settles the tick, a set
/// ([`*const`](pointer)) holds its clocked inputs between ticks.
pub(super) trait ClockedCall: Copy {
    /// What to answer at once (`Some`), or `None` to go on with the call.
    /// `forward` makes the call for part of it (references and values,
    /// copied).
    ///
    /// # Safety
    /// `self` has `n` entries.
    unsafe fn before(
        self,
        a: &mut Adapter,
        refs: &[u32],
        n: usize,
        forward: impl FnOnce(&mut Adapter, *const u32, Self, usize) -> fmi3Status,
    ) -> Option<fmi3Status>;
}

impl<T> ClockedCall for *mut T {
    unsafe fn before(
        self,
        a: &mut Adapter,
        _refs: &[u32],
        _n: usize,
        _forward: impl FnOnce(&mut Adapter, *const u32, Self, usize) -> fmi3Status,
    ) -> Option<fmi3Status> {
        a.settle_for_read()
    }
}

impl<T: Copy + Into<Held>> ClockedCall for *const T {
    unsafe fn before(
        self,
        a: &mut Adapter,
        refs: &[u32],
        n: usize,
        forward: impl FnOnce(&mut Adapter, *const u32, Self, usize) -> fmi3Status,
    ) -> Option<fmi3Status> {
        let values = if n == 0 || self.is_null() {
            &[][..]
        } else {
            // SAFETY: `self` has `n` entries by the contract.
            unsafe { std::slice::from_raw_parts(self, n) }
        };
        a.clocked_set(refs, values, |a, rest| {
            let vr: Vec<u32> = rest.iter().map(|&k| refs[k]).collect();
            let part: Vec<T> = rest.iter().map(|&k| values[k]).collect();
            forward(a, vr.as_ptr(), part.as_ptr(), vr.len())
        })
    }
}

impl Adapter {
    /// `s` when it is OK or a warning; else `function` is recorded as the
    /// one that failed, and `s` is the error.
    pub(super) fn checked(
        &mut self,
        s: fmi3Status,
        function: &'static str,
    ) -> Result<fmi3Status, fmi3Status> {
        if s.0 > fmi3Status::fmi3Warning.0 {
            self.failed = Some(function);
            Err(s)
        } else {
            Ok(s)
        }
    }

    /// After fmi3ExitInitializationMode: the FMU is in Event Mode (or,
    /// in Scheduled Execution, Clock Activation Mode), and the clocks
    /// without a shift tick at the start.
    pub(super) fn clocks_after_initialisation(&mut self) {
        self.last_time = self.start;
        let due = clocks_of(&self.setup)
            .inputs
            .iter()
            .filter(|k| k.shift == 0.0)
            .map(|k| k.vr)
            .collect();
        let c = &mut *self.clocks;
        c.in_event = true;
        c.dirty = true;
        c.at = 0;
        c.due = due;
    }

    /// Fixes the clocks' ticks in steps at the first step, of length `h`;
    /// refuses a clock off the grid, or a later step of another length.
    fn schedule(&mut self, h: f64) -> Result<(), fmi3Status> {
        let c = &mut *self.clocks;
        if c.step != 0.0 {
            if (h - c.step).abs() > 1e-12 * c.step {
                let message = format!(
                    "a clocked FMU runs on a fixed communication step: this step is {} s, the first was {} s",
                    time_text(h),
                    time_text(c.step)
                );
                return Err(self.refuse("fmi3DoStep", message));
            }
            return Ok(());
        }
        let whole = |v: f64| {
            let r = v / h;
            ((r - r.round()).abs() <= 1e-9 * r.abs().max(1.0)).then_some(r.round() as u64)
        };
        let mut every = Vec::new();
        let setup = Arc::clone(&self.setup);
        for k in &clocks_of(&setup).inputs {
            match (whole(k.interval), whole(k.shift)) {
                (Some(n), Some(first)) if n > 0 => every.push((n, first)),
                _ => {
                    let message = format!(
                        "the clock '{}' ticks every {} s from {} s, not on the communication grid of {} s",
                        k.name,
                        time_text(k.interval),
                        time_text(k.shift),
                        time_text(h)
                    );
                    return Err(self.refuse("fmi3DoStep", message));
                }
            }
        }
        // The ticks at the start were the initialisation's.
        self.clocks.next = every
            .iter()
            .map(|&(n, first)| if first == 0 { n } else { first })
            .collect();
        self.clocks.every = every;
        self.clocks.step = h;
        Ok(())
    }

    /// Activates the due clocks, once, with the clocked inputs held since
    /// the last tick.
    fn activate(&mut self) -> Result<fmi3Status, fmi3Status> {
        let c = &mut *self.clocks;
        if !c.in_event || c.due.is_empty() {
            return Ok(fmi3Status::fmi3OK);
        }
        let due = std::mem::take(&mut c.due);
        if self.scheduled {
            return self.activate_partitions(due);
        }
        // The inputs held for a clock that ticks now are set; those of
        // clocks that do not stay held (FMI 3.0 sets a clocked input only
        // while one of its clocks is active).
        let setup = clocks_of(&self.setup);
        let mut held: Vec<(u32, Held)> = Vec::new();
        for (slot, (vr, clocks)) in c.held.iter_mut().zip(&setup.clocked_inputs) {
            if slot.is_some() && clocks.iter().any(|k| due.contains(k)) {
                if let Some(v) = slot.take() {
                    held.push((*vr, v));
                }
            }
        }
        c.dirty = true;
        c.active.clone_from(&due);
        let on = vec![fmi3ClockActive; due.len()];
        // SAFETY: a live instance in Event Mode; `due` and `on` have the
        // same length.
        let s = unsafe { (self.f.set_clock)(self.c, due.as_ptr(), due.len(), on.as_ptr()) };
        let mut worst = self.checked(s, "fmi3SetClock")?;
        for (vr, v) in held {
            // SAFETY: a live instance; one reference and one value each.
            let (s, function) = unsafe {
                match v {
                    Held::Real(x) => (
                        (self.f.set_float64)(self.c, &vr, 1, &x, 1),
                        "fmi3SetFloat64",
                    ),
                    Held::Integer(n) => ((self.f.set_int32)(self.c, &vr, 1, &n, 1), "fmi3SetInt32"),
                    Held::Boolean(b) => {
                        let b = b as fmi3Boolean;
                        (
                            (self.f.set_boolean)(self.c, &vr, 1, &b, 1),
                            "fmi3SetBoolean",
                        )
                    }
                }
            };
            worst = fmi3Status(worst.0.max(self.checked(s, function)?.0));
        }
        Ok(worst)
    }

    /// Before a read in Event Mode: the clocks activated and the update
    /// run, so that what is read is the tick's.
    pub(super) fn settle(&mut self) -> fmi3Status {
        self.try_settle().unwrap_or_else(|s| s)
    }

    /// Scheduled Execution: the partitions of the clocks `due` at this
    /// tick, activated in priority order (a lower number first, ties in
    /// the description's order) at the tick's time, with the inputs as
    /// the importer set them.
    fn activate_partitions(&mut self, due: Vec<u32>) -> Result<fmi3Status, fmi3Status> {
        let setup = Arc::clone(&self.setup);
        let mut order: Vec<(u32, usize, u32)> = clocks_of(&setup)
            .inputs
            .iter()
            .enumerate()
            .filter(|(_, k)| due.contains(&k.vr))
            .map(|(place, k)| (k.priority.unwrap_or(u32::MAX), place, k.vr))
            .collect();
        order.sort_unstable();
        let t = self.last_time;
        let mut worst = fmi3Status::fmi3OK;
        for (_, _, vr) in order {
            // SAFETY: a live instance in Clock Activation Mode.
            let s = unsafe { (self.f.activate_model_partition)(self.c, vr, t) };
            worst = fmi3Status(
                worst
                    .0
                    .max(self.checked(s, "fmi3ActivateModelPartition")?.0),
            );
        }
        self.clocks.active = due;
        Ok(worst)
    }

    /// The importer's step in Scheduled Execution: the FMU has no step, so
    /// the tick being left has its partitions activated (if no read did
    /// it), the time moves on, and the next tick's clocks are due.
    pub(super) fn scheduled_step(&mut self, t: f64, h: f64) -> fmi2::types::fmi2Status {
        let s = match self.clocks_before_step(h) {
            Ok(s) => s,
            Err(s) => return super::status(s),
        };
        self.last_time = t + h;
        match self.clocks_after_step() {
            Ok(()) => super::status(s),
            Err(s) => super::status(s),
        }
    }

    /// Before a read of a clocked FMU: [`Adapter::settle`], with its
    /// error (the answer to give the read) as `Some`.
    pub(super) fn settle_for_read(&mut self) -> Option<fmi3Status> {
        let s = self.settle();
        (s.0 > fmi3Status::fmi3Warning.0).then_some(s)
    }

    /// [`Adapter::settle`], with an error as `Err`.
    fn try_settle(&mut self) -> Result<fmi3Status, fmi3Status> {
        if !self.clocks.in_event {
            return Ok(fmi3Status::fmi3OK);
        }
        let s = self.activate()?;
        if self.scheduled {
            return Ok(s);
        }
        if !self.clocks.dirty {
            return Ok(s);
        }
        let t = self.last_time;
        let u = self.iterate(t);
        if u.0 > fmi3Status::fmi3Warning.0 {
            return Err(u);
        }
        if self.terminated {
            return Ok(u);
        }
        self.clocks.dirty = false;
        let outputs = &clocks_of(&self.setup).outputs;
        if !outputs.is_empty() {
            let mut ticked = vec![fmi3ClockInactive; outputs.len()];
            // SAFETY: a live instance in Event Mode; both arrays have the
            // same length.
            let g = unsafe {
                (self.f.get_clock)(self.c, outputs.as_ptr(), outputs.len(), ticked.as_mut_ptr())
            };
            self.checked(g, "fmi3GetClock")?;
        }
        Ok(fmi3Status(s.0.max(u.0)))
    }

    /// A set of `refs` (with `values`) by the importer: `None` to forward
    /// it as it is (in Event Mode, with the due clocks activated first
    /// when it sets a clocked input); between ticks, its clocked inputs
    /// are held for the next tick and the rest forwarded by `forward`
    /// (given the positions to set), and its answer is `Some`.
    fn clocked_set<T: Copy + Into<Held>>(
        &mut self,
        refs: &[u32],
        values: &[T],
        forward: impl FnOnce(&mut Adapter, &[usize]) -> fmi3Status,
    ) -> Option<fmi3Status> {
        if self.scheduled {
            // Clock Activation Mode takes inputs at any time: the next
            // activation reads them.
            return None;
        }
        let in_event = self.clocks.in_event;
        if in_event {
            self.clocks.dirty = true;
            let setup = clocks_of(&self.setup);
            if refs.iter().all(|&r| setup.input_position(r).is_none()) {
                return None;
            }
            if let Err(s) = self.activate() {
                return Some(s);
            }
        }
        // A clocked input is set now if one of its clocks is active, and
        // held for its next tick otherwise: between ticks, every step, so
        // this path holds each in its slot with no allocation.
        let setup = clocks_of(&self.setup);
        let c = &mut *self.clocks;
        if c.held.len() != setup.clocked_inputs.len() {
            c.held = vec![None; setup.clocked_inputs.len()];
        }
        let mut all_held = true;
        let mut any_held = false;
        for (&r, &v) in refs.iter().zip(values) {
            match setup.input_position(r) {
                Some(p)
                    if !(in_event
                        && setup.clocked_inputs[p]
                            .1
                            .iter()
                            .any(|k| c.active.contains(k))) =>
                {
                    c.held[p] = Some(v.into());
                    any_held = true;
                }
                _ => all_held = false,
            }
        }
        if all_held {
            return Some(fmi3Status::fmi3OK);
        }
        if !any_held {
            return None;
        }
        // Some set now, some held: the former forwarded.
        let rest: Vec<usize> = refs
            .iter()
            .enumerate()
            .filter(|&(_, &r)| match setup.input_position(r) {
                Some(p) => {
                    in_event
                        && setup.clocked_inputs[p]
                            .1
                            .iter()
                            .any(|k| c.active.contains(k))
                }
                None => true,
            })
            .map(|(k, _)| k)
            .collect();
        Some(forward(self, &rest))
    }

    /// Before a step from `t` over `h`: the clocks' ticks fixed (at the
    /// first step) and Event Mode left.
    pub(super) fn clocks_before_step(&mut self, h: f64) -> Result<fmi3Status, fmi3Status> {
        self.schedule(h)?;
        if !self.clocks.in_event {
            return Ok(fmi3Status::fmi3OK);
        }
        let s = self.try_settle()?;
        if self.terminated {
            return Err(s);
        }
        if self.scheduled {
            self.clocks.in_event = false;
            self.clocks.active.clear();
            return Ok(s);
        }
        // SAFETY: a live instance in Event Mode.
        let e = unsafe { (self.f.enter_step_mode)(self.c) };
        let e = self.checked(e, "fmi3EnterStepMode")?;
        self.clocks.in_event = false;
        self.clocks.active.clear();
        Ok(fmi3Status(s.0.max(e.0)))
    }

    /// The input clocks that tick at communication point `at`, the next
    /// at which any ticks (`at` no later than any clock's next tick).
    fn due_at(&self, at: u64) -> impl Iterator<Item = u32> + '_ {
        clocks_of(&self.setup)
            .inputs
            .iter()
            .zip(&self.clocks.next)
            .filter(move |(_, &next)| next == at)
            .map(|(k, _)| k.vr)
    }

    /// Whether the step being taken ends on a tick: an event the FMU asks
    /// for there is handled with the tick, once the importer has set the
    /// tick's inputs.
    pub(super) fn step_ends_on_tick(&self) -> bool {
        self.clocks.next.contains(&(self.clocks.at + 1))
    }

    /// After a step: the point reached counted, and at a tick, Event Mode
    /// entered with the clocks that tick there due.
    pub(super) fn clocks_after_step(&mut self) -> Result<(), fmi3Status> {
        self.clocks.at += 1;
        let at = self.clocks.at;
        if !self.clocks.next.contains(&at) {
            return Ok(());
        }
        let due: Vec<u32> = self.due_at(at).collect();
        let c = &mut *self.clocks;
        for (next, &(n, _)) in c.next.iter_mut().zip(&c.every) {
            if *next == at {
                *next += n;
            }
        }
        if !self.scheduled {
            // SAFETY: a live instance in Step Mode.
            let s = unsafe { (self.f.enter_event_mode)(self.c) };
            self.checked(s, "fmi3EnterEventMode")?;
        }
        let c = &mut *self.clocks;
        c.in_event = true;
        c.dirty = true;
        c.due = due;
        Ok(())
    }
}
