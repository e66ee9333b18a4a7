//! The study file: what system to run, which factors to vary and how,
//! what to measure, and where the results go; and the cases it makes.
//!
//! A study is TOML, read strictly (unknown keys are errors that name the
//! line). Paths in it are relative to the study file's folder. Every case
//! is a pure function of the study and the case's index: its factor
//! values and its seed are computed from the study seed and the index
//! alone, so that a case run twice, on any worker or machine, is the same
//! case.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use toml::Spanned;

use super::rng::{case_seed, Rng};

/// A study as read from its file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// The system: an `.ssp`, `.ssd` or `.fmu`, relative to the study file.
    pub system: String,
    /// Stop time, seconds.
    pub stop: f64,
    /// Communication step (default: as `dfc simulate` chooses).
    #[serde(default)]
    pub step: Option<f64>,
    /// `gauss-seidel` (default) or `jacobi`.
    #[serde(default)]
    pub mode: Option<String>,
    /// The study seed every case seed derives from.
    #[serde(default)]
    pub seed: u64,
    /// `name=value` settings of every case, as `--set`.
    #[serde(default)]
    pub set: Vec<String>,
    /// An input table (CSV) that drives every case: the stimulus.
    #[serde(default)]
    pub input: Option<String>,
    /// The folder for results, summary and plots (default: the study
    /// file's name without `.toml`, beside it).
    #[serde(default)]
    pub out: Option<String>,
    /// How many worker threads (default: one per core).
    #[serde(default)]
    pub workers: Option<usize>,
    /// How the cases are chosen.
    pub design: Design,
    /// What varies.
    #[serde(default)]
    pub factors: Vec<Factor>,
    /// What each case measures.
    #[serde(default)]
    pub metrics: Vec<Metric>,
}

/// How the cases are chosen.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// `grid`, `latin-hypercube` or `monte-carlo`.
    pub kind: Spanned<String>,
    /// The number of cases (Latin hypercube and Monte Carlo).
    #[serde(default)]
    pub samples: Option<usize>,
    /// The seed of the sampling (default: the study seed).
    #[serde(default)]
    pub seed: Option<u64>,
}

/// One factor: a value `--set` reaches, a scaling of a parameter's start
/// value, or the variable that takes each case's seed.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Factor {
    /// A system input or `comp.var` whose value the case sets.
    #[serde(default)]
    pub name: Option<Spanned<String>>,
    /// A Real parameter whose start value the case multiplies.
    #[serde(default)]
    pub scale: Option<Spanned<String>>,
    /// An Integer variable that takes the case's seed.
    #[serde(default)]
    pub seed: Option<Spanned<String>>,
    /// A component whose FMU each case rebuilds with `key` of its
    /// config.toml set to the level (a converter's bits, a period).
    #[serde(default)]
    pub rebuild: Option<Spanned<String>>,
    /// The config key a rebuild factor sets: `channels.bits` (every
    /// channel), `channels[1].period`, `base_period`.
    #[serde(default)]
    pub key: Option<String>,
    /// The levels (a grid takes each; the samplers choose among them).
    #[serde(default)]
    pub values: Option<Vec<toml::Value>>,
    /// `[low, high]`: the samplers draw uniformly from it.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
}

/// One metric, computed from one recorded variable of each case.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Metric {
    /// Column name in the results.
    pub name: Spanned<String>,
    /// What is measured (see [`MetricKind`]).
    pub kind: Spanned<String>,
    /// The variable, `comp.var` (every kind but `damping`).
    #[serde(default)]
    pub variable: Option<Spanned<String>>,
    /// The plant component (`damping`).
    #[serde(default)]
    pub plant: Option<String>,
    /// The controller component (`damping`).
    #[serde(default)]
    pub law: Option<String>,
    /// Only the samples at or after this time count.
    #[serde(default)]
    pub after: Option<f64>,
    /// Settling band, relative to the final value.
    #[serde(default)]
    pub band: Option<f64>,
    /// Divergence limit on |value|.
    #[serde(default)]
    pub limit: Option<f64>,
}

