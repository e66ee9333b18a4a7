//! The stimulus signals, with no FFI: each output is its signal at the
//! FMU's time, which counts integer ticks from the experiment start
//! (advanced by [`sampled_data::multirate::StepTicks`], so drifting master
//! time, nanosecond grids and sliver steps give the same outputs). A
//! switch at tick `k` shows from the communication point at `k` on
//! (right-continuous).

use std::sync::Arc;

use fmi2::description::ModelDescription;
use sampled_data::multirate::StepTicks;

use crate::config::{Ready, Shape, SignalConfig, StimulusConfig};
use crate::variables::Slot;

/// One Stimulus instance.
#[derive(Debug, Clone)]
pub struct Stimulus {
    slots: Arc<Vec<Slot>>,
    /// The signals' settings as the master may have changed them.
    signals: Vec<SignalConfig>,
    ready: Arc<Vec<Ready>>,
    /// The file the signals came from, for errors.
    file: Arc<str>,
    tick: f64,
    /// Ticks per second when that is a whole number (then a tick count is
    /// turned into seconds by one correctly rounded division).
    per_second: Option<f64>,
    start: f64,
    now: u64,
    step: StepTicks,
}

impl Stimulus {
    /// A fresh instance of validated signals, and its description.
    pub fn new(cfg: &StimulusConfig, ready: Vec<Ready>, file: &str) -> (Self, ModelDescription) {
        let table = crate::variables::table(cfg);
        let description = crate::variables::description(cfg, &table);
        let inv = (1.0 / cfg.tick).round();
        let model = Stimulus {
            slots: Arc::new(table.iter().map(|(_, s)| *s).collect()),
            signals: cfg.signals.clone(),
            ready: Arc::new(ready),
            file: Arc::from(file),
            tick: cfg.tick,
            per_second: (inv >= 1.0 && (inv * cfg.tick - 1.0).abs() < 1e-12).then_some(inv),
            start: 0.0,
            now: 0,
            step: StepTicks::default(),
        };
        (model, description)
    }

    fn seconds(&self, ticks: u64) -> f64 {
        match self.per_second {
            Some(n) => ticks as f64 / n,
            None => ticks as f64 * self.tick,
        }
    }

    /// Signal `i` at tick `k`.
    pub fn value_at(&self, i: usize, k: u64) -> f64 {
        let r = &self.ready[i];
        let y = match &r.shape {
            Shape::Constant(v) => *v,
            Shape::Step { start, amplitude } => {
                if k >= *start {
                    *amplitude
                } else {
                    0.0
                }
            }
            Shape::Pulse {
                start,
                width,
                amplitude,
                doublet,
            } => {
                if k < *start {
                    0.0
                } else if k - start < *width {
                    *amplitude
                } else if *doublet && k - start < 2 * width {
                    -amplitude
                } else {
                    0.0
                }
            }
            Shape::Ramp { start, end, slope } => {
                let top = end.map_or(k, |e| k.min(e));
                if top > *start {
                    slope * self.seconds(top - start)
                } else {
                    0.0
                }
            }
            Shape::Sine {
                start,
                amplitude,
                omega,
                phase,
            } => {
                if k < *start {
                    0.0
                } else {
                    amplitude * (omega * self.seconds(k - start) + phase).sin()
                }
            }
            Shape::Table { points, linear } => table_value(points, *linear, k),
        };
        r.offset + y
    }

    /// Signal `i` now.
    pub fn output(&self, i: usize) -> f64 {
        self.value_at(i, self.now)
    }

    /// The settings checked as the file was, naming the parameter at fault
    /// (`eta_cmd.width: must be positive`).
    fn check_settings(&self) -> Result<Vec<Ready>, String> {
        self.signals
            .iter()
            .map(|s| {
                crate::config::ready(&self.file, &s.name, s, self.tick)
                    .map_err(|e| format!("parameter {}: {}", e.key, e.reason))
            })
            .collect()
    }

    /// Advances by `ticks` (in-process use; the FMI path is `do_step`).
    pub fn advance(&mut self, ticks: u64) {
        self.now += ticks;
    }
}

/// A table's value at tick `k`: the first value before the first point,
/// the last after the last, and at a repeated time the later value.
fn table_value(points: &[(u64, f64)], linear: bool, k: u64) -> f64 {
    // The number of points at or before k.
    let n = points.partition_point(|(t, _)| *t <= k);
    match (n, points.first(), points.last()) {
        (0, Some((_, v)), _) => *v,
        (n, _, Some((_, v))) if n == points.len() => *v,
        (n, _, _) => {
            let (t0, v0) = points[n - 1];
            let (t1, v1) = points[n];
            if linear {
                v0 + (v1 - v0) * ((k - t0) as f64 / (t1 - t0) as f64)
            } else {
                v0
            }
        }
    }
}

impl fmi_export::Model for Stimulus {
    fn instantiate(
        ctx: &fmi_export::InstantiateContext,
    ) -> Result<(Self, ModelDescription), String> {
        let path = fmi_export::config_path(ctx)?;
        let cfg = StimulusConfig::from_file(&path).map_err(|e| e.to_string())?;
        let file = path.display().to_string();
        let ready = cfg.validate(&file).map_err(|e| e.to_string())?;
        Ok(Stimulus::new(&cfg, ready, &file))
    }

    fn get_real(&self, vr: u32) -> f64 {
        match self.slots.get(vr as usize) {
            Some(Slot::Output(i)) => self.output(*i),
            Some(Slot::Setting(i, f)) => self.signals[*i].value_of(*f),
            None => 0.0,
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        if let Some(Slot::Setting(i, f)) = self.slots.get(vr as usize).copied() {
            self.signals[i].set_field(f, value);
        }
    }

    fn enter_initialization(&mut self, start_time: f64) -> Result<(), String> {
        self.start = start_time;
        self.now = 0;
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        // The settings are final now: check them as the file was checked,
        // naming the parameter at fault.
        self.ready = Arc::new(self.check_settings()?);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let ticks = self
            .step
            .ticks(h, t, self.start, self.now, self.tick)
            .map_err(|e| e.to_string())?;
        self.now += ticks;
        Ok(())
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.now.to_le_bytes());
        out.extend_from_slice(&self.start.to_le_bytes());
        // The settings the master may have changed, each signal's in the
        // order its kind lists them.
        for s in &self.signals {
            for (f, _) in s.kind.fields() {
                out.extend_from_slice(&s.value_of(*f).to_le_bytes());
            }
        }
    }

    fn deserialize(&self, bytes: &[u8]) -> Result<Self, String> {
        let settings: usize = self.signals.iter().map(|s| s.kind.fields().len()).sum();
        let want = 16 + 8 * settings;
        if bytes.len() != want {
            return Err(format!(
                "the serialized state has {} bytes, but this stimulus's state takes {want}",
                bytes.len()
            ));
        }
        let word = |p: usize| u64::from_le_bytes(bytes[p..p + 8].try_into().unwrap_or([0; 8]));
        let mut m = self.clone();
        m.now = word(0);
        m.start = f64::from_bits(word(8));
        let mut p = 16;
        for s in &mut m.signals {
            for (f, _) in s.kind.fields() {
                let v = f64::from_bits(word(p));
                if s.field(*f).is_some() || v != 0.0 {
                    s.set_field(*f, v);
                }
                p += 8;
            }
        }
        m.ready = Arc::new(m.check_settings()?);
        Ok(m)
    }
}
