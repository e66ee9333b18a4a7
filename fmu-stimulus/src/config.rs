//! The Stimulus configuration file (TOML): a list of signals, each with a
//! `kind` and the settings that kind takes. [`StimulusConfig::default`] is
//! the case study's pilot doublet: `eta_cmd` +0.1 rad on [0, 1) s and
//! -0.1 rad on [1, 2) s, `thrust_cmd` 0 N.
//!
//! Every time (`start`, `width`, `end`, table times) is in seconds after
//! the experiment start and must be a whole number of ticks (`tick`,
//! default 1 us): switches are compared in integer ticks, so a master's
//! float time cannot move them. A setting the kind does not take is an
//! error naming it and listing what the kind takes.

use serde::{Deserialize, Serialize};

pub use fmi2::config::ConfigError;
use fmi2::config::{check_model_name, is_identifier};
use sampled_data::multirate::to_ticks;

/// The kinds of signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// `value` at all times.
    Constant,
    /// `offset`, then `offset + amplitude` from `start` on.
    Step,
    /// `offset + amplitude` on `[start, start + width)`.
    Pulse,
    /// `offset + amplitude` on `[start, start + width)`, `offset -
    /// amplitude` on `[start + width, start + 2 width)`.
    Doublet,
    /// `offset + slope (t - start)` from `start` to `end` (held after it).
    Ramp,
    /// `offset + amplitude sin(2 pi frequency (t - start) + phase)` from
    /// `start` on (`offset` before).
    Sine,
    /// `points = [[t, v], ...]`, `interpolation` linear or hold; a repeated
    /// time is a jump, the first value holds before the first time and the
    /// last after the last.
    Table,
}

impl Kind {
    /// The kind's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Constant => "constant",
            Kind::Step => "step",
            Kind::Pulse => "pulse",
            Kind::Doublet => "doublet",
            Kind::Ramp => "ramp",
            Kind::Sine => "sine",
            Kind::Table => "table",
        }
    }

    /// The numeric settings this kind takes: (field, required).
    pub fn fields(self) -> &'static [(Field, bool)] {
        use Field::*;
        match self {
            Kind::Constant => &[(Value, true)],
            Kind::Step => &[(Amplitude, true), (Start, false), (Offset, false)],
            Kind::Pulse | Kind::Doublet => &[
                (Amplitude, true),
                (Width, true),
                (Start, false),
                (Offset, false),
            ],
            Kind::Ramp => &[(Slope, true), (Start, false), (End, false), (Offset, false)],
            Kind::Sine => &[
                (Amplitude, true),
                (Frequency, true),
                (Phase, false),
                (Start, false),
                (Offset, false),
            ],
            Kind::Table => &[],
        }
    }
}

/// Interpolation of a table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Straight lines between points.
    Linear,
    /// Each value held until the next point.
    Hold,
}

/// The numeric settings of a signal (each also an FMI parameter
/// `<signal>.<field>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Field {
    /// Constant value.
    Value,
    /// Amplitude.
    Amplitude,
    /// Start time, s.
    Start,
    /// Width, s.
    Width,
    /// Slope, per s.
    Slope,
    /// End of a ramp, s.
    End,
    /// Frequency, Hz.
    Frequency,
    /// Phase, rad.
    Phase,
    /// Offset added to the signal.
    Offset,
}

impl Field {
    /// The field's key in the file and in the parameter's name.
    pub fn name(self) -> &'static str {
        match self {
            Field::Value => "value",
            Field::Amplitude => "amplitude",
            Field::Start => "start",
            Field::Width => "width",
            Field::Slope => "slope",
            Field::End => "end",
            Field::Frequency => "frequency",
            Field::Phase => "phase",
            Field::Offset => "offset",
        }
    }

    /// Whether the field is a time (a whole number of ticks).
    pub fn is_time(self) -> bool {
        matches!(self, Field::Start | Field::Width | Field::End)
    }

    /// Every field, in file order.
    pub const ALL: [Field; 9] = [
        Field::Value,
        Field::Amplitude,
        Field::Start,
        Field::Width,
        Field::Slope,
        Field::End,
        Field::Frequency,
        Field::Phase,
        Field::Offset,
    ];
}

/// One signal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SignalConfig {
    /// Output name.
    pub name: String,
    /// Unit (a catalogue unit, see [`fmi2::units`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Display unit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    /// The unit's definition, for a unit the catalogue lacks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<fmi2::units::BaseUnitSpec>,
    /// What it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// The kind of signal.
    pub kind: Kind,
    /// Constant value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Amplitude.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<f64>,
    /// Start, seconds after the experiment start (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<f64>,
    /// Width of a pulse or of each half of a doublet, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// Slope of a ramp, per second.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slope: Option<f64>,
    /// End of a ramp (held after it), s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end: Option<f64>,
    /// Frequency of a sine, Hz.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency: Option<f64>,
    /// Phase of a sine, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
    /// Offset added to the signal (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
    /// Table points `[t, v]`, times non-decreasing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<[f64; 2]>>,
    /// Table interpolation (default linear).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<Interpolation>,
}

