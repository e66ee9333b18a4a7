//! The sample-and-hold quantiser, with no FFI.
//!
//! Time is an integer tick counter from the experiment start. At a sample
//! instant that falls on a communication point, the outputs read before
//! `fmi2DoStep` already show the quantised input of that instant (direct
//! feedthrough); `fmi2DoStep` then commits that sample and holds it. A
//! sample instant strictly inside a step samples the input held over that
//! step, which is the input set at the start of the step: the FMU cannot
//! know the signal between communication points.
//!
//! FMI 3.0 clocks: each channel with a period is clocked by the clock of
//! its (period, offset) (`variables::clock_plan`). Without event mode the
//! steps run its instants as above. With it (`use_clocks`), only
//! fmi3UpdateDiscreteStates runs them, for the active clocks, with the
//! inputs the importer set at the tick; a step that would pass an
//! instant not run is refused (`refuse_step`). Channels are independent,
//! so any subset of the clocks that tick at an instant may run.

use std::sync::Arc;

use fmi2::description::ModelDescription;
use sampled_data::multirate::{next_instant, StepTicks};
use sampled_data::quantise::Sample;

use crate::config::{Channel, ZohConfig};
use crate::variables::Slot;

/// One ZohQuantiser instance.
#[derive(Debug, Clone)]
pub struct ZohQuantiser {
    channels: Arc<Vec<Channel>>,
    slots: Arc<Vec<Slot>>,
    n_real: usize,
    tick: f64,
    /// The experiment start time (ticks count from it).
    start: f64,
    now: u64,
    /// Per channel, the first sample instant at or after `now`.
    next: Vec<u64>,
    step: StepTicks,
    inputs: Vec<f64>,
    held: Vec<Sample>,
    saturations: u64,
    /// FMI 3.0: each channel's clock (`variables::clock_plan`), and the
    /// clocks' names.
    clock_of: Arc<Vec<Option<usize>>>,
    clock_names: Arc<Vec<String>>,
    /// The importer runs the clocked channels' instants in Event Mode
    /// (`Model::use_clocks`): steps do not.
    clocked: bool,
}

impl ZohQuantiser {
    /// A fresh instance and its description.
    pub fn new(cfg: &ZohConfig, channels: Vec<Channel>) -> (Self, ModelDescription) {
        let table = crate::variables::table(cfg);
        let description = crate::variables::description(cfg, &table);
        let n = channels.len();
        let (plan, clock_of) = crate::variables::clock_plan(cfg);
        let model = ZohQuantiser {
            slots: Arc::new(table.iter().map(|(_, s)| *s).collect()),
            n_real: 2 * n,
            next: channels
                .iter()
                .map(|c| next_instant(0, c.offset, c.period))
                .collect(),
            channels: Arc::new(channels),
            tick: cfg.tick,
            start: 0.0,
            now: 0,
            step: StepTicks::default(),
            inputs: vec![0.0; n],
            held: vec![
                Sample {
                    value: 0.0,
                    code: 0,
                    overflowed: false
                };
                n
            ],
            saturations: 0,
            clock_of: Arc::new(clock_of),
            clock_names: Arc::new(plan.into_iter().map(crate::variables::clock_name).collect()),
            clocked: false,
        };
        (model, description)
    }

    /// Quantises the current input of channel `i`.
    fn sample(&self, i: usize) -> Sample {
        let x = self.inputs[i];
        match &self.channels[i].quantiser {
            None => Sample {
                value: x,
                code: 0,
                overflowed: false,
            },
            // Inputs are finite (the framework checks), so this cannot fail.
            Some(q) => q.quantise(x).unwrap_or(Sample {
                value: x,
                code: 0,
                overflowed: false,
            }),
        }
    }

    /// What channel `i` shows now: a live sample at an uncommitted sample
    /// instant, the held one otherwise.
    pub fn current(&self, i: usize) -> Sample {
        if self.next[i] == self.now {
            self.sample(i)
        } else {
            self.held[i]
        }
    }

    /// Advances by `ticks`, committing every sample instant in
    /// `[now, now + ticks)` with the input held over the step.
    pub fn advance(&mut self, ticks: u64) {
        let end = self.now + ticks;
        for i in 0..self.channels.len() {
            if self.next[i] >= end {
                continue;
            }
            // Instants next, next + p, ... below end; a period of 0 means
            // one sample per step.
            let p = self.channels[i].period;
            let count = (end - 1 - self.next[i]).checked_div(p).map_or(1, |k| k + 1);
            self.commit(i, count, end);
        }
        self.now = end;
    }

    /// Commits `count` instants of channel `i` from its next one, with
    /// its current input (`end`: the step's end, for a channel that
    /// samples every step).
    fn commit(&mut self, i: usize, count: u64, end: u64) {
        let p = self.channels[i].period;
        let s = self.sample(i);
        if s.overflowed {
            self.saturations += count;
        }
        self.held[i] = s;
        self.next[i] = if p == 0 {
            end
        } else {
            self.next[i] + count * p
        };
    }

