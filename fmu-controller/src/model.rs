//! The multirate control law, with no FFI.
//!
//! At base frame `n` each group with `n mod N_g = 0` recomputes
//! `c_g = G_g v - H_g y_g` from the inputs at that frame and holds it; the
//! contribution applied at frame `n` is the one computed at frame `n - d_g`
//! (zero before the first), and each output is the sum of the applied
//! contributions, limited. Frames are integer ticks from the start. As for
//! the converters, outputs read at an uncommitted frame instant already
//! show that frame's law (direct feedthrough for undelayed groups), and
//! `fmi2DoStep` commits it; a frame strictly inside a step uses the inputs
//! held over that step.

use std::collections::VecDeque;
use std::sync::Arc;

use fmi2::description::ModelDescription;
use sampled_data::multirate::StepTicks;
use sampled_data::{DMatrix, DVector};

use crate::config::{ControllerConfig, Law};
use crate::variables::{Gain, Slot};

/// `v` on the grid of a fixed-point quantiser (saturating).
fn fixed(q: &sampled_data::quantise::Quantiser, v: f64) -> f64 {
    q.quantise(v).map(|s| s.value).unwrap_or(v)
}

/// Per-group state.
#[derive(Debug, Clone)]
struct GroupState {
    h: DMatrix<f64>,
    g: DMatrix<f64>,
    held: DVector<f64>,
    applied: DVector<f64>,
    pipeline: VecDeque<DVector<f64>>,
    measured: DVector<f64>,
}

/// One MultirateController instance.
#[derive(Debug, Clone)]
pub struct MultirateController {
    law: Arc<Law>,
    slots: Arc<Vec<Slot>>,
    tick: f64,
    now: u64,
    /// The first frame instant at or after `now`, in ticks.
    next_frame: u64,
    step: StepTicks,
    /// The experiment start time (ticks count from it).
    start: f64,
    y: DVector<f64>,
    v: DVector<f64>,
    groups: Vec<GroupState>,
    scratch: DVector<f64>,
    /// FMI 3.0: each clock's multiple of the base frame
    /// (`variables::ClockPlan`) and name.
    clock_multiples: Arc<Vec<u64>>,
    clock_names: Arc<Vec<String>>,
    /// The importer runs the frames the clocks tick at in Event Mode
    /// (`Model::use_clocks`): steps run only the frames no clock ticks at.
    clocked: bool,
    /// Scheduled Execution (`Model::use_partitions`): each group runs
    /// when its clock's partition is activated, and the frame `now` is
    /// open until an activation at a later frame closes it.
    scheduled: bool,
    /// Each group's clock.
    group_clock: Arc<Vec<usize>>,
    /// Per clock, the frame it was last activated at.
    activated: Vec<Option<u64>>,
}

impl MultirateController {
    /// A fresh instance and its description.
    pub fn new(cfg: &ControllerConfig, law: Law) -> (Self, ModelDescription) {
        let table = crate::variables::table(cfg, &law);
        let description = crate::variables::description(cfg, &law, &table);
        let m = cfg.outputs.len();
        let groups = law
            .groups
            .iter()
            .map(|g| GroupState {
                h: g.h.clone(),
                g: g.g.clone(),
                held: DVector::zeros(m),
                applied: DVector::zeros(m),
                pipeline: (0..g.delay).map(|_| DVector::zeros(m)).collect(),
                measured: DVector::zeros(g.inputs.len()),
            })
            .collect();
        let plan = crate::variables::ClockPlan::of(&law);
        let model = MultirateController {
            slots: Arc::new(table.iter().map(|(_, s)| *s).collect()),
            tick: cfg.tick,
            now: 0,
            next_frame: 0,
            step: StepTicks::default(),
            start: 0.0,
            y: DVector::zeros(cfg.measurements.len()),
            v: DVector::zeros(cfg.commands.len()),
            groups,
            scratch: DVector::zeros(m),
            activated: vec![None; plan.multiples.len()],
            clock_multiples: Arc::new(plan.multiples),
            clock_names: Arc::new(plan.names),
            clocked: false,
            scheduled: false,
            group_clock: Arc::new(plan.of),
            law: Arc::new(law),
        };
        (model, description)
    }

    /// The frame index if the current tick is a frame instant.
    fn frame_now(&self) -> Option<u64> {
        (self.now == self.next_frame).then(|| self.now / self.law.frame_ticks)
    }

