//! The MultirateController's configuration file (TOML): base period,
//! measured inputs, commands, outputs with limits, and the groups of the
//! law. [`ControllerConfig::default`] is the F-4E case-study law.

use serde::{Deserialize, Serialize};

pub use fmi2::config::ConfigError;
use fmi2::config::{check_model_name, is_identifier, matrix_rows};
use sampled_data::multirate::to_ticks;
use sampled_data::quantise::{Overflow, Quantiser, Rounding};
use sampled_data::DMatrix;

/// A named input (measurement or command).
pub use fmi2::config::Signal;

/// An output with optional limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Variable name.
    pub name: String,
    /// Unit (a catalogue unit, see [`fmi2::units`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Display unit (a catalogue unit of the same dimension).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    /// The unit's definition, for a unit the catalogue lacks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<fmi2::units::BaseUnitSpec>,
    /// What it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Lower limit (none when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Upper limit (none when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

/// One group of the law.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupConfig {
    /// Name, for messages and documentation.
    pub name: String,
    /// Update period in base frames (give this or `period`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multiple: Option<u32>,
    /// Update period in seconds, a whole multiple of the base period (give
    /// this or `multiple`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<f64>,
    /// The measured inputs it reads, by name.
    pub inputs: Vec<String>,
    /// Gain onto the outputs: outputs x group inputs.
    #[serde(rename = "H")]
    pub h: Vec<Vec<f64>>,
    /// Command mixing: outputs x commands.
    #[serde(rename = "G")]
    pub g: Vec<Vec<f64>>,
    /// Computational delay in base frames.
    #[serde(default)]
    pub delay: u32,
}

fn default_tick() -> f64 {
    1e-6
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Model name and identifier.
    pub name: String,
    /// What it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Time resolution in seconds.
    #[serde(default = "default_tick")]
    pub tick: f64,
    /// Base frame period h_b in seconds.
    pub base_period: f64,
    /// Measured inputs y.
    pub measurements: Vec<Signal>,
    /// Commands v.
    pub commands: Vec<Signal>,
    /// Outputs u.
    pub outputs: Vec<Output>,
    /// The groups.
    pub groups: Vec<GroupConfig>,
    /// Finite-wordlength arithmetic of the flight computer (double
    /// precision when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arithmetic: Option<Arithmetic>,
}

/// Fixed-point arithmetic of the DADT computer: every gain is stored with
/// `coefficient_bits` (two's complement over the smallest power-of-two
/// range that holds the largest gain), and every contribution and output is
/// rounded to `accumulator_bits` over the smallest power-of-two range that
/// holds the output limits, saturating. Rounding as in the converters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arithmetic {
    /// Bits of every stored coefficient.
    pub coefficient_bits: u32,
    /// Bits of the accumulator.
    pub accumulator_bits: u32,
    /// Rounding: `nearest`, `floor` or `toward_zero`.
    #[serde(default = "nearest")]
    pub rounding: String,
}

fn nearest() -> String {
    "nearest".to_string()
}

fn sig(name: &str, (unit, display): (&str, Option<&str>), description: &str) -> Signal {
    Signal {
        name: name.to_string(),
        unit: Some(unit.to_string()),
        display_unit: display.map(str::to_string),
        base_unit: None,
        description: Some(description.to_string()),
    }
}

