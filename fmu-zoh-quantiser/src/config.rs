//! The ZohQuantiser's configuration file (TOML): one entry per channel with
//! its sampling period and offset, wordlength, range, rounding and
//! overflow. [`ZohConfig::adc`] and [`ZohConfig::dac`] are the F-4E case
//! study's converters.

use serde::{Deserialize, Serialize};

pub use fmi2::config::ConfigError;
use fmi2::config::{check_model_name, is_identifier};
use sampled_data::multirate::to_ticks;
use sampled_data::quantise::{Overflow, Quantiser, Rounding};

/// A wordlength: a number of bits, or `"none"` for the ideal sampler.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Bits {
    /// W bits, 1 to 32.
    Bits(u32),
    /// `"none"`: the classical ideal sampler and hold.
    Ideal(IdealTag),
}

/// The literal `"none"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IdealTag {
    /// No quantisation.
    None,
}

/// Rounding names in the file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoundingName {
    /// Nearest level.
    Nearest,
    /// Level at or below.
    Floor,
    /// Level toward zero.
    TowardZero,
}

/// Overflow names in the file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OverflowName {
    /// Clamp.
    Saturate,
    /// Wrap modulo 2^W.
    Wrap,
}

/// One channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelConfig {
    /// Input name; the outputs are `<name>_out` and `<name>_code`.
    pub name: String,
    /// Unit of the signal (a catalogue unit, see [`fmi2::units`]).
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
    /// Sampling period in seconds; 0 samples at every communication point.
    pub period: f64,
    /// Offset of the first sample after the start, seconds (non-synchronous
    /// sampling).
    #[serde(default)]
    pub offset: f64,
    /// Wordlength.
    pub bits: Bits,
    /// Bottom of the range (level 0).
    pub min: f64,
    /// Top of the range (excluded).
    pub max: f64,
    /// Rounding.
    #[serde(default = "nearest")]
    pub rounding: RoundingName,
    /// Overflow.
    #[serde(default = "saturate")]
    pub overflow: OverflowName,
}

fn nearest() -> RoundingName {
    RoundingName::Nearest
}
fn saturate() -> OverflowName {
    OverflowName::Saturate
}
fn default_tick() -> f64 {
    1e-6
}

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZohConfig {
    /// Model name and identifier.
    pub name: String,
    /// What it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Time resolution in seconds: every period, offset and step is a
    /// whole number of ticks.
    #[serde(default = "default_tick")]
    pub tick: f64,
    /// The channels.
    pub channels: Vec<ChannelConfig>,
}

fn channel(
    name: &str,
    (unit, display): (&str, Option<&str>),
    period: f64,
    min: f64,
    max: f64,
    description: &str,
) -> ChannelConfig {
    ChannelConfig {
        name: name.to_string(),
        unit: Some(unit.to_string()),
        display_unit: display.map(str::to_string),
        base_unit: None,
        description: Some(description.to_string()),
        period,
        offset: 0.0,
        bits: Bits::Bits(12),
        min,
        max,
        rounding: RoundingName::Nearest,
        overflow: OverflowName::Saturate,
    }
}

impl ZohConfig {
    /// The case-study ADC: the four F-4E states, w and q every 12.5 ms, u
    /// and theta every 50 ms, 12 bits. Ranges: u [-50, 50) m/s, w [-100,
    /// 100) m/s, q [-2, 2) rad/s, theta [-1, 1) rad, wider than the
    /// responses to the 0.1 rad step and doublet of the case study.
    pub fn adc() -> Self {
        ZohConfig {
            name: "ADC".to_string(),
            description: Some(
                "Analogue-to-digital converters of the F-4E flight control computer".to_string(),
            ),
            tick: default_tick(),
            channels: vec![
                channel("u", ("m/s", None), 0.05, -50.0, 50.0, "forward speed"),
                channel("w", ("m/s", None), 0.0125, -100.0, 100.0, "normal speed"),
                channel(
                    "q",
                    ("rad/s", Some("deg/s")),
                    0.0125,
                    -2.0,
                    2.0,
                    "pitch rate",
                ),
                channel(
                    "theta",
                    ("rad", Some("deg")),
                    0.05,
                    -1.0,
                    1.0,
                    "pitch attitude",
                ),
            ],
        }
    }

