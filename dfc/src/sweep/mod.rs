//! `dfc sweep`: many co-simulations of one system, the cases of a study.
//!
//! A study ([`study`]) names a system, the factors that vary, a design
//! that chooses the cases, and the metrics each case reports. A
//! [`Runner`] opens the system once (the FMUs unpacked and loaded once)
//! and runs case after case on the same instances, putting them back with
//! fmi2Reset between cases; more runners for more threads share the
//! unpacked FMUs ([`Runner::duplicate`]). Every case is a function of the
//! study and its index alone, so the same case gives the same row, bit
//! for bit, whichever runner, thread or process runs it; that is what
//! lets a sweep resume and lets the Python extension hand chunks of cases
//! to Dask workers.
//!
//! Results ([`results`]) are one CSV row per finished case, appended and
//! flushed as each case ends, so an interrupted study resumes where it
//! stopped. A case that fails records its error and the sweep goes on.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use master::cosim::{Mode, Value};

use crate::simulate::{prepare, Mark, Prepared, SimulateArgs};

pub mod metrics;
pub mod results;
mod rng;
pub mod study;

pub use results::{finish, pending, Appender, SweepReport};
pub use study::{Case, Study};

use metrics::MetricSink;
use study::FactorTarget;

/// How a case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Ran to the stop time.
    Ok,
    /// A divergence metric passed its limit; the run stopped there.
    Diverged,
    /// The case could not run (its error is in the row).
    Failed,
}

impl Status {
    /// The word in the results.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Diverged => "diverged",
            Status::Failed => "failed",
        }
    }
}

/// What one case gave.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// The case.
    pub case: Case,
    /// One value per metric (NaN where the case could not tell).
    pub metrics: Vec<f64>,
    /// How it ended.
    pub status: Status,
    /// Why it failed, or where it diverged; empty when it ran.
    pub error: String,
}

/// One system, opened once, that runs the cases of a study one after the
/// other.
pub struct Runner {
    study: Arc<Study>,
    prepared: Prepared,
    mark: Mark,
    /// Per factor, the full variable name it acts on (and a scale
    /// factor's base value).
    targets: Vec<(String, f64)>,
    /// Per metric, its column in the run's record list.
    metric_columns: Vec<usize>,
}

impl Runner {
    /// Opens the study's system and checks every factor and metric
    /// against it: a name the system does not have, or a level its
    /// variable cannot take, is refused here, before any case runs.
    pub fn new(study: Arc<Study>) -> Result<Runner, String> {
        let file = study.file.display().to_string();
        // Record each metric variable once.
        let mut record: Vec<String> = Vec::new();
        let mut metric_columns = Vec::new();
        for m in &study.metrics {
            let k = record
                .iter()
                .position(|r| *r == m.variable)
                .unwrap_or_else(|| {
                    record.push(m.variable.clone());
                    record.len() - 1
                });
            metric_columns.push(k);
        }
        let args = SimulateArgs {
            file: study.system.clone(),
            start: None,
            stop: Some(study.stop),
            step: study.step,
            interval: None,
            sets: study.set.clone(),
            input: study.input.clone(),
            table: None,
            mode: if study.jacobi {
                Mode::Jacobi
            } else {
                Mode::GaussSeidel
            },
            record: record.clone(),
            initial: master::cosim::Initial::Propagated,
            max_steps: fmi2::limits::DEFAULT_MAX_STEPS,
            allow_non_finite: study
                .metrics
                .iter()
                .any(|m| matches!(m.kind, study::MetricKind::Diverged(_))),
        };
        let prepared = prepare(&args).map_err(|e| format!("{file}: {e}"))?;
        for (m, r) in study.metrics.iter().zip(&metric_columns) {
            let q = prepared.qualified(&record[*r]);
            let v = prepared
                .system()
                .variable(&q)
                .map_err(|e| format!("{file}: line {}: metric '{}': {e}", m.line, m.name))?;
            if !matches!(
                v.kind,
                fmi2::description::VariableKind::Real { .. }
                    | fmi2::description::VariableKind::Integer { .. }
                    | fmi2::description::VariableKind::Enumeration { .. }
                    | fmi2::description::VariableKind::Boolean { .. }
            ) {
                return Err(format!(
                    "{file}: line {}: metric '{}': '{q}' is a String; a metric needs a number",
                    m.line, m.name
                ));
            }
        }
        let mut targets = Vec::new();
        for f in &study.factors {
            let at = |e: String| format!("{file}: line {}: factor '{}': {e}", f.line, f.column);
            let (name, base) = match &f.target {
                FactorTarget::Set(n) => (n.clone(), 1.0),
                FactorTarget::Scale(n) => {
                    let q = prepared.qualified(n);
                    let base = match prepared.system().start_value(&q).map_err(at)? {
                        Some(Value::Real(v)) => v,
                        Some(_) => {
                            return Err(at(format!(
                                "'{q}' is not a Real parameter: only a Real can be scaled"
                            )))
                        }
                        None => return Err(at(format!("'{q}' has no start value to scale"))),
                    };
                    (q, base)
                }
                FactorTarget::Seed(n) => (n.clone(), 1.0),
            };
            // Every level the factor can take is tried against the system
            // now (a sampled range by its ends).
            let samples: Vec<String> = match (&f.target, &f.levels) {
                (FactorTarget::Seed(_), _) => vec!["1".to_string()],
                (FactorTarget::Scale(_), _) => vec![study::number_text(base)],
                (_, study::Levels::List(v)) => v.clone(),
                (_, study::Levels::Range(lo, hi)) => {
                    vec![study::number_text(*lo), study::number_text(*hi)]
                }
                (_, study::Levels::None) => Vec::new(),
            };
            for v in samples {
                prepared
                    .check_set(&format!("{name}={v}"))
                    .map_err(|e| at(e.to_string()))?;
            }
            targets.push((name, base));
        }
        let mark = prepared.mark();
        Ok(Runner {
            study,
            prepared,
            mark,
            targets,
            metric_columns,
        })
    }