    /// `G v - H y_g` of group `g` into `out`.
    fn contribution(&self, g: usize, out: &mut DVector<f64>, measured: &mut DVector<f64>) {
        let spec = &self.law.groups[g];
        let st = &self.groups[g];
        for (slot, &j) in measured.iter_mut().zip(&spec.inputs) {
            *slot = self.y[j];
        }
        out.gemv(1.0, &st.g, &self.v, 0.0);
        out.gemv(-1.0, &st.h, measured, 1.0);
        if let Some((_, acc)) = &self.law.arithmetic {
            for v in out.iter_mut() {
                *v = fixed(acc, *v);
            }
        }
    }

    /// Row `i` of [`MultirateController::contribution`], without
    /// temporaries (an output read at a frame computes it). The sums run
    /// in the order of the column-by-column products there, so the live
    /// value equals the committed one bit for bit.
    fn contribution_of(&self, g: usize, i: usize) -> f64 {
        let spec = &self.law.groups[g];
        let st = &self.groups[g];
        let mut acc = 0.0;
        for (k, v) in self.v.iter().enumerate() {
            acc += st.g[(i, k)] * v;
        }
        for (c, &j) in spec.inputs.iter().enumerate() {
            acc += -st.h[(i, c)] * self.y[j];
        }
        match &self.law.arithmetic {
            Some((_, a)) => fixed(a, acc),
            None => acc,
        }
    }

    /// Stores every gain with the coefficient wordlength, if configured.
    fn quantise_gains(&mut self) {
        if let Some((coef, _)) = self.law.arithmetic {
            for st in &mut self.groups {
                for v in st.h.iter_mut().chain(st.g.iter_mut()) {
                    *v = fixed(&coef, *v);
                }
            }
        }
    }

    /// Output `i` as it reads now.
    pub fn output(&self, i: usize) -> f64 {
        let frame = self.frame_now();
        let mut sum = 0.0;
        for (g, st) in self.groups.iter().enumerate() {
            let spec = &self.law.groups[g];
            let value = match frame {
                // Scheduled: the frame's groups ran at their activations;
                // a delayed group applies what it computed d frames ago.
                Some(_) if self.scheduled => match st.pipeline.front() {
                    Some(v) => v[i],
                    None => st.held[i],
                },
                Some(n) if spec.delay == 0 => {
                    if n % spec.multiple == 0 {
                        // Live: the law of this frame on the current inputs.
                        self.contribution_of(g, i)
                    } else {
                        st.held[i]
                    }
                }
                Some(_) => st.pipeline.front().map_or(0.0, |v| v[i]),
                None => st.applied[i],
            };
            sum += value;
        }
        if let Some((_, acc)) = &self.law.arithmetic {
            sum = fixed(acc, sum);
        }
        let (lo, hi) = self.law.limits[i];
        sum.clamp(lo, hi)
    }

    /// Commits frame `n` with the current inputs.
    fn commit(&mut self, n: u64) {
        for g in 0..self.groups.len() {
            if n.is_multiple_of(self.law.groups[g].multiple) {
                self.recompute(g);
            }
            self.shift(g);
        }
    }

    /// Group `g`'s contribution from the current inputs, held.
    fn recompute(&mut self, g: usize) {
        let mut out = std::mem::take(&mut self.scratch);
        let mut measured = std::mem::take(&mut self.groups[g].measured);
        self.contribution(g, &mut out, &mut measured);
        self.groups[g].measured = measured;
        self.groups[g].held.copy_from(&out);
        self.scratch = out;
    }

    /// The end of a frame for group `g`: what it applies next, through
    /// its delay pipeline.
    fn shift(&mut self, g: usize) {
        let st = &mut self.groups[g];
        match st.pipeline.pop_front() {
            None => st.applied.copy_from(&st.held),
            Some(mut oldest) => {
                st.applied.copy_from(&oldest);
                oldest.copy_from(&st.held);
                st.pipeline.push_back(oldest);
            }
        }
    }

    /// The tick of an activation at `time`, s, if it is one of clock
    /// `k`'s; else the refusal naming the clock and the times.
    fn partition_tick(&self, k: usize, time: f64) -> Result<u64, String> {
        let ft = self.law.frame_ticks;
        let every = self.clock_multiples[k] * ft;
        let period = every as f64 * self.tick;
        let name = &self.clock_names[k];
        let not_a_tick = || {
            format!(
                "the activation time t = {} s is not a tick of the clock '{name}' (every {} s from {} s)",
                fmi2::time_text(time),
                fmi2::time_text(period),
                fmi2::time_text(self.start)
            )
        };
        let at = StepTicks::default()
            .ticks(time - self.start, self.start, self.start, 0, self.tick)
            .map_err(|_| not_a_tick())?;
        if !at.is_multiple_of(every) {
            return Err(not_a_tick());
        }
        if at < self.now {
            return Err(format!(
                "the clock '{name}' is activated at t = {} s, before the last activation at t = {} s: partitions are activated in time order",
                fmi2::time_text(time),
                fmi2::time_text(self.start + self.now as f64 * self.tick)
            ));
        }
        if at == self.now && self.activated[k] == Some(at / ft) {
            return Err(format!(
                "the clock '{name}' was activated at t = {} s already",
                fmi2::time_text(time)
            ));
        }
        Ok(at)
    }