    /// With the clocks run in Event Mode: the first clocked instant in
    /// `[now, now + ticks)`, which a step may not run, as its clock and
    /// tick.
    fn clocked_instant_before(&self, ticks: u64) -> Option<(usize, u64)> {
        let end = self.now + ticks;
        self.clock_of
            .iter()
            .zip(&self.next)
            .filter_map(|(k, &next)| k.map(|k| (k, next)))
            .filter(|&(_, next)| next < end)
            .min_by_key(|&(_, next)| next)
    }

    /// Recomputes each channel's next instant from `now`.
    fn resync(&mut self) {
        for (n, c) in self.next.iter_mut().zip(self.channels.iter()) {
            *n = next_instant(self.now, c.offset, c.period);
        }
    }

    /// The count of overflowed samples so far.
    pub fn saturations(&self) -> u64 {
        self.saturations
    }

    /// Sets input `i` (for in-process use; the FMI path is `set_real`).
    pub fn set_input(&mut self, i: usize, v: f64) {
        self.inputs[i] = v;
    }
}

impl fmi_export::Model for ZohQuantiser {
    fn instantiate(
        ctx: &fmi_export::InstantiateContext,
    ) -> Result<(Self, ModelDescription), String> {
        let path = fmi_export::config_path(ctx)?;
        let cfg = ZohConfig::from_file(&path).map_err(|e| e.to_string())?;
        let channels = cfg
            .validate(&path.display().to_string())
            .map_err(|e| e.to_string())?;
        Ok(ZohQuantiser::new(&cfg, channels))
    }

    fn get_real(&self, vr: u32) -> f64 {
        match self.slots.get(vr as usize) {
            Some(Slot::Input(i)) => self.inputs[*i],
            Some(Slot::Output(i)) => self.current(*i).value,
            _ => 0.0,
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        if let Some(Slot::Input(i)) = self.slots.get(vr as usize) {
            self.inputs[*i] = value;
        }
    }

    fn get_integer(&self, vr: u32) -> i32 {
        match self.slots.get(self.n_real + vr as usize) {
            Some(Slot::Code(i)) => self.current(*i).code as i32,
            Some(Slot::Saturations) => self.saturations.min(i32::MAX as u64) as i32,
            _ => 0,
        }
    }

    fn enter_initialization(&mut self, start_time: f64) -> Result<(), String> {
        // Ticks count from the experiment start: samplers fire at start +
        // offset + k period.
        self.start = start_time;
        self.now = 0;
        self.resync();
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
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

    fn refuse_step(&mut self, t: f64, h: f64) -> Option<String> {
        // A step the tick count refuses is do_step's to report.
        let ticks = self.step.ticks(h, t, self.start, self.now, self.tick);
        let found = self.clocked_instant_before(ticks.ok().filter(|_| self.clocked)?);
        fmi_export::missed_instant(&self.clock_names, found, (self.start, self.tick), t, h)
    }

    fn clock_due(&self, k: usize) -> bool {
        self.clock_of
            .iter()
            .zip(&self.next)
            .any(|(c, &next)| *c == Some(k) && next == self.now)
    }

    fn update_clocks(&mut self, active: &[bool]) -> Result<(), String> {
        for i in 0..self.channels.len() {
            let due = self.clock_of[i].is_some_and(|k| active.get(k) == Some(&true));
            if due && self.next[i] == self.now {
                self.commit(i, 1, self.now);
            }
        }
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.now.to_le_bytes());
        out.extend_from_slice(&self.start.to_le_bytes());
        out.extend_from_slice(&self.saturations.to_le_bytes());
        for ((x, s), next) in self.inputs.iter().zip(&self.held).zip(&self.next) {
            out.extend_from_slice(&x.to_le_bytes());
            out.extend_from_slice(&s.value.to_le_bytes());
            out.extend_from_slice(&s.code.to_le_bytes());
            out.push(s.overflowed as u8);
            // The next instant: in Event Mode the one at `now` may have
            // run, which `now` alone does not say.
            out.extend_from_slice(&next.to_le_bytes());
        }
    }

    fn deserialize(&self, bytes: &[u8]) -> Result<Self, String> {
        let n = self.inputs.len();
        let want = 24 + n * 33;
        if bytes.len() != want {
            return Err(format!(
                "the serialized state has {} bytes, but this quantiser's state takes {want}",
                bytes.len()
            ));
        }
        let word = |p: usize| u64::from_le_bytes(bytes[p..p + 8].try_into().unwrap_or([0; 8]));
        let mut m = self.clone();
        m.now = word(0);
        m.start = f64::from_bits(word(8));
        m.saturations = word(16);
        for i in 0..n {
            let p = 24 + i * 33;
            m.inputs[i] = f64::from_bits(word(p));
            m.held[i] = Sample {
                value: f64::from_bits(word(p + 8)),
                code: word(p + 16),
                overflowed: bytes[p + 24] != 0,
            };
            m.next[i] = word(p + 25);
            if m.next[i] < m.now {
                return Err(format!(
                    "the serialized state is not this quantiser's: channel {i}'s next instant ({}) is before its time ({})",
                    m.next[i], m.now
                ));
            }
        }
        Ok(m)
    }
}