impl Default for ControllerConfig {
    /// The F-4E law: stability augmentation every 12.5 ms (H1, eta = ... +
    /// 0.12 q), speed/attitude decoupling every 50 ms (H2) carrying the
    /// pilot's commands (mixing I; the study does not publish it), no delay.
    /// u = v - H y. Outputs limited to the DAC ranges.
    fn default() -> Self {
        let states = ["u", "w", "q", "theta"];
        ControllerConfig {
            name: "MultirateController".to_string(),
            description: Some("F-4E dual-rate flight control law (stability augmentation at 80 Hz, decoupling at 20 Hz)".to_string()),
            tick: default_tick(),
            base_period: 0.0125,
            measurements: vec![sig("u", ("m/s", None), "measured forward speed"), sig("w", ("m/s", None), "measured normal speed"), sig("q", ("rad/s", Some("deg/s")), "measured pitch rate"), sig("theta", ("rad", Some("deg")), "measured pitch attitude")],
            commands: vec![sig("eta_cmd", ("rad", Some("deg")), "pilot elevator command"), sig("thrust_cmd", ("N", None), "thrust command")],
            outputs: vec![
                Output { name: "eta".to_string(), unit: Some("rad".to_string()), display_unit: Some("deg".to_string()), base_unit: None, description: Some("elevator demand".to_string()), min: Some(-0.5), max: Some(0.5) },
                Output { name: "thrust".to_string(), unit: Some("N".to_string()), display_unit: None, base_unit: None, description: Some("thrust demand".to_string()), min: Some(-10.0), max: Some(10.0) },
            ],
            groups: vec![
                GroupConfig {
                    name: "stability_augmentation".to_string(),
                    multiple: Some(1),
                    period: None,
                    inputs: states.iter().map(|s| s.to_string()).collect(),
                    h: vec![vec![0.0, 0.0, -0.12, 0.0], vec![0.0, 0.0, 0.0, 0.0]],
                    g: vec![vec![0.0, 0.0], vec![0.0, 0.0]],
                    delay: 0,
                },
                GroupConfig {
                    name: "decoupling".to_string(),
                    multiple: Some(4),
                    period: None,
                    inputs: states.iter().map(|s| s.to_string()).collect(),
                    h: vec![vec![0.0, 0.0, -0.034, -1.27], vec![0.23, 0.0, 0.0, 0.0]],
                    g: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
                    delay: 0,
                },
            ],
            arithmetic: None,
        }
    }
}

/// The distinct update periods of `groups`, in frames, ascending: one
/// FMI 3.0 clock each.
pub fn clock_multiples(groups: &[Group]) -> Vec<u64> {
    let mut multiples: Vec<u64> = groups.iter().map(|g| g.multiple).collect();
    multiples.sort_unstable();
    multiples.dedup();
    multiples
}

/// A validated group.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Name.
    pub name: String,
    /// Period in frames.
    pub multiple: u64,
    /// Indices of the measurements it reads.
    pub inputs: Vec<usize>,
    /// outputs x inputs.
    pub h: DMatrix<f64>,
    /// outputs x commands.
    pub g: DMatrix<f64>,
    /// Delay in frames.
    pub delay: usize,
}

/// A validated law.
#[derive(Debug, Clone, PartialEq)]
pub struct Law {
    /// Ticks per frame.
    pub frame_ticks: u64,
    /// The groups.
    pub groups: Vec<Group>,
    /// (min, max) per output.
    pub limits: Vec<(f64, f64)>,
    /// `(coefficient, accumulator)` quantisers of the fixed-point
    /// arithmetic, when configured.
    pub arithmetic: Option<(Quantiser, Quantiser)>,
}

impl ControllerConfig {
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

    /// The unit definitions of the measurements, commands and outputs
    /// (from the one catalogue).
    pub fn unit_definitions(
        &self,
        file: &str,
    ) -> Result<Vec<fmi2::description::Unit>, ConfigError> {
        let signals = [
            ("measurements", &self.measurements),
            ("commands", &self.commands),
        ]
        .into_iter()
        .flat_map(|(list, items)| {
            items
                .iter()
                .enumerate()
                .map(move |(i, s)| s.unit_use(format!("{list}[{i}]")))
        });
        let outputs = self.outputs.iter().enumerate().map(|(i, o)| {
            fmi2::units::Use::new(
                format!("outputs[{i}]"),
                &o.unit,
                &o.display_unit,
                &o.base_unit,
            )
        });
        fmi2::units::definitions(file, signals.chain(outputs))
    }