    /// Advances by `ticks`, committing every frame in `[now, now + ticks)`.
    pub fn advance(&mut self, ticks: u64) {
        let end = self.now + ticks;
        let ft = self.law.frame_ticks;
        while self.next_frame < end {
            self.commit(self.next_frame / ft);
            self.next_frame += ft;
        }
        self.now = end;
    }

    /// Whether clock `k` ticks at frame `n`.
    fn ticks_at(&self, k: usize, n: u64) -> bool {
        n.is_multiple_of(self.clock_multiples[k])
    }

    /// With the clocks run in Event Mode: the first frame in `[now, now +
    /// ticks)` some clock ticks at, which a step may not run, as that
    /// clock and the frame's tick.
    fn clocked_frame_before(&self, ticks: u64) -> Option<(usize, u64)> {
        let end = self.now + ticks;
        let ft = self.law.frame_ticks;
        let mut at = self.next_frame;
        while at < end {
            let n = at / ft;
            if let Some(k) = (0..self.clock_multiples.len()).find(|&k| self.ticks_at(k, n)) {
                return Some((k, at));
            }
            at += ft;
        }
        None
    }

    /// Sets measurement `i` (in-process use).
    pub fn set_measurement(&mut self, i: usize, v: f64) {
        self.y[i] = v;
    }

    /// Sets command `i` (in-process use).
    pub fn set_command(&mut self, i: usize, v: f64) {
        self.v[i] = v;
    }

    fn gain(&mut self, g: usize, which: Gain) -> &mut DMatrix<f64> {
        match which {
            Gain::H => &mut self.groups[g].h,
            Gain::G => &mut self.groups[g].g,
        }
    }
}

impl fmi_export::Model for MultirateController {
    fn instantiate(
        ctx: &fmi_export::InstantiateContext,
    ) -> Result<(Self, ModelDescription), String> {
        let path = fmi_export::config_path(ctx)?;
        let cfg = ControllerConfig::from_file(&path).map_err(|e| e.to_string())?;
        let law = cfg
            .validate(&path.display().to_string())
            .map_err(|e| e.to_string())?;
        Ok(MultirateController::new(&cfg, law))
    }

