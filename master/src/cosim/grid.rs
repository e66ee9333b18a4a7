//! The communication step: derived from the FMUs' declared sample
//! schedules and default steps, checked against them when requested, and
//! fmpy's rule where nothing gives one.

use super::*;

/// Integer nanoseconds of a time, if it is one to 1e-12 relative; the
/// grid arithmetic is exact on them.
pub(super) fn to_ns(v: f64) -> Option<u64> {
    let ns = (v * 1e9).round();
    ((ns * 1e-9 - v).abs() <= 1e-12 * v.abs().max(1e-9) && ns >= 0.0).then_some(ns as u64)
}

pub(super) fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Whether `v` is an integer multiple of `h` (to 1e-9 of a step).
pub(super) fn is_multiple(v: f64, h: f64) -> bool {
    let r = v / h;
    (r - r.round()).abs() <= 1e-9 * r.abs().max(1.0)
}

/// fmpy's default communication step for a run of `span` seconds (its
/// `auto_interval`): `10^(round(log10 span) - 3)`, scaled so that the run
/// takes 500 to 1000 steps.
pub fn fmpy_step(span: f64) -> f64 {
    let h = 10f64.powf(span.log10().round() - 3.0);
    let n = span / h;
    if n >= 2500.0 {
        h * 5.0
    } else if n >= 2000.0 {
        h * 4.0
    } else if n >= 1000.0 {
        h * 2.0
    } else if n <= 200.0 {
        h / 5.0
    } else if n <= 250.0 {
        h / 4.0
    } else if n <= 500.0 {
        h / 2.0
    } else {
        h
    }
}

impl System {
    /// The communication step: `requested` checked against every declared
    /// sample schedule, or, when none is requested, the largest step that
    /// holds every sample instant and is no longer than the shortest step
    /// an FMU without a schedule recommends (its DefaultExperiment).
    pub fn grid(&self, requested: Option<f64>) -> Result<f64, SystemError> {
        self.derive_step(requested)?.ok_or_else(|| {
            SystemError::Grid(
                "no FMU declares a sample schedule or a default step; give the step explicitly"
                    .to_string(),
            )
        })
    }

    /// [`System::grid`], with `None` where nothing constrains the step (no
    /// schedule, no DefaultExperiment stepSize, none requested).
    pub(super) fn derive_step(&self, requested: Option<f64>) -> Result<Option<f64>, SystemError> {
        let mut schedules = Vec::new();
        let mut recommended = f64::INFINITY;
        for c in &self.comps {
            let d = &c.fmu.description;
            if d.sampling.is_empty() {
                if let Some(h) = d.default_experiment.as_ref().and_then(|e| e.step_size) {
                    if h > 0.0 && h.is_finite() {
                        recommended = recommended.min(h);
                    }
                }
            }
            for s in &d.sampling {
                schedules.push((c.name.as_str(), s.period, s.offset, None));
            }
            // A clocked FMU's periodic input clocks tick on the grid: the
            // adapter activates them at communication points.
            if let Some(clocks) = crate::import::clock_schedules(&c.fmu) {
                for (clock, interval, shift) in clocks {
                    schedules.push((c.name.as_str(), interval, shift, Some(clock)));
                }
            }
        }
        if let Some(h) = requested {
            if !(h > 0.0 && h.is_finite()) {
                return Err(SystemError::Grid(format!(
                    "the step must be positive and finite (got {h})"
                )));
            }
            for (name, period, offset, clock) in &schedules {
                let (of_period, of_offset) = match clock {
                    None => (
                        format!("the sampling period {period} s"),
                        format!("the sampling offset {offset} s"),
                    ),
                    Some(k) => (
                        format!("the interval {period} s of the clock '{k}'"),
                        format!("the shift {offset} s of the clock '{k}'"),
                    ),
                };
                if !is_multiple(*period, h) {
                    return Err(SystemError::Grid(format!(
                        "the step {h} s does not divide {of_period} of component '{name}'; use {period} s divided by a whole number"
                    )));
                }
                if !is_multiple(*offset, h) {
                    return Err(SystemError::Grid(format!(
                        "the step {h} s does not divide {of_offset} of component '{name}'"
                    )));
                }
            }
            return Ok(Some(h));
        }
        let mut g = 0u64;
        for (name, period, offset, _) in &schedules {
            for v in [*period, *offset] {
                let ns = to_ns(v).ok_or_else(|| {
                    SystemError::Grid(format!(
                        "component '{name}' declares {v} s, not a whole number of nanoseconds; give the step explicitly"
                    ))
                })?;
                g = gcd(g, ns);
            }
        }
        if g == 0 {
            return Ok(recommended.is_finite().then_some(recommended));
        }
        let base = g as f64 * 1e-9;
        if recommended < base {
            let n = (base / recommended - 1e-9).ceil();
            Ok(Some(base / n))
        } else {
            Ok(Some(base))
        }
    }

    /// The step of a run of `span` seconds: [`System::grid`]'s, or where
    /// nothing gives one (no schedule, no DefaultExperiment stepSize, none
    /// requested) fmpy's rule, [`fmpy_step`] (then `true`).
    pub fn choose_step(
        &self,
        requested: Option<f64>,
        span: f64,
    ) -> Result<(f64, bool), SystemError> {
        let (h, by_rule) = match self.derive_step(requested)? {
            Some(h) => (h, false),
            None => (fmpy_step(span), true),
        };
        // Refused up front: a step a foreign FMU suggests (1e-300 s) must
        // not turn into a run that never ends.
        let steps = span / h;
        // A NaN count (from a NaN step) is no count at all: refused too.
        let within = matches!(
            steps.partial_cmp(&(self.max_steps as f64)),
            Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
        );
        if span.is_finite() && span > 0.0 && !within {
            let count = if steps < 1e15 {
                format!("{steps:.0}")
            } else {
                format!("{steps:.3e}")
            };
            return Err(SystemError::Grid(format!(
                "the run of {span:?} s would take {count} steps of {h:?} s, more than the limit of {} (give a larger step, or raise the limit with --max-steps)",
                self.max_steps
            )));
        }
        Ok((h, by_rule))
    }

    /// Sets the most communication steps a run may take
    /// ([`fmi2::limits::DEFAULT_MAX_STEPS`] unless raised).
    pub fn set_max_steps(&mut self, steps: u64) {
        self.max_steps = steps;
    }
}
