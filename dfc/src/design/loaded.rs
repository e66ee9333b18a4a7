//! A controller config read as the core's [`MultirateLaw`] on a plant:
//! law outputs drive the plant inputs of the same name, measurements are
//! plant outputs, and each plant input is held by its converter for the
//! period given or, by default, the frame of the fastest group writing it.

use std::path::Path;

use fmu_controller::config::ControllerConfig;
use fmu_plant::config::Plant;
use sampled_data::multirate::{FeedbackGroup, MultirateLaw};
use sampled_data::DMatrix;

use super::{index_of, names, parse_pairs, positive};

/// A law as the config gives it and as the core sees it.
pub struct LoadedLaw {
    /// The config as written.
    pub cfg: ControllerConfig,
    /// The validated config.
    pub law: fmu_controller::config::Law,
    /// The core's law, with the inputs' holds.
    pub core: MultirateLaw,
    /// Each plant input's hold, in base frames.
    pub hold: Vec<usize>,
}

impl LoadedLaw {
    /// "eta every 0.0125 s, thrust every 0.05 s": each plant input's hold.
    pub fn holds_text(&self, inputs: &[String]) -> String {
        inputs
            .iter()
            .zip(&self.hold)
            .map(|(n, k)| format!("{n} every {} s", *k as f64 * self.cfg.base_period))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Reads `path` (default: the case-study law) against `plant`;
/// `schedule` holds are `input=period` pairs.
pub fn load_law(
    plant: &Plant,
    path: Option<&Path>,
    schedule: &[String],
) -> Result<LoadedLaw, String> {
    let sys = &plant.system;
    let (cfg, file) = match path {
        Some(p) => (
            ControllerConfig::from_file(p).map_err(|e| e.to_string())?,
            p.display().to_string(),
        ),
        None => (
            ControllerConfig::default(),
            "<default F-4E law>".to_string(),
        ),
    };
    let law = cfg.validate(&file).map_err(|e| e.to_string())?;
    let (inputs, outputs) = (names(&plant.config.inputs), names(&plant.config.outputs));
    let base = cfg.base_period;
    // Law outputs drive plant inputs of the same name; measurements are
    // plant outputs (y = C x + D u with D = 0 needed for state feedback).
    let d = sys.d();
    if let Some((i, j)) = (0..d.nrows())
        .flat_map(|i| (0..d.ncols()).map(move |j| (i, j)))
        .find(|&(i, j)| d[(i, j)] != 0.0)
    {
        return Err(format!(
            "the plant '{}' has D != 0 (output '{}' depends directly on input '{}'): a state-feedback law needs measurements y = C x",
            plant.config.name, outputs[i], inputs[j]
        ));
    }
    let out_to_input: Vec<usize> = cfg
        .outputs
        .iter()
        .map(|o| index_of("plant input (a law output)", &inputs, &o.name))
        .collect::<Result<_, _>>()?;
    let meas: Vec<usize> = cfg
        .measurements
        .iter()
        .map(|m| index_of("plant output (a law measurement)", &outputs, &m.name))
        .collect::<Result<_, _>>()?;
    let (n, m) = (sys.states(), sys.inputs());
    let mut groups = Vec::new();
    for g in &law.groups {
        let mut gain = DMatrix::zeros(m, n);
        for (r, &pi) in out_to_input.iter().enumerate() {
            for (c, &mi) in g.inputs.iter().enumerate() {
                let row = sys.c().row(meas[mi]);
                for k in 0..n {
                    gain[(pi, k)] += g.h[(r, c)] * row[k];
                }
            }
        }
        let mut mixing = DMatrix::zeros(m, g.g.ncols());
        for (r, &pi) in out_to_input.iter().enumerate() {
            for c in 0..g.g.ncols() {
                mixing[(pi, c)] = g.g[(r, c)];
            }
        }
        groups.push(FeedbackGroup {
            multiple: g.multiple as usize,
            gain,
            mixing,
        });
    }
    // The hold of each plant input: given, or the fastest group that
    // writes it.
    let mut hold = vec![0usize; m];
    for (pi, h) in hold.iter_mut().enumerate() {
        *h = law
            .groups
            .iter()
            .zip(&groups)
            .filter(|(_, fg)| {
                fg.gain.row(pi).iter().any(|v| *v != 0.0)
                    || fg.mixing.row(pi).iter().any(|v| *v != 0.0)
            })
            .map(|(g, _)| g.multiple as usize)
            .min()
            .unwrap_or(1);
    }
    for (name, period) in parse_pairs("--schedule", schedule)? {
        let i = index_of("input", &inputs, &name)?;
        positive("--schedule", period)?;
        let k = (period / base).round();
        if k < 1.0 || (k * base - period).abs() > 1e-9 * period {
            return Err(format!(
                "--schedule {name}={period}: not a whole multiple of the base period {base} s"
            ));
        }
        hold[i] = k as usize;
    }
    let delay = law.groups.iter().map(|g| g.delay).max().unwrap_or(0);
    let core = MultirateLaw::new(base, groups, delay)
        .and_then(|l| l.with_input_hold(hold.clone()))
        .map_err(|e| e.to_string())?;
    Ok(LoadedLaw {
        cfg,
        law,
        core,
        hold,
    })
}