    /// Checks everything; returns the law ready to run.
    pub fn validate(&self, file: &str) -> Result<Law, ConfigError> {
        check_model_name(file, &self.name)?;
        fmi2::config::check_lists(
            file,
            &[
                ("measurements", self.measurements.len()),
                ("commands", self.commands.len()),
                ("outputs", self.outputs.len()),
            ],
        )?;
        if self.groups.len() > fmi2::limits::MAX_GROUPS {
            return Err(ConfigError::new(
                file,
                "groups",
                format!(
                    "{} groups is more than the limit of {}",
                    self.groups.len(),
                    fmi2::limits::MAX_GROUPS
                ),
            ));
        }
        let frame_ticks = to_ticks("", self.base_period, self.tick).map_err(|e| {
            ConfigError::new(
                file,
                "base_period",
                e.to_string().trim_start_matches(": ").to_string(),
            )
        })?;
        if frame_ticks == 0 {
            return Err(ConfigError::new(file, "base_period", "must be positive"));
        }
        let mut names = std::collections::HashMap::new();
        let lists: [(&str, Vec<&str>); 3] = [
            (
                "measurements",
                self.measurements.iter().map(|s| s.name.as_str()).collect(),
            ),
            (
                "commands",
                self.commands.iter().map(|s| s.name.as_str()).collect(),
            ),
            (
                "outputs",
                self.outputs.iter().map(|s| s.name.as_str()).collect(),
            ),
        ];
        for (list, items) in &lists {
            for (i, n) in items.iter().enumerate() {
                let key = format!("{list}[{i}].name");
                if !is_identifier(n) {
                    return Err(ConfigError::new(
                        file,
                        &key,
                        format!("'{n}' is not a usable variable name"),
                    ));
                }
                if let Some(prev) = names.insert(n.to_string(), key.clone()) {
                    return Err(ConfigError::new(
                        file,
                        &key,
                        format!("duplicate name '{n}' (also {prev})"),
                    ));
                }
            }
        }
        self.unit_definitions(file)?;
        let (m, p) = (self.outputs.len(), self.commands.len());
        if m == 0 {
            return Err(ConfigError::new(
                file,
                "outputs",
                "at least one output is needed",
            ));
        }
        if self.groups.is_empty() {
            return Err(ConfigError::new(
                file,
                "groups",
                "at least one group is needed",
            ));
        }
        let mut limits = Vec::new();
        for (i, o) in self.outputs.iter().enumerate() {
            let (lo, hi) = (
                o.min.unwrap_or(f64::NEG_INFINITY),
                o.max.unwrap_or(f64::INFINITY),
            );
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(ConfigError::new(
                    file,
                    &format!("outputs[{i}].min"),
                    format!("the limits need min < max, got [{lo}, {hi}]"),
                ));
            }
            limits.push((lo, hi));
        }
        let mut groups = Vec::new();
        for (gi, g) in self.groups.iter().enumerate() {
            let key = |k: &str| format!("groups[{gi}].{k}");
            let multiple = match (g.multiple, g.period) {
                (Some(_), Some(_)) => {
                    return Err(ConfigError::new(
                        file,
                        &key("period"),
                        "give either multiple or period, not both",
                    ))
                }
                (None, None) => {
                    return Err(ConfigError::new(
                        file,
                        &key("multiple"),
                        "missing: give the group's multiple of the base period, or its period",
                    ))
                }
                (Some(0), None) => {
                    return Err(ConfigError::new(
                        file,
                        &key("multiple"),
                        "must be a positive whole number of base periods, got 0",
                    ))
                }
                (Some(n), None) => n as u64,
                (None, Some(p)) => {
                    sampled_data::multirate::multiple_of("period", p, self.base_period).map_err(
                        |e| {
                            ConfigError::new(
                                file,
                                &key("period"),
                                e.to_string().trim_start_matches("period = ").to_string(),
                            )
                        },
                    )? as u64
                }
            };
            let inputs = g
                .inputs
                .iter()
                .enumerate()
                .map(|(j, n)| {
                    self.measurements
                        .iter()
                        .position(|s| &s.name == n)
                        .ok_or_else(|| {
                            let known: Vec<&str> =
                                self.measurements.iter().map(|s| s.name.as_str()).collect();
                            ConfigError::new(
                                file,
                                &format!("groups[{gi}].inputs[{j}]"),
                                format!("unknown measurement '{n}' (known: {})", known.join(", ")),
                            )
                        })
                })
                .collect::<Result<Vec<_>, _>>()?;
            // The delay line holds `delay` vectors of the outputs: checked
            // before anything allocates it.
            if g.delay > fmi2::limits::MAX_DELAY_FRAMES {
                return Err(ConfigError::new(
                    file,
                    &key("delay"),
                    format!(
                        "{} base frames is more than the limit of {}",
                        g.delay,
                        fmi2::limits::MAX_DELAY_FRAMES
                    ),
                ));
            }
            let k = inputs.len();
            let h = DMatrix::from_row_slice(
                m,
                k,
                &matrix_rows(file, &key("H"), &g.h, m, k, "outputs x group inputs")?,
            );
            let gm = DMatrix::from_row_slice(
                m,
                p,
                &matrix_rows(file, &key("G"), &g.g, m, p, "outputs x commands")?,
            );
            groups.push(Group {
                name: g.name.clone(),
                multiple,
                inputs,
                h,
                g: gm,
                delay: g.delay as usize,
            });
        }
        let arithmetic = match &self.arithmetic {
            None => None,
            Some(a) => {
                let rounding = match a.rounding.as_str() {
                    "nearest" => Rounding::Nearest,
                    "floor" => Rounding::Floor,
                    "toward_zero" => Rounding::TowardZero,
                    other => {
                        return Err(ConfigError::new(
                            file,
                            "arithmetic.rounding",
                            format!(
                                "unknown rounding '{other}' (known: nearest, floor, toward_zero)"
                            ),
                        ))
                    }
                };
                let biggest = groups
                    .iter()
                    .flat_map(|g| g.h.iter().chain(g.g.iter()))
                    .fold(0.0f64, |m, v| m.max(v.abs()));
                let limit = limits
                    .iter()
                    .fold(0.0f64, |m, (lo, hi)| m.max(lo.abs()).max(hi.abs()));
                if !limit.is_finite() {
                    return Err(ConfigError::new(
                        file,
                        "arithmetic.accumulator_bits",
                        "a fixed-point accumulator needs finite min and max limits on every output",
                    ));
                }
                let range = |x: f64| 2f64.powi(x.max(f64::MIN_POSITIVE).log2().ceil() as i32 + 1);
                let make = |bits: u32, span: f64, key: &str| {
                    Quantiser::new(bits, -span / 2.0, span / 2.0, rounding, Overflow::Saturate)
                        .map_err(|e| ConfigError::new(file, key, e.to_string()))
                };
                Some((
                    make(
                        a.coefficient_bits,
                        range(biggest),
                        "arithmetic.coefficient_bits",
                    )?,
                    make(
                        a.accumulator_bits,
                        range(limit),
                        "arithmetic.accumulator_bits",
                    )?,
                ))
            }
        };
        // Under FMI 3.0 each distinct update period is a clock.
        let multiples = clock_multiples(&groups);
        if multiples.len() > fmi_export::MAX_CLOCKS {
            return Err(ConfigError::new(
                file,
                "groups",
                format!(
                    "{} distinct update periods: each is an FMI 3.0 clock, and an FMU has at most {}",
                    multiples.len(),
                    fmi_export::MAX_CLOCKS
                ),
            ));
        }
        Ok(Law {
            arithmetic,
            frame_ticks,
            groups,
            limits,
        })
    }
}
