//! The plant's configuration file (TOML): names, units, matrices, initial
//! state and optional process noise. [`PlantConfig::default`] is the F-4E
//! case study at Mach 1.1, sea level.
//!
//! Parsing is strict: an unknown key is an error, and [`PlantConfig::validate`]
//! checks every dimension, number and name, reporting the file, the key
//! and the reason, before anything is built from it.

use serde::{Deserialize, Serialize};

use sampled_data::{Continuous, DMatrix};

pub use fmi2::config::ConfigError;
use fmi2::config::{check_model_name, is_identifier, matrix_rows};

/// One named signal: a state, an input or an output.
pub use fmi2::config::Signal as Channel;

/// Optional process noise: white noise of intensity `Qc` through `B_N`,
/// added exactly per step with the discrete covariance `Qd(h)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    /// Noise input matrix, states x noise channels.
    #[serde(rename = "B_N")]
    pub b_n: Vec<Vec<f64>>,
    /// Intensity, noise channels x noise channels, symmetric PSD.
    #[serde(rename = "Qc")]
    pub qc: Vec<Vec<f64>>,
    /// Seed of the generator (a run is reproducible bit for bit).
    pub seed: u32,
}

/// The whole configuration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantConfig {
    /// Model name and FMI model identifier (a C identifier).
    pub name: String,
    /// What the model is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Default communication step for the DefaultExperiment, seconds.
    #[serde(default = "default_step")]
    pub step: f64,
    /// Default stop time for the DefaultExperiment, seconds.
    #[serde(default = "default_stop")]
    pub stop_time: f64,
    /// The states, in the order of the matrices.
    pub states: Vec<Channel>,
    /// The inputs, in the order of the columns of B and D.
    pub inputs: Vec<Channel>,
    /// The outputs, in the order of the rows of C and D.
    pub outputs: Vec<Channel>,
    /// State matrix, rows.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// Input matrix, rows.
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    /// Output matrix, rows.
    #[serde(rename = "C")]
    pub c: Vec<Vec<f64>>,
    /// Feedthrough matrix, rows.
    #[serde(rename = "D")]
    pub d: Vec<Vec<f64>>,
    /// Initial state (zero when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x0: Option<Vec<f64>>,
    /// Process noise (none when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseConfig>,
}

fn default_step() -> f64 {
    0.0005
}
fn default_stop() -> f64 {
    10.0
}

fn ch(name: &str, unit: &str, display: Option<&str>, description: &str) -> Channel {
    Channel {
        name: name.to_string(),
        unit: Some(unit.to_string()),
        display_unit: display.map(str::to_string),
        base_unit: None,
        description: Some(description.to_string()),
    }
}

impl Default for PlantConfig {
    /// The F-4E at Mach 1.1, sea level: states u, w (m/s), q (rad/s),
    /// theta (rad); inputs elevator eta (rad) and thrust (N); C = I, D = 0.
    fn default() -> Self {
        PlantConfig {
            name: "Aircraft".to_string(),
            description: Some(
                "F-4E longitudinal dynamics at Mach 1.1, sea level (rigid body, stability axes)"
                    .to_string(),
            ),
            step: default_step(),
            stop_time: default_stop(),
            states: vec![
                ch("u", "m/s", None, "forward speed perturbation"),
                ch("w", "m/s", None, "normal speed perturbation"),
                ch("q", "rad/s", Some("deg/s"), "pitch rate"),
                ch("theta", "rad", Some("deg"), "pitch attitude"),
            ],
            inputs: vec![
                ch("eta", "rad", Some("deg"), "elevator deflection"),
                ch("thrust", "N", None, "thrust perturbation"),
            ],
            outputs: vec![
                ch("u", "m/s", None, "forward speed perturbation"),
                ch("w", "m/s", None, "normal speed perturbation"),
                ch("q", "rad/s", Some("deg/s"), "pitch rate"),
                ch("theta", "rad", Some("deg"), "pitch attitude"),
            ],
            a: vec![
                vec![-0.068, -0.011, 0.0, -9.81],
                vec![0.023, -2.1, 375.0, 0.0],
                vec![0.011, -0.16, -2.2, 0.0],
                vec![0.0, 0.0, 1.0, 0.0],
            ],
            b: vec![
                vec![-0.41, 1.0],
                vec![-77.0, -0.09],
                vec![-61.0, -0.11],
                vec![0.0, 0.0],
            ],
            c: (0..4)
                .map(|i| (0..4).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
                .collect(),
            d: vec![vec![0.0; 2]; 4],
            x0: None,
            noise: None,
        }
    }
}

/// A validated plant: everything the FMU needs, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// The configuration it came from.
    pub config: PlantConfig,
    /// The quadruple.
    pub system: Continuous,
    /// Initial state.
    pub x0: Vec<f64>,
    /// `(B_N, Qc, seed)` when noise is configured.
    pub noise: Option<(DMatrix<f64>, DMatrix<f64>, u32)>,
    /// The unit definitions of every unit the signals use (from the one
    /// catalogue, [`fmi2::units`]).
    pub units: Vec<fmi2::description::Unit>,
}