impl SignalConfig {
    /// The value of a numeric field, if given.
    pub fn field(&self, f: Field) -> Option<f64> {
        match f {
            Field::Value => self.value,
            Field::Amplitude => self.amplitude,
            Field::Start => self.start,
            Field::Width => self.width,
            Field::Slope => self.slope,
            Field::End => self.end,
            Field::Frequency => self.frequency,
            Field::Phase => self.phase,
            Field::Offset => self.offset,
        }
    }

    /// Sets a numeric field.
    pub fn set_field(&mut self, f: Field, v: f64) {
        let slot = match f {
            Field::Value => &mut self.value,
            Field::Amplitude => &mut self.amplitude,
            Field::Start => &mut self.start,
            Field::Width => &mut self.width,
            Field::Slope => &mut self.slope,
            Field::End => &mut self.end,
            Field::Frequency => &mut self.frequency,
            Field::Phase => &mut self.phase,
            Field::Offset => &mut self.offset,
        };
        *slot = Some(v);
    }

    /// A field's value, or its default (0) when the kind takes it.
    pub fn value_of(&self, f: Field) -> f64 {
        self.field(f).unwrap_or(0.0)
    }
}

fn default_tick() -> f64 {
    1e-6
}
fn default_step() -> f64 {
    0.0125
}
fn default_stop() -> f64 {
    10.0
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StimulusConfig {
    /// Model name and identifier.
    pub name: String,
    /// What it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Time resolution, s.
    #[serde(default = "default_tick")]
    pub tick: f64,
    /// Default communication step for the DefaultExperiment, s.
    #[serde(default = "default_step")]
    pub step: f64,
    /// Default stop time, s.
    #[serde(default = "default_stop")]
    pub stop_time: f64,
    /// The signals, one output each.
    pub signals: Vec<SignalConfig>,
}

/// Signals of one stimulus: [`fmi2::limits::MAX_SIGNALS`].
pub use fmi2::limits::MAX_SIGNALS;
/// Points of one table: [`fmi2::limits::MAX_TABLE_ROWS`].
pub const MAX_POINTS: usize = fmi2::limits::MAX_TABLE_ROWS;

fn signal(name: &str, unit: &str, display: Option<&str>, description: &str) -> SignalConfig {
    SignalConfig {
        name: name.to_string(),
        unit: Some(unit.to_string()),
        display_unit: display.map(str::to_string),
        base_unit: None,
        description: Some(description.to_string()),
        kind: Kind::Constant,
        value: None,
        amplitude: None,
        start: None,
        width: None,
        slope: None,
        end: None,
        frequency: None,
        phase: None,
        offset: None,
        points: None,
        interpolation: None,
    }
}

/// The shape of one validated signal, times in ticks.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A constant.
    Constant(f64),
    /// A step at `start`.
    Step {
        /// Tick of the step.
        start: u64,
        /// Height.
        amplitude: f64,
    },
    /// A pulse on `[start, start + width)`, or a doublet on `[start, start
    /// + 2 width)`.
    Pulse {
        /// First tick.
        start: u64,
        /// Width in ticks.
        width: u64,
        /// Height.
        amplitude: f64,
        /// A doublet (second half negative).
        doublet: bool,
    },
    /// A ramp from `start`, held after `end`.
    Ramp {
        /// First tick.
        start: u64,
        /// Last tick of the rise.
        end: Option<u64>,
        /// Per second.
        slope: f64,
    },
    /// A sine from `start`.
    Sine {
        /// First tick.
        start: u64,
        /// Amplitude.
        amplitude: f64,
        /// rad/s.
        omega: f64,
        /// rad.
        phase: f64,
    },
    /// A table in ticks.
    Table {
        /// `(tick, value)`, ticks non-decreasing.
        points: Vec<(u64, f64)>,
        /// Linear (else held).
        linear: bool,
    },
}

/// A validated signal: its shape and offset.
#[derive(Debug, Clone, PartialEq)]
pub struct Ready {
    /// The shape.
    pub shape: Shape,
    /// Added to the shape.
    pub offset: f64,
}