/// What a metric measures.
#[derive(Debug, Clone, PartialEq)]
pub enum MetricKind {
    /// The largest |value|.
    Peak,
    /// The root mean square.
    Rms,
    /// The largest value less the smallest.
    PeakToPeak,
    /// The last value.
    Final,
    /// The last time the value is outside `band x |final|` of the final
    /// value (the run's start time if it never is).
    SettlingTime(f64),
    /// How far past its final value a step response goes, as a fraction
    /// of its change from the first value (in the direction it moves).
    Overshoot,
    /// The increase of a counter (a converter's `saturations`).
    Saturations,
    /// 1 when |value| passes the limit or is not finite (the case stops
    /// there), else 0.
    Diverged(f64),
    /// The ideal law's exact closed-loop damping (the smallest damping
    /// ratio of its poles), from the core (see `sweep/damping.rs`).
    Damping {
        /// The plant component.
        plant: String,
        /// The controller component.
        law: String,
    },
}

/// What each factor does to a case.
#[derive(Debug, Clone, PartialEq)]
pub enum FactorTarget {
    /// `name=value` as `--set`.
    Set(String),
    /// The parameter's start value times the factor.
    Scale(String),
    /// The case seed into this Integer variable.
    Seed(String),
    /// The component's FMU rebuilt with `key` of its configuration set to
    /// the level.
    Rebuild {
        /// The component.
        component: String,
        /// The configuration key.
        key: String,
    },
}

/// A factor's values: levels, or a uniform range.
#[derive(Debug, Clone, PartialEq)]
pub enum Levels {
    /// Texts as `--set` takes them.
    List(Vec<String>),
    /// `[low, high]`.
    Range(f64, f64),
    /// Nothing to choose (a seed factor).
    None,
}

/// A checked factor.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedFactor {
    /// The results column.
    pub column: String,
    /// What it does.
    pub target: FactorTarget,
    /// Its values.
    pub levels: Levels,
    /// The line of the factor in the study file.
    pub line: usize,
}

/// A checked metric.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedMetric {
    /// The results column.
    pub name: String,
    /// What it measures.
    pub kind: MetricKind,
    /// The variable (empty for `damping`).
    pub variable: String,
    /// Samples before this time do not count.
    pub after: f64,
    /// The line of the metric in the study file.
    pub line: usize,
}

/// The design, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DesignKind {
    /// Every combination of levels, the first factor slowest.
    Grid,
    /// `n` cases, each factor's range cut in `n` strata, one case per
    /// stratum, the strata shuffled per factor.
    LatinHypercube(usize),
    /// `n` independent uniform draws.
    MonteCarlo(usize),
}

/// A study, checked and ready to make cases.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file, as given.
    pub file: PathBuf,
    /// The system file.
    pub system: PathBuf,
    /// Stop time.
    pub stop: f64,
    /// Communication step.
    pub step: Option<f64>,
    /// Gauss-Seidel unless `jacobi`.
    pub jacobi: bool,
    /// The study seed.
    pub seed: u64,
    /// Settings of every case.
    pub set: Vec<String>,
    /// The input table.
    pub input: Option<PathBuf>,
    /// Where results go.
    pub out: PathBuf,
    /// Worker threads (`None`: one per core).
    pub workers: Option<usize>,
    /// The design.
    pub design: DesignKind,
    /// The sampling seed.
    pub design_seed: u64,
    /// The factors.
    pub factors: Vec<CheckedFactor>,
    /// The metrics.
    pub metrics: Vec<CheckedMetric>,
    /// The Latin hypercube's stratum of each case, per factor.
    strata: Vec<Vec<usize>>,
}

/// One case: its index, seed and one value per factor (the text `--set`
/// takes; the scale or the seed for those factors).
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the study, from 0.
    pub index: usize,
    /// The case's seed.
    pub seed: u64,
    /// One text per factor.
    pub values: Vec<String>,
}