    /// A second runner over the same unpacked FMUs, with its own
    /// instances, for another thread.
    pub fn duplicate(&self) -> Result<Runner, String> {
        Ok(Runner {
            study: self.study.clone(),
            prepared: self.prepared.duplicate().map_err(|e| e.to_string())?,
            mark: self.mark,
            targets: self.targets.clone(),
            metric_columns: self.metric_columns.clone(),
        })
    }

    /// The study this runner runs.
    pub fn study(&self) -> &Study {
        &self.study
    }

    /// Runs one case. A failure is the case's result, not an error: the
    /// runner stays usable (an instance that cannot be reset is replaced
    /// by a new one before the next case).
    pub fn run(&mut self, case: &Case) -> CaseResult {
        let mut sink = MetricSink::new(&self.study.metrics, &self.metric_columns);
        let outcome = self.try_run(case, &mut sink);
        let (status, error) = match (outcome, sink.diverged()) {
            (_, Some((k, t, x))) => (
                Status::Diverged,
                format!(
                    "{} = {x:?} at t = {t} passed the limit of metric '{}'",
                    self.study.metrics[k].variable, self.study.metrics[k].name
                ),
            ),
            (Ok(()), None) => (Status::Ok, String::new()),
            (Err(e), None) => (Status::Failed, e),
        };
        CaseResult {
            case: case.clone(),
            metrics: sink.values(),
            status,
            error,
        }
    }