impl PlantConfig {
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

    /// Checks everything and builds the plant. `file` names the source in
    /// errors.
    pub fn validate(&self, file: &str) -> Result<Plant, ConfigError> {
        let err = |key: &str, reason: String| ConfigError {
            file: file.to_string(),
            key: key.to_string(),
            reason,
        };
        check_model_name(file, &self.name)?;
        fmi2::config::check_lists(
            file,
            &[
                ("states", self.states.len()),
                ("inputs", self.inputs.len()),
                ("outputs", self.outputs.len()),
            ],
        )?;
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(err(
                "step",
                format!("must be a positive number of seconds, got {}", self.step),
            ));
        }
        if !(self.stop_time.is_finite() && self.stop_time > 0.0) {
            return Err(err(
                "stop_time",
                format!(
                    "must be a positive number of seconds, got {}",
                    self.stop_time
                ),
            ));
        }
        let (n, m, p) = (self.states.len(), self.inputs.len(), self.outputs.len());
        if n == 0 {
            return Err(err(
                "states",
                "the plant needs at least one state".to_string(),
            ));
        }
        let mut seen = std::collections::HashMap::new();
        for (list, key) in [(&self.inputs, "inputs"), (&self.outputs, "outputs")] {
            for (i, c) in list.iter().enumerate() {
                let here = format!("{key}[{i}].name");
                if !is_variable_name(&c.name) {
                    return Err(err(&here, format!("'{}' is not a usable variable name (letters, digits and underscores, not starting with a digit)", c.name)));
                }
                if let Some(prev) = seen.insert(c.name.clone(), here.clone()) {
                    return Err(err(
                        &here,
                        format!("duplicate name '{}' (also {prev})", c.name),
                    ));
                }
            }
        }
        let mut state_names = std::collections::HashSet::new();
        for (i, s) in self.states.iter().enumerate() {
            if !state_names.insert(&s.name) {
                return Err(err(
                    &format!("states[{i}].name"),
                    format!("duplicate state name '{}'", s.name),
                ));
            }
        }
        let units = fmi2::units::definitions(
            file,
            [
                (&self.states, "states"),
                (&self.inputs, "inputs"),
                (&self.outputs, "outputs"),
            ]
            .into_iter()
            .flat_map(|(list, key)| {
                list.iter()
                    .enumerate()
                    .map(move |(i, c)| c.unit_use(format!("{key}[{i}]")))
            }),
        )?;
        let a = matrix(file, "A", &self.a, n, n, "states x states")?;
        let b = matrix(file, "B", &self.b, n, m, "states x inputs")?;
        let c = matrix(file, "C", &self.c, p, n, "outputs x states")?;
        let d = matrix(file, "D", &self.d, p, m, "outputs x inputs")?;
        let x0 = match &self.x0 {
            None => vec![0.0; n],
            Some(v) => {
                if v.len() != n {
                    return Err(err(
                        "x0",
                        format!("has {} entries but there are {n} states", v.len()),
                    ));
                }
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(err(
                        &format!("x0[{i}]"),
                        format!("is not a finite number ({})", v[i]),
                    ));
                }
                v.clone()
            }
        };
        let noise = match &self.noise {
            None => None,
            Some(nc) => {
                let k = nc.qc.len();
                let bn = matrix(
                    file,
                    "noise.B_N",
                    &nc.b_n,
                    n,
                    k,
                    "states x noise channels (as many as the rows of Qc)",
                )?;
                let qc = matrix(
                    file,
                    "noise.Qc",
                    &nc.qc,
                    k,
                    k,
                    "noise channels x noise channels",
                )?;
                sampled_data::noise::psd_factor("Qc", &qc).map_err(|e| {
                    err(
                        "noise.Qc",
                        e.to_string().trim_start_matches("Qc: ").to_string(),
                    )
                })?;
                Some((bn, qc, nc.seed))
            }
        };
        let system = Continuous::new(a, b, c, d).map_err(|e| err("matrices", e.to_string()))?;
        Ok(Plant {
            config: self.clone(),
            system,
            x0,
            noise,
            units,
        })
    }
}

/// Builds a matrix from rows, checking the shape and every entry.
fn matrix(
    file: &str,
    key: &str,
    rows: &[Vec<f64>],
    r: usize,
    c: usize,
    shape: &str,
) -> Result<DMatrix<f64>, ConfigError> {
    Ok(DMatrix::from_row_slice(
        r,
        c,
        &matrix_rows(file, key, rows, r, c, shape)?,
    ))
}

fn is_variable_name(s: &str) -> bool {
    is_identifier(s)
}