/// The line (from 1) of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// A number as the results and `--set` write it: the shortest text that
/// reads back to the same f64.
pub fn number_text(v: f64) -> String {
    format!("{v:?}")
}

fn value_text(v: &toml::Value) -> Option<String> {
    match v {
        toml::Value::Float(f) => Some(number_text(*f)),
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Boolean(b) => Some(b.to_string()),
        toml::Value::String(s) => Some(s.clone()),
        _ => None,
    }
}

impl Study {
    /// Reads and checks a study file. Errors name the file, the line and
    /// the key.
    pub fn read(path: &Path) -> Result<Study, String> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: {e}"))?;
        Study::parse(path, &text)
    }

    /// Checks a study given as text; `path` locates the files it names.
    pub fn parse(path: &Path, text: &str) -> Result<Study, String> {
        let file = path.display().to_string();
        let raw: StudyFile = fmi2::config::parse(&file, text).map_err(|e| e.to_string())?;
        let at = |span: std::ops::Range<usize>, key: &str, reason: String| {
            format!(
                "{file}: line {}: {key}: {reason}",
                line_of(text, span.start)
            )
        };
        let base = path.parent().unwrap_or(Path::new("."));
        if !(raw.stop.is_finite() && raw.stop > 0.0) {
            return Err(format!(
                "{file}: stop: must be a positive number of seconds, got {}",
                raw.stop
            ));
        }
        if let Some(h) = raw.step {
            if !(h.is_finite() && h > 0.0) {
                return Err(format!(
                    "{file}: step: must be a positive number of seconds, got {h}"
                ));
            }
        }
        let jacobi = match raw.mode.as_deref() {
            None | Some("gauss-seidel") => false,
            Some("jacobi") => true,
            Some(m) => {
                return Err(format!(
                    "{file}: mode: '{m}' is not a mode (gauss-seidel, jacobi)"
                ))
            }
        };
        if raw.workers == Some(0) {
            return Err(format!("{file}: workers: must be at least 1"));
        }
        let kind = raw.design.kind.get_ref().as_str();
        let samples = |what: &str| -> Result<usize, String> {
            match raw.design.samples {
                Some(n) if n > 0 && n <= fmi2::limits::MAX_SWEEP_CASES => Ok(n),
                Some(n) => Err(at(
                    raw.design.kind.span(),
                    "design.samples",
                    format!(
                        "must be from 1 to {}, got {n}",
                        fmi2::limits::MAX_SWEEP_CASES
                    ),
                )),
                None => Err(at(
                    raw.design.kind.span(),
                    "design.samples",
                    format!("a {what} design needs the number of cases"),
                )),
            }
        };
        let design = match kind {
            "grid" => {
                if raw.design.samples.is_some() {
                    return Err(at(
                        raw.design.kind.span(),
                        "design.samples",
                        "a grid takes every combination of levels; give samples for latin-hypercube or monte-carlo".to_string(),
                    ));
                }
                DesignKind::Grid
            }
            "latin-hypercube" => DesignKind::LatinHypercube(samples("latin-hypercube")?),
            "monte-carlo" => DesignKind::MonteCarlo(samples("monte-carlo")?),
            other => {
                return Err(at(
                    raw.design.kind.span(),
                    "design.kind",
                    format!("'{other}' is not a design (grid, latin-hypercube, monte-carlo)"),
                ))
            }
        };
        let mut factors = Vec::new();
        let mut columns: Vec<String> = vec!["case".into(), "seed".into()];
        for (i, f) in raw.factors.iter().enumerate() {
            let key = format!("factors[{i}]");
            type Given<'a> = (&'a Spanned<String>, fn(String) -> FactorTarget, &'a str);
            let given: Vec<Given> = [
                (
                    f.name.as_ref(),
                    FactorTarget::Set as fn(String) -> FactorTarget,
                    "name",
                ),
                (f.scale.as_ref(), FactorTarget::Scale, "scale"),
                (f.seed.as_ref(), FactorTarget::Seed, "seed"),
                (
                    f.rebuild.as_ref(),
                    |c| FactorTarget::Rebuild {
                        component: c,
                        key: String::new(),
                    },
                    "rebuild",
                ),
            ]
            .into_iter()
            .filter_map(|(s, t, k)| s.map(|s| (s, t, k)))
            .collect();
            let (spanned, make, which) = match given.as_slice() {
                [one] => *one,
                [] => {
                    return Err(format!(
                        "{file}: {key}: give one of name (a value to set), scale (a parameter to scale), seed (the variable taking the case seed) or rebuild (a component whose FMU each case rebuilds)"
                    ))
                }
                [a, b, ..] => {
                    return Err(at(
                        b.0.span(),
                        &key,
                        format!("give one of name, scale, seed or rebuild, not both {} and {}", a.2, b.2),
                    ))
                }
            };
            let line = line_of(text, spanned.span().start);
            let target_name = spanned.get_ref().trim().to_string();
            let mut target = make(target_name.clone());
            match (&mut target, &f.key) {
                (FactorTarget::Rebuild { key: k, .. }, Some(given)) => {
                    *k = given.trim().to_string()
                }
                (FactorTarget::Rebuild { .. }, None) => {
                    return Err(at(
                        spanned.span(),
                        &format!("{key}.key"),
                        "a rebuild factor needs the config key it sets (for example channels.bits)"
                            .to_string(),
                    ))
                }
                (_, Some(_)) => {
                    return Err(at(
                        spanned.span(),
                        &format!("{key}.key"),
                        "only a rebuild factor takes a key".to_string(),
                    ))
                }
                _ => {}
            }
            let column = match &target {
                FactorTarget::Scale(n) => format!("scale({n})"),
                FactorTarget::Rebuild { component, key } => format!("{component}:{key}"),
                _ => target_name.clone(),
            };
            if columns.contains(&column) {
                return Err(at(
                    spanned.span(),
                    &format!("{key}.{which}"),
                    format!("'{column}' is already a column of the results"),
                ));
            }
            columns.push(column.clone());
            let levels = match (&target, &f.values, f.range) {
                (FactorTarget::Seed(_), None, None) => Levels::None,
                (FactorTarget::Seed(_), _, _) => {
                    return Err(at(
                        spanned.span(),
                        &key,
                        "a seed factor takes no values or range: each case's seed comes from the study seed and the case index".to_string(),
                    ))
                }
                (_, Some(_), Some(_)) => {
                    return Err(at(
                        spanned.span(),
                        &key,
                        "give values or range, not both".to_string(),
                    ))
                }
                (_, Some(vs), None) => {
                    if vs.is_empty() {
                        return Err(at(spanned.span(), &format!("{key}.values"), "is empty".to_string()));
                    }
                    let mut texts = Vec::new();
                    for (k, v) in vs.iter().enumerate() {
                        let t = value_text(v).ok_or_else(|| {
                            at(
                                spanned.span(),
                                &format!("{key}.values[{k}]"),
                                "must be a number, a boolean or a string".to_string(),
                            )
                        })?;
                        if matches!(target, FactorTarget::Scale(_)) && t.parse::<f64>().is_err() {
                            return Err(at(
                                spanned.span(),
                                &format!("{key}.values[{k}]"),
                                format!("'{t}' is not a number (a scale multiplies a Real parameter)"),
                            ));
                        }
                        texts.push(t);
                    }
                    Levels::List(texts)
                }
                (FactorTarget::Rebuild { .. }, None, Some(_)) => {
                    return Err(at(
                        spanned.span(),
                        &format!("{key}.range"),
                        "a rebuild factor takes values (each level is an FMU to build), not a range".to_string(),
                    ))
                }
                (_, None, Some([lo, hi])) => {
                    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                        return Err(at(
                            spanned.span(),
                            &format!("{key}.range"),
                            format!("must be [low, high] with finite low <= high, got [{lo}, {hi}]"),
                        ));
                    }
                    if design == DesignKind::Grid {
                        return Err(at(
                            spanned.span(),
                            &format!("{key}.range"),
                            "a grid needs values (levels); a range is for latin-hypercube or monte-carlo".to_string(),
                        ));
                    }
                    Levels::Range(lo, hi)
                }
                (_, None, None) => {
                    return Err(at(
                        spanned.span(),
                        &key,
                        "give values (levels) or range ([low, high])".to_string(),
                    ))
                }
            };
            factors.push(CheckedFactor {
                column,
                target,
                levels,
                line,
            });
        }
        let mut metrics = Vec::new();
        for (i, m) in raw.metrics.iter().enumerate() {
            let key = format!("metrics[{i}]");
            let line = line_of(text, m.name.span().start);
            let name = m.name.get_ref().trim().to_string();
            if name.is_empty()
                || columns.contains(&name)
                || ["status", "error"].contains(&name.as_str())
            {
                return Err(at(
                    m.name.span(),
                    &format!("{key}.name"),
                    format!("'{name}' is empty or already a column of the results"),
                ));
            }
            columns.push(name.clone());
            let need = |v: Option<f64>, what: &str, kind: &str| -> Result<f64, String> {
                match v {
                    Some(x) if x.is_finite() && x > 0.0 => Ok(x),
                    Some(x) => Err(at(
                        m.kind.span(),
                        &format!("{key}.{what}"),
                        format!("must be a positive number, got {x}"),
                    )),
                    None => Err(at(
                        m.kind.span(),
                        &format!("{key}.{what}"),
                        format!("a {kind} metric needs {what}"),
                    )),
                }
            };
            let kind = match m.kind.get_ref().as_str() {
                "peak" => MetricKind::Peak,
                "rms" => MetricKind::Rms,
                "peak-to-peak" => MetricKind::PeakToPeak,
                "final" => MetricKind::Final,
                "settling-time" => MetricKind::SettlingTime(need(m.band, "band", "settling-time")?),
                "overshoot" => MetricKind::Overshoot,
                "saturations" => MetricKind::Saturations,
                "diverged" => MetricKind::Diverged(need(m.limit, "limit", "diverged")?),
                "damping" => match (&m.plant, &m.law) {
                    (Some(p), Some(l)) => MetricKind::Damping {
                        plant: p.trim().to_string(),
                        law: l.trim().to_string(),
                    },
                    _ => {
                        return Err(at(
                            m.kind.span(),
                            &key,
                            "a damping metric needs plant and law (the components of the plant and the controller)".to_string(),
                        ))
                    }
                },
                other => {
                    return Err(at(
                        m.kind.span(),
                        &format!("{key}.kind"),
                        format!("'{other}' is not a metric (peak, rms, peak-to-peak, final, settling-time, overshoot, saturations, diverged, damping)"),
                    ))
                }
            };
            let after = m.after.unwrap_or(0.0);
            if !after.is_finite() || after < 0.0 {
                return Err(at(
                    m.kind.span(),
                    &format!("{key}.after"),
                    format!("must be a time of at least 0, got {after}"),
                ));
            }
            let variable = match (&kind, &m.variable) {
                (MetricKind::Damping { .. }, None) => String::new(),
                (MetricKind::Damping { .. }, Some(v)) => {
                    return Err(at(
                        v.span(),
                        &format!("{key}.variable"),
                        "a damping metric reads no variable: it comes from the plant's and the law's parameters".to_string(),
                    ))
                }
                (_, Some(v)) => v.get_ref().trim().to_string(),
                (_, None) => {
                    return Err(at(
                        m.kind.span(),
                        &format!("{key}.variable"),
                        "the metric needs the variable it reads".to_string(),
                    ))
                }
            };
            if !matches!(kind, MetricKind::Damping { .. }) && (m.plant.is_some() || m.law.is_some())
            {
                return Err(at(
                    m.kind.span(),
                    &key,
                    "only a damping metric takes plant and law".to_string(),
                ));
            }
            metrics.push(CheckedMetric {
                name,
                kind,
                variable,
                after,
                line,
            });
        }
        let inside = |rel: &str| base.join(rel);
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("study")
            .to_string();
        let study = Study {
            file: path.to_path_buf(),
            system: inside(&raw.system),
            stop: raw.stop,
            step: raw.step,
            jacobi,
            seed: raw.seed,
            set: raw.set.clone(),
            input: raw.input.as_deref().map(inside),
            out: raw.out.as_deref().map_or_else(|| base.join(&stem), inside),
            workers: raw.workers,
            design,
            design_seed: raw.design.seed.unwrap_or(raw.seed),
            factors,
            metrics,
            strata: Vec::new(),
        };
        let n = study.count();
        if n > fmi2::limits::MAX_SWEEP_CASES as u128 {
            return Err(format!(
                "{file}: design: {n} cases is more than the limit of {} for one study",
                fmi2::limits::MAX_SWEEP_CASES
            ));
        }
        // One stratum permutation per factor, drawn once from the design
        // seed.
        let mut study = study;
        if let DesignKind::LatinHypercube(n) = study.design {
            let mut rng = Rng::new(study.design_seed);
            study.strata = (0..study.factors.len())
                .map(|_| rng.permutation(n))
                .collect();
        }
        Ok(study)
    }

    /// The number of cases.
    pub fn count(&self) -> u128 {
        match self.design {
            DesignKind::Grid => self
                .factors
                .iter()
                .map(|f| match &f.levels {
                    Levels::List(v) => v.len() as u128,
                    _ => 1,
                })
                .product(),
            DesignKind::LatinHypercube(n) | DesignKind::MonteCarlo(n) => n as u128,
        }
    }

    /// The results' column names: case, seed, factors, metrics, status
    /// and error.
    pub fn columns(&self) -> Vec<String> {
        let mut c = vec!["case".to_string(), "seed".to_string()];
        c.extend(self.factors.iter().map(|f| f.column.clone()));
        c.extend(self.metrics.iter().map(|m| m.name.clone()));
        c.push("status".into());
        c.push("error".into());
        c
    }

    /// Every case, in index order.
    pub fn cases(&self) -> Vec<Case> {
        (0..self.count() as usize).map(|i| self.case(i)).collect()
    }

    /// Case `index` (below [`Study::count`]).
    pub fn case(&self, index: usize) -> Case {
        // Each case draws from its own stream, so its values do not
        // depend on which other cases exist or ran.
        let mut draw = Rng::new(case_seed(self.design_seed ^ 0x5eed_0fca_5e5e, index as u64));
        let mut rest = index;
        let mut grid_pos = vec![0; self.factors.len()];
        if self.design == DesignKind::Grid {
            // The first factor varies slowest.
            for (j, f) in self.factors.iter().enumerate().rev() {
                let size = match &f.levels {
                    Levels::List(v) => v.len(),
                    _ => 1,
                };
                grid_pos[j] = rest % size;
                rest /= size;
            }
        }
        let seed = case_seed(self.seed, index as u64);
        let values = self
            .factors
            .iter()
            .enumerate()
            .map(|(j, f)| {
                let u = match self.design {
                    DesignKind::Grid => None,
                    DesignKind::LatinHypercube(n) => {
                        Some((self.strata[j][index] as f64 + draw.uniform()) / n as f64)
                    }
                    DesignKind::MonteCarlo(_) => Some(draw.uniform()),
                };
                match (&f.target, &f.levels, u) {
                    // An Integer variable holds 31 bits of the seed.
                    (FactorTarget::Seed(_), _, _) => (seed & 0x7fff_ffff).to_string(),
                    (_, Levels::List(v), None) => v[grid_pos[j]].clone(),
                    (_, Levels::List(v), Some(u)) => {
                        v[((u * v.len() as f64) as usize).min(v.len() - 1)].clone()
                    }
                    (_, Levels::Range(lo, hi), Some(u)) => number_text(lo + u * (hi - lo)),
                    (_, Levels::Range(lo, _), None) => number_text(*lo),
                    (_, Levels::None, _) => String::new(),
                }
            })
            .collect();
        Case {
            index,
            seed,
            values,
        }
    }
}