    fn try_run(&mut self, case: &Case, sink: &mut MetricSink) -> Result<(), String> {
        if self.prepared.reset(self.mark).is_err() {
            // An instance that reported fmi2Fatal cannot be reset: build a
            // new set of instances over the same files.
            self.prepared = self.prepared.duplicate().map_err(|e| e.to_string())?;
            self.prepared.reset(self.mark).map_err(|e| e.to_string())?;
        }
        for ((f, (name, base)), value) in self
            .study
            .factors
            .iter()
            .zip(&self.targets)
            .zip(&case.values)
        {
            let text = match f.target {
                FactorTarget::Scale(_) => {
                    let s: f64 = value
                        .parse()
                        .map_err(|_| format!("factor '{}': '{value}' is not a number", f.column))?;
                    study::number_text(base * s)
                }
                _ => value.clone(),
            };
            self.prepared
                .apply_set(&format!("{name}={text}"))
                .map_err(|e| e.to_string())?;
        }
        self.prepared
            .run(sink)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
}

/// Runners kept per process, by study file and text: the Python
/// extension's Dask tasks call [`run_cases`] chunk after chunk in the same
/// worker process, and each FMU is unpacked once there, not once per
/// chunk.
type Pool = HashMap<(PathBuf, String), Vec<Runner>>;
static RUNNERS: Mutex<Option<Pool>> = Mutex::new(None);

/// How many runners [`run_cases`] has made in this process: one per
/// study and thread that ran cases at the same time, however many chunks
/// it ran (what the Dask tests check).
pub static RUNNERS_MADE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Runs `indices` of `study` on a runner from this process's pool (made
/// the first time), and returns their results in the order given.
pub fn run_cases(
    study: &Arc<Study>,
    text: &str,
    indices: &[usize],
) -> Result<Vec<CaseResult>, String> {
    let key = (study.file.clone(), text.to_string());
    let taken = {
        let mut pool = RUNNERS.lock().unwrap_or_else(|p| p.into_inner());
        pool.get_or_insert_with(HashMap::new)
            .get_mut(&key)
            .and_then(Vec::pop)
    };
    let mut runner = match taken {
        Some(r) => r,
        None => {
            let r = Runner::new(study.clone())?;
            RUNNERS_MADE.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            r
        }
    };
    let n = study.count() as usize;
    let mut out = Vec::with_capacity(indices.len());
    for &i in indices {
        if i >= n {
            return Err(format!(
                "{}: there is no case {i} (the study has {n})",
                study.file.display()
            ));
        }
        out.push(runner.run(&study.case(i)));
    }
    let mut pool = RUNNERS.lock().unwrap_or_else(|p| p.into_inner());
    pool.get_or_insert_with(HashMap::new)
        .entry(key)
        .or_default()
        .push(runner);
    Ok(out)
}

/// How a local sweep runs.
#[derive(Debug, Clone, Default)]
pub struct SweepOptions {
    /// Worker threads (default: the study's, else one per core).
    pub workers: Option<usize>,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Set from elsewhere to stop handing out cases: the cases running
    /// finish and are kept, the rest wait for the study to run again.
    pub cancel: Option<Arc<std::sync::atomic::AtomicBool>>,
}

/// Runs every case of `study` not yet in its results file, on worker
/// threads, appending each result as it comes; then writes the summary
/// and plots.
pub fn run(study: Arc<Study>, options: &SweepOptions) -> Result<SweepReport, String> {
    let todo = pending(&study)?;
    if !todo.is_empty() {
        let first = Runner::new(study.clone())?;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let workers = options
            .workers
            .or(study.workers)
            .unwrap_or(cores)
            .clamp(1, todo.len());
        let mut runners = vec![first];
        for _ in 1..workers {
            runners.push(runners[0].duplicate()?);
        }
        let queue = Arc::new(Mutex::new(todo.clone().into_iter()));
        let (tx, rx) = std::sync::mpsc::channel::<CaseResult>();
        let mut appender = Appender::open(&study)?;
        let bar = options.progress.then(|| progress_bar(todo.len() as u64));
        let mut failed: Option<String> = None;
        std::thread::scope(|scope| {
            for mut runner in runners {
                let (tx, queue, study) = (tx.clone(), queue.clone(), study.clone());
                let cancel = options.cancel.clone();
                scope.spawn(move || loop {
                    if cancel
                        .as_ref()
                        .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
                    {
                        break;
                    }
                    let next = queue.lock().unwrap_or_else(|p| p.into_inner()).next();
                    let Some(i) = next else { break };
                    if tx.send(runner.run(&study.case(i))).is_err() {
                        break;
                    }
                });
            }
            drop(tx);
            for result in rx {
                if let Err(e) = appender.append(&result) {
                    // Stop handing out cases: nothing more can be kept.
                    queue
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .by_ref()
                        .for_each(drop);
                    failed.get_or_insert(e);
                }
                if let Some(b) = &bar {
                    b.inc(1);
                }
            }
        });
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        if let Some(e) = failed {
            return Err(e);
        }
    }
    finish(&study)
}

fn progress_bar(n: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(n);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} cases, {per_sec}, eta {eta}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}