impl Default for StimulusConfig {
    /// The case study's pilot for the doublet runs: `eta_cmd` +0.1 rad on
    /// [0, 1) s, -0.1 rad on [1, 2) s; `thrust_cmd` 0 N.
    fn default() -> Self {
        let mut eta = signal("eta_cmd", "rad", Some("deg"), "pilot elevator command");
        eta.kind = Kind::Doublet;
        eta.amplitude = Some(0.1);
        eta.width = Some(1.0);
        let mut thrust = signal("thrust_cmd", "N", None, "thrust command");
        thrust.value = Some(0.0);
        StimulusConfig {
            name: "PilotDoublet".to_string(),
            description: Some(
                "The F-4E case study's pilot: a 0.1 rad elevator doublet (1 s each way), no thrust command"
                    .to_string(),
            ),
            tick: default_tick(),
            step: default_step(),
            stop_time: default_stop(),
            signals: vec![eta, thrust],
        }
    }
}

impl StimulusConfig {
    /// The case study's pilot for the step runs: `eta_cmd` 0.1 rad from the
    /// start on, `thrust_cmd` 0 N.
    pub fn pilot_step() -> Self {
        let mut cfg = StimulusConfig {
            name: "PilotStep".to_string(),
            description: Some(
                "The F-4E case study's pilot: a 0.1 rad elevator step at the start, no thrust command"
                    .to_string(),
            ),
            ..StimulusConfig::default()
        };
        let eta = &mut cfg.signals[0];
        eta.kind = Kind::Step;
        eta.width = None;
        cfg
    }

    /// Parses TOML text; `file` names the source in errors.
    pub fn from_toml(file: &str, text: &str) -> Result<Self, ConfigError> {
        fmi2::config::parse(file, text)
    }

    /// Reads and parses a file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ConfigError> {
        fmi2::config::read(path)
    }

    /// The configuration as TOML text (what the FMU ships in resources/).
    pub fn to_toml(&self) -> String {
        fmi2::config::write(self)
    }

    /// The unit definitions of the signals and, when a signal has a time
    /// setting (`start`, `width`, `end`: parameters in seconds), of `s`
    /// (from the one catalogue).
    pub fn unit_definitions(
        &self,
        file: &str,
    ) -> Result<Vec<fmi2::description::Unit>, ConfigError> {
        fmi2::units::definitions(
            file,
            self.signals
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    fmi2::units::Use::new(
                        format!("signals[{i}]"),
                        &s.unit,
                        &s.display_unit,
                        &s.base_unit,
                    )
                })
                .chain(
                    self.signals
                        .iter()
                        .any(|s| s.kind.fields().iter().any(|(f, _)| f.is_time()))
                        .then(|| fmi2::units::Use {
                            key: "signals".to_string(),
                            unit: Some("s"),
                            display_unit: None,
                            base_unit: None,
                        }),
                ),
        )
    }

    /// Checks everything; returns each signal ready to evaluate.
    pub fn validate(&self, file: &str) -> Result<Vec<Ready>, ConfigError> {
        check_model_name(file, &self.name)?;
        for (key, v) in [
            ("tick", self.tick),
            ("step", self.step),
            ("stop_time", self.stop_time),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(
                    file,
                    key,
                    format!("must be a positive number of seconds, got {v}"),
                ));
            }
        }
        if self.signals.is_empty() {
            return Err(ConfigError::new(
                file,
                "signals",
                "at least one signal is needed",
            ));
        }
        if self.signals.len() > MAX_SIGNALS {
            return Err(ConfigError::new(
                file,
                "signals",
                format!(
                    "{} signals is more than the limit of {MAX_SIGNALS}",
                    self.signals.len()
                ),
            ));
        }
        self.unit_definitions(file)?;
        let mut names = std::collections::HashSet::new();
        let mut out = Vec::with_capacity(self.signals.len());
        for (i, s) in self.signals.iter().enumerate() {
            let key = format!("signals[{i}]");
            if !is_identifier(&s.name) {
                return Err(ConfigError::new(
                    file,
                    &format!("{key}.name"),
                    format!(
                        "'{}' is not a usable variable name (letters, digits, underscores)",
                        s.name
                    ),
                ));
            }
            if !names.insert(&s.name) {
                return Err(ConfigError::new(
                    file,
                    &format!("{key}.name"),
                    format!("duplicate signal name '{}'", s.name),
                ));
            }
            out.push(ready(file, &key, s, self.tick)?);
        }
        Ok(out)
    }
}