    fn get_real(&self, vr: u32) -> f64 {
        match self.slots.get(vr as usize) {
            Some(Slot::Measurement(i)) => self.y[*i],
            Some(Slot::Command(i)) => self.v[*i],
            Some(Slot::Output(i)) => self.output(*i),
            Some(Slot::Entry(g, Gain::H, i, j)) => self.groups[*g].h[(*i, *j)],
            Some(Slot::Entry(g, Gain::G, i, j)) => self.groups[*g].g[(*i, *j)],
            None => 0.0,
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        match self.slots.get(vr as usize).copied() {
            Some(Slot::Measurement(i)) => self.y[i] = value,
            Some(Slot::Command(i)) => self.v[i] = value,
            Some(Slot::Entry(g, which, i, j)) => self.gain(g, which)[(i, j)] = value,
            _ => {}
        }
    }

    fn enter_initialization(&mut self, start_time: f64) -> Result<(), String> {
        self.start = start_time;
        self.now = 0;
        self.next_frame = 0;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        // Gains are final now (parameters may have been set): store them
        // as the fixed-point computer would.
        self.quantise_gains();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let ticks = self
            .step
            .ticks(h, t, self.start, self.now, self.tick)
            .map_err(|e| e.to_string())?;
        self.advance(ticks);
        Ok(())
    }

    fn use_clocks(&mut self) {
        self.clocked = true;
    }

    fn use_partitions(&mut self) -> Result<(), String> {
        // A frame no group runs at has no activation to close it, and a
        // delayed group's output changes at every frame: the law then
        // needs a group every frame.
        let delayed = self.law.groups.iter().find(|g| g.delay > 0);
        let every_frame = self.law.groups.iter().any(|g| g.multiple == 1);
        if let (Some(g), false) = (delayed, every_frame) {
            return Err(format!(
                "the rate group '{}' has a computational delay, and no group runs every base frame: Scheduled Execution activates partitions at their ticks only, so nothing would advance the delay between them",
                g.name
            ));
        }
        self.scheduled = true;
        Ok(())
    }

    fn activate_partition(&mut self, k: usize, time: f64) -> Result<(), String> {
        let at = self.partition_tick(k, time)?;
        // The frames before this one close, in order.
        let ft = self.law.frame_ticks;
        while self.next_frame < at {
            for g in 0..self.groups.len() {
                self.shift(g);
            }
            self.next_frame += ft;
        }
        self.now = at;
        for g in 0..self.groups.len() {
            if self.group_clock[g] == k {
                self.recompute(g);
            }
        }
        self.activated[k] = Some(at / ft);
        Ok(())
    }

    fn refuse_step(&mut self, t: f64, h: f64) -> Option<String> {
        // A step the tick count refuses is do_step's to report.
        let ticks = self.step.ticks(h, t, self.start, self.now, self.tick);
        let found = self.clocked_frame_before(ticks.ok().filter(|_| self.clocked)?);
        fmi_export::missed_instant(&self.clock_names, found, (self.start, self.tick), t, h)
    }

    fn clock_due(&self, k: usize) -> bool {
        self.frame_now().is_some_and(|n| self.ticks_at(k, n))
    }

    fn update_clocks(&mut self, active: &[bool]) -> Result<(), String> {
        let Some(n) = self.frame_now() else {
            return Ok(());
        };
        // A frame runs every group due at it with the same inputs: all of
        // its clocks at once, or none.
        let due = |k: usize| self.ticks_at(k, n);
        if let Some(k) = (0..self.clock_multiples.len()).find(|&k| due(k) && !active[k]) {
            let with: Vec<String> = (0..self.clock_multiples.len())
                .filter(|&j| active[j])
                .map(|j| format!("'{}'", self.clock_names[j]))
                .collect();
            return Err(format!(
                "the clock '{}' ticks at this frame with {} and was not activated: a frame runs all of its rate groups at once, so every clock that ticks there is activated",
                self.clock_names[k],
                with.join(", ")
            ));
        }
        self.commit(n);
        self.next_frame += self.law.frame_ticks;
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut put = |v: f64| out.extend_from_slice(&v.to_le_bytes());
        put(f64::from_bits(self.now));
        // The next frame: in Event Mode the one at `now` may have run,
        // which `now` alone does not say.
        put(f64::from_bits(self.next_frame));
        put(self.start);
        self.y.iter().chain(self.v.iter()).for_each(|v| put(*v));
        for st in &self.groups {
            st.h.iter()
                .chain(st.g.iter())
                .chain(st.held.iter())
                .chain(st.applied.iter())
                .for_each(|v| put(*v));
            for p in &st.pipeline {
                p.iter().for_each(|v| put(*v));
            }
        }
    }

    fn deserialize(&self, bytes: &[u8]) -> Result<Self, String> {
        let mut m = self.clone();
        let mut count = 3 + m.y.len() + m.v.len();
        for st in &m.groups {
            count += st.h.len()
                + st.g.len()
                + st.held.len()
                + st.applied.len()
                + st.pipeline.iter().map(|p| p.len()).sum::<usize>();
        }
        if bytes.len() != 8 * count {
            return Err(format!(
                "the serialized state has {} bytes, but this controller's state takes {}",
                bytes.len(),
                8 * count
            ));
        }
        let mut words = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])));
        let mut next = || words.next().unwrap_or(0.0);
        m.now = next().to_bits();
        m.next_frame = next().to_bits();
        m.start = next();
        let ft = m.law.frame_ticks;
        if m.next_frame < m.now || !m.next_frame.is_multiple_of(ft) || m.next_frame - m.now > ft {
            return Err(format!(
                "the serialized state is not this controller's: its next frame (tick {}) is not a frame at or just after its time (tick {})",
                m.next_frame, m.now
            ));
        }
        m.y.iter_mut()
            .chain(m.v.iter_mut())
            .for_each(|v| *v = next());
        for st in &mut m.groups {
            st.h.iter_mut()
                .chain(st.g.iter_mut())
                .chain(st.held.iter_mut())
                .chain(st.applied.iter_mut())
                .for_each(|v| *v = next());
            for p in &mut st.pipeline {
                p.iter_mut().for_each(|v| *v = next());
            }
        }
        Ok(m)
    }
}