    /// The case-study DAC: elevator every 12.5 ms over [-0.5, 0.5) rad,
    /// thrust every 50 ms over [-10, 10) N, 12 bits (the model's thrust input:
    /// 1 N gives 1 m/s^2 of forward acceleration, and the decoupling law
    /// commands 0.23 N per m/s, so a few newtons span the loop's signals).
    pub fn dac() -> Self {
        ZohConfig {
            name: "DAC".to_string(),
            description: Some(
                "Digital-to-analogue converters of the F-4E flight control computer".to_string(),
            ),
            tick: default_tick(),
            channels: vec![
                channel(
                    "eta",
                    ("rad", Some("deg")),
                    0.0125,
                    -0.5,
                    0.5,
                    "elevator command",
                ),
                channel("thrust", ("N", None), 0.05, -10.0, 10.0, "thrust command"),
            ],
        }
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

    /// The unit definitions of the channels (from the one catalogue).
    pub fn unit_definitions(
        &self,
        file: &str,
    ) -> Result<Vec<fmi2::description::Unit>, ConfigError> {
        fmi2::units::definitions(
            file,
            self.channels.iter().enumerate().map(|(i, c)| {
                fmi2::units::Use::new(
                    format!("channels[{i}]"),
                    &c.unit,
                    &c.display_unit,
                    &c.base_unit,
                )
            }),
        )
    }

    /// Checks everything; returns the channels ready to run.
    pub fn validate(&self, file: &str) -> Result<Vec<Channel>, ConfigError> {
        check_model_name(file, &self.name)?;
        if !(self.tick.is_finite() && self.tick > 0.0) {
            return Err(ConfigError::new(
                file,
                "tick",
                format!("must be a positive number of seconds, got {}", self.tick),
            ));
        }
        if self.channels.is_empty() {
            return Err(ConfigError::new(
                file,
                "channels",
                "at least one channel is needed",
            ));
        }
        fmi2::config::check_lists(file, &[("channels", self.channels.len())])?;
        self.unit_definitions(file)?;
        let mut names = std::collections::HashSet::new();
        let mut out = Vec::new();
        for (i, c) in self.channels.iter().enumerate() {
            let key = |k: &str| format!("channels[{i}].{k}");
            if !is_identifier(&c.name) {
                return Err(ConfigError::new(
                    file,
                    &key("name"),
                    format!("'{}' is not a usable variable name", c.name),
                ));
            }
            if !names.insert(c.name.clone()) {
                return Err(ConfigError::new(
                    file,
                    &key("name"),
                    format!("duplicate channel name '{}'", c.name),
                ));
            }
            let period = to_ticks("", c.period, self.tick).map_err(|e| {
                ConfigError::new(
                    file,
                    &key("period"),
                    e.to_string().trim_start_matches(": ").to_string(),
                )
            })?;
            let offset = to_ticks("", c.offset, self.tick).map_err(|e| {
                ConfigError::new(
                    file,
                    &key("offset"),
                    e.to_string().trim_start_matches(": ").to_string(),
                )
            })?;
            if period > 0 && offset >= period {
                return Err(ConfigError::new(
                    file,
                    &key("offset"),
                    format!("{} s must be less than the period {} s", c.offset, c.period),
                ));
            }
            if !(c.min.is_finite() && c.max.is_finite() && c.min < c.max) {
                return Err(ConfigError::new(
                    file,
                    &key("min"),
                    format!(
                        "the range needs finite min < max, got [{}, {}]",
                        c.min, c.max
                    ),
                ));
            }
            // An ideal channel saturates at the range too: its width must
            // be a number.
            if !(c.max - c.min).is_finite() {
                return Err(ConfigError::new(
                    file,
                    &key("min"),
                    format!(
                        "the range's width max - min overflows, got [{:?}, {:?}]",
                        c.min, c.max
                    ),
                ));
            }
            let quantiser = match c.bits {
                Bits::Ideal(_) => None,
                Bits::Bits(w) => {
                    let rounding = match c.rounding {
                        RoundingName::Nearest => Rounding::Nearest,
                        RoundingName::Floor => Rounding::Floor,
                        RoundingName::TowardZero => Rounding::TowardZero,
                    };
                    let overflow = match c.overflow {
                        OverflowName::Saturate => Overflow::Saturate,
                        OverflowName::Wrap => Overflow::Wrap,
                    };
                    if !(1..=32).contains(&w) {
                        return Err(ConfigError::new(
                            file,
                            &key("bits"),
                            format!("must be between 1 and 32, or \"none\", got {w}"),
                        ));
                    }
                    Some(
                        Quantiser::new(w, c.min, c.max, rounding, overflow)
                            .map_err(|e| ConfigError::new(file, &key("min"), e.to_string()))?,
                    )
                }
            };
            out.push(Channel {
                name: c.name.clone(),
                period,
                offset,
                quantiser,
            });
        }
        // Under FMI 3.0 each distinct schedule is a clock.
        let mut schedules: Vec<(u64, u64)> = out
            .iter()
            .filter(|c| c.period > 0)
            .map(|c| (c.period, c.offset))
            .collect();
        schedules.sort_unstable();
        schedules.dedup();
        if schedules.len() > fmi_export::MAX_CLOCKS {
            return Err(ConfigError::new(
                file,
                "channels",
                format!(
                    "{} distinct sample schedules (period, offset): each is an FMI 3.0 clock, and an FMU has at most {}",
                    schedules.len(),
                    fmi_export::MAX_CLOCKS
                ),
            ));
        }
        Ok(out)
    }
}

/// A validated channel, in ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Input name.
    pub name: String,
    /// Period in ticks (0: every communication point).
    pub period: u64,
    /// Offset in ticks.
    pub offset: u64,
    /// The quantiser, `None` for the ideal sampler.
    pub quantiser: Option<Quantiser>,
}