/// Checks one signal and converts its times to ticks. `key` names it in
/// errors (`signals[0]`, or a parameter's name after the master set it).
pub fn ready(file: &str, key: &str, s: &SignalConfig, tick: f64) -> Result<Ready, ConfigError> {
    let err = |k: &str, reason: String| ConfigError::new(file, &format!("{key}.{k}"), reason);
    let takes = s.kind.fields();
    let list = || {
        let mut names: Vec<&str> = takes.iter().map(|(f, _)| f.name()).collect();
        if s.kind == Kind::Table {
            names = vec!["points", "interpolation"];
        }
        names.join(", ")
    };
    for f in Field::ALL {
        let given = s.field(f);
        let taken = takes.iter().find(|(g, _)| *g == f);
        match (given, taken) {
            (Some(_), None) => {
                return Err(err(
                    f.name(),
                    format!(
                        "a {} signal does not take it (it takes: {})",
                        s.kind.name(),
                        list()
                    ),
                ))
            }
            (None, Some((_, true))) => {
                return Err(err(
                    f.name(),
                    format!("a {} signal needs it", s.kind.name()),
                ))
            }
            (Some(v), _) if !v.is_finite() => {
                return Err(err(f.name(), format!("is not a finite number ({v})")))
            }
            _ => {}
        }
    }
    if s.kind != Kind::Table && (s.points.is_some() || s.interpolation.is_some()) {
        let k = if s.points.is_some() {
            "points"
        } else {
            "interpolation"
        };
        return Err(err(
            k,
            format!(
                "a {} signal does not take it (it takes: {})",
                s.kind.name(),
                list()
            ),
        ));
    }
    let ticks = |f: Field| -> Result<u64, ConfigError> {
        let v = s.value_of(f);
        if v < 0.0 {
            return Err(err(f.name(), format!("must not be negative, got {v}")));
        }
        to_ticks("", v, tick).map_err(|_| {
            err(
                f.name(),
                format!("{v} s is not a whole number of ticks of {tick} s"),
            )
        })
    };
    let v = |f: Field| s.value_of(f);
    let shape = match s.kind {
        Kind::Constant => Shape::Constant(v(Field::Value)),
        Kind::Step => Shape::Step {
            start: ticks(Field::Start)?,
            amplitude: v(Field::Amplitude),
        },
        Kind::Pulse | Kind::Doublet => {
            let width = ticks(Field::Width)?;
            if width == 0 {
                return Err(err("width", "must be positive".to_string()));
            }
            Shape::Pulse {
                start: ticks(Field::Start)?,
                width,
                amplitude: v(Field::Amplitude),
                doublet: s.kind == Kind::Doublet,
            }
        }
        Kind::Ramp => {
            let start = ticks(Field::Start)?;
            let end = match s.end {
                Some(_) => {
                    let e = ticks(Field::End)?;
                    if e < start {
                        return Err(err(
                            "end",
                            format!("{} s is before start {} s", v(Field::End), v(Field::Start)),
                        ));
                    }
                    Some(e)
                }
                None => None,
            };
            Shape::Ramp {
                start,
                end,
                slope: v(Field::Slope),
            }
        }
        Kind::Sine => {
            let f = v(Field::Frequency);
            if f <= 0.0 {
                return Err(err("frequency", format!("must be positive, got {f}")));
            }
            Shape::Sine {
                start: ticks(Field::Start)?,
                amplitude: v(Field::Amplitude),
                omega: 2.0 * std::f64::consts::PI * f,
                phase: v(Field::Phase),
            }
        }
        Kind::Table => {
            let Some(points) = &s.points else {
                return Err(err("points", "a table signal needs it".to_string()));
            };
            if points.is_empty() {
                return Err(err(
                    "points",
                    "a table needs at least one point".to_string(),
                ));
            }
            if points.len() > MAX_POINTS {
                return Err(err(
                    "points",
                    format!(
                        "{} points is more than the limit of {MAX_POINTS}",
                        points.len()
                    ),
                ));
            }
            let mut out: Vec<(u64, f64)> = Vec::with_capacity(points.len());
            for (j, [t, y]) in points.iter().enumerate() {
                let pk = format!("points[{j}]");
                if !(t.is_finite() && y.is_finite()) {
                    return Err(err(
                        &pk,
                        format!("[{t}, {y}] is not a pair of finite numbers"),
                    ));
                }
                if *t < 0.0 {
                    return Err(err(&pk, format!("time {t} s is before the start")));
                }
                let k = to_ticks("", *t, tick).map_err(|_| {
                    err(
                        &pk,
                        format!("time {t} s is not a whole number of ticks of {tick} s"),
                    )
                })?;
                if let Some((prev, _)) = out.last() {
                    if k < *prev {
                        return Err(err(
                            &pk,
                            format!("time {t} s goes back (times must not decrease)"),
                        ));
                    }
                    if out.len() >= 2 && out[out.len() - 2].0 == k {
                        return Err(err(
                            &pk,
                            format!("time {t} s appears three times (a jump takes two points)"),
                        ));
                    }
                }
                out.push((k, *y));
            }
            Shape::Table {
                points: out,
                linear: s.interpolation != Some(Interpolation::Hold),
            }
        }
    };
    Ok(Ready {
        shape,
        offset: v(Field::Offset),
    })
}
