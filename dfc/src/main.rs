//! `dfc`: the command line of the digital flight control suite.
//!
//! `dfc simulate` runs a system file or one FMU, `dfc plot` draws a results
//! CSV, `dfc info` shows what an FMU declares, `dfc case-study` runs the
//! F-4E study over the FMUs that `cargo xtask case-study` packages, and
//! `dfc design` is the design toolbox over the core.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use master::cosim::{CsvSink, Mode, Sink, SystemError};

mod stop;

/// A line to stderr. Unlike `eprintln!`, a stderr that cannot be written
/// (closed, full) is no panic: there is nobody left to tell.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        // Formatted first, then written whole: stderr is unbuffered, and
        // a message written piece by piece is a system call a piece (and
        // can interleave with another writer's).
        let mut line = format!($($t)*);
        line.push('\n');
        let _ = std::io::stderr().write_all(line.as_bytes());
    }};
}

#[derive(Parser)]
#[command(name = "dfc", version, about = "Digital flight control co-simulation")]
struct Cli {
    /// Unpack every archive into a private temporary folder instead of
    /// using the unpack cache (DFC_FMU_CACHE relocates the cache, `off`
    /// turns it off; DFC_FMU_CACHE_MAX bounds it, 1G by default).
    #[arg(long, global = true)]
    no_cache: bool,
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a system (.ssp, .ssd) or one FMU on a fixed communication grid
    /// and write the results as CSV. On a terminal, runs that last over a
    /// second show a progress bar (DFC_PROGRESS_AFTER_MS changes the
    /// second).
    Simulate {
        /// The system file or FMU.
        file: PathBuf,
        /// Stop time, s (default: the file's default experiment).
        #[arg(long, allow_negative_numbers = true)]
        stop: Option<f64>,
        /// Start time, s (default: the file's, else 0).
        #[arg(long, allow_negative_numbers = true)]
        start: Option<f64>,
        /// Communication step, s (default: the largest step holding every
        /// sample instant the FMUs declare, no longer than any continuous
        /// FMU's default step). A step that misses a sample instant is
        /// refused.
        #[arg(long, allow_negative_numbers = true)]
        step: Option<f64>,
        /// Results CSV (header `time,component.variable,...`).
        #[arg(long, default_value = "results.csv")]
        output: PathBuf,
        /// Output interval, s (a multiple of the step; default every step).
        #[arg(long, allow_negative_numbers = true)]
        interval: Option<f64>,
        /// `comp.var=value` before initialisation (parameters, start values,
        /// constant inputs), or `input=value` for a system input.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        sets: Vec<String>,
        /// Input table (CSV: time then one column per system input or
        /// unconnected component input; linear in time, a repeated time
        /// is a jump).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Jacobi instead of Gauss-Seidel (for comparison with other
        /// masters: one step of delay per feedthrough connection).
        #[arg(long)]
        jacobi: bool,
        /// What connected inputs hold in Initialization Mode: `propagated`
        /// (their sources' values, in dependency order, as libcosim and
        /// OMSimulator do) or `start` (their start values through the first
        /// step, as fmpy's simulate_ssp does).
        #[arg(long, value_enum, default_value = "propagated")]
        initial_inputs: InitialInputs,
        /// The most communication steps the run may take (a run that
        /// would take more is refused before it starts).
        #[arg(long, default_value_t = fmi2::limits::DEFAULT_MAX_STEPS)]
        max_steps: u64,
        /// Pass NaN and infinite outputs on and record them, instead of
        /// stopping the run at the first one.
        #[arg(long)]
        allow_non_finite: bool,
        /// Variables to record, comma-separated (default: every output);
        /// repeatable. A comma inside brackets (`m.A[1,1]`) does not split;
        /// a name in double quotes is taken as it is (`"pl,ant.q"`).
        #[arg(long)]
        record: Vec<String>,
        /// `me`, `cs` or `se`: the interface an FMU that provides several
        /// runs through (in a system: every component that provides it);
        /// or `component=me|cs|se`; repeatable. Default: Co-Simulation
        /// where provided, Model Exchange for an FMU that provides only
        /// that. `se` is FMI 3.0's Scheduled Execution.
        #[arg(long = "interface", value_name = "[COMPONENT=]me|cs|se")]
        interfaces: Vec<String>,
        /// Run every component that provides FMI 3.0 Scheduled Execution
        /// through it (`--interface se`): its rate groups' partitions are
        /// activated at their ticks, in priority order.
        #[arg(long)]
        scheduled: bool,
        /// The integrator of Model Exchange components: `dopri5`
        /// (Dormand-Prince 5(4), explicit) or `rosenbrock23` (L-stable, for
        /// stiff models).
        #[arg(long, default_value = "dopri5")]
        solver: String,
        /// Relative tolerance of Model Exchange components (absolute: this
        /// times each state's nominal). Default: the FMU's DefaultExperiment
        /// tolerance, else 1e-6.
        #[arg(long)]
        tolerance: Option<f64>,
    },
    /// Plot columns of one or more results CSVs into an SVG, one panel per
    /// variable, the files compared on each panel.
    Plot {
        /// The CSV files.
        #[arg(required = true)]
        csv: Vec<PathBuf>,
        /// Variables, comma-separated as for `simulate --record` (default:
        /// every numeric column of the first).
        #[arg(long)]
        vars: Vec<String>,
        /// The SVG to write.
        #[arg(long, default_value = "plot.svg")]
        out: PathBuf,
        /// Title.
        #[arg(long)]
        title: Option<String>,
    },
    /// Run the F-4E case study: three laws x four converter wordlengths x
    /// step and doublet; write CSVs, SVG plots and summary.md, print the
    /// summary.
    CaseStudy {
        /// Folder with the case-study FMUs (`cargo xtask case-study` makes it).
        #[arg(long, default_value = "target/fmu/case-study")]
        fmus: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "target/case-study")]
        out: PathBuf,
    },
    /// The design toolbox: sampling policy, period boundaries, wordlength,
    /// root loci, the multirate w-plane, pole placement and decoupling,
    /// from a plant config (default: the F-4E); tables on stdout, SVG plots
    /// in --out, laws in the controller config format.
    Design {
        #[command(subcommand)]
        command: DesignCmd,
    },
    /// Run the cases of a study file (system, factors, design, metrics)
    /// on every core: one row per case appended to OUT/results.csv as it
    /// finishes (a study run again resumes where it stopped), then
    /// OUT/summary.md and SVG plots.
    Sweep {
        /// The study file (TOML).
        study: PathBuf,
        /// Worker threads (default: the study's `workers`, else one per
        /// core).
        #[arg(long)]
        workers: Option<usize>,
    },
    /// Print what an FMU declares: name, GUID, capabilities, variables.
    Info {
        /// The `.fmu` file.
        fmu: PathBuf,
        /// Instead, list every FMI 2.0 rule the description breaks
        /// (errors, which stop a run, then warnings); the status is 1 when
        /// there is an error.
        #[arg(long)]
        check: bool,
    },
}

#[derive(Subcommand)]
enum DesignCmd {
    /// Sampling policy from covariance divergence: white noise of intensity
    /// Qc through B; each state's period is when its variance reaches the
    /// accepted level (--threshold state=variance, one per state). Without
    /// a plant file: the F-4E with u=0.01, w=200, q=7, theta=0.04 at
    /// Qc = 0.1 I, which gives the study's policy (w, q, elevator every
    /// 12.5 ms; u, theta, thrust every 50 ms).
    Policy {
        /// Plant config (TOML, as for the Aircraft FMU).
        plant: Option<PathBuf>,
        /// Noise intensity: one number (times I) or rows "a,b;c,d".
        #[arg(long, default_value = "0.1")]
        qc: String,
        /// Accepted variance of a state, `name=value` (repeat).
        #[arg(long = "threshold", value_name = "STATE=VARIANCE")]
        thresholds: Vec<String>,
        /// How long to propagate, s.
        #[arg(allow_negative_numbers = true, long, default_value_t = 0.5)]
        horizon: f64,
        /// Record step of the histories, s.
        #[arg(allow_negative_numbers = true, long, default_value_t = 0.0005)]
        resolution: f64,
        /// Base period to use instead of the proposed one, s.
        #[arg(long, allow_negative_numbers = true)]
        base: Option<f64>,
        /// Folder for policy.svg.
        #[arg(long, default_value = "target/design")]
        out: PathBuf,
    },
    /// The largest period each mode allows (exp(sigma h) >= 0.45,
    /// omega h <= pi/4) and the Nyquist limit.
    Boundary {
        /// Plant config.
        plant: Option<PathBuf>,
    },
    /// Bits needed per mode for state noise sigma_x at a period, and the
    /// curve of bits against period.
    Wordlength {
        /// Plant config.
        plant: Option<PathBuf>,
        /// Accepted state noise (standard deviation) from quantisation.
        #[arg(long, allow_negative_numbers = true)]
        sigma_x: f64,
        /// The period, s.
        #[arg(long, allow_negative_numbers = true)]
        period: f64,
        /// Periods of the curve: `a:b:step` or a comma list.
        #[arg(long, default_value = "0.0025:0.1:0.0025")]
        periods: String,
        /// Folder for wordlength.svg.
        #[arg(long, default_value = "target/design")]
        out: PathBuf,
    },
    /// Two-parameter root locus (gain x period) of one channel, u = v - K y,
    /// in the z, w and w' planes, with transfer-function factors.
    Rootlocus {
        /// Plant config.
        plant: Option<PathBuf>,
        /// Plant input.
        #[arg(long)]
        input: String,
        /// Plant output.
        #[arg(long)]
        output: String,
        /// Periods: `a:b:step` or a comma list.
        #[arg(long)]
        periods: String,
        /// Gains: `a:b:step` or a comma list.
        #[arg(long, default_value = "0:2:0.01")]
        gains: String,
        /// Folder for the SVGs.
        #[arg(long, default_value = "target/design")]
        out: PathBuf,
    },
    /// A multirate law's open-loop w and w' models and exact closed loop,
    /// with the analysis parameters of every pole and a damping-band check.
    Wplane {
        /// Plant config.
        plant: Option<PathBuf>,
        /// Controller config with the feedback groups (default: the
        /// case-study law).
        #[arg(long, alias = "feedback")]
        law: Option<PathBuf>,
        /// Hold of plant inputs, `input=period` (default: the fastest group
        /// writing each).
        #[arg(long = "schedule", value_name = "INPUT=PERIOD")]
        schedule: Vec<String>,
        /// Accepted damping band of oscillatory modes, `min,max`.
        #[arg(long, default_value = "0.35,1.3")]
        band: String,
    },
    /// Stability margins of a law, one loop broken at a time at each plant
    /// input it feeds back to: gain margins both ways, phase, disk and
    /// delay margins, against MIL-F-9490D's 6 dB and 45 deg, and where past
    /// each the loop goes unstable; Bode (the sampled loci and the
    /// continuous loop) and Nichols SVGs per break, summary.md and
    /// report.html. A multirate law is broken through its program-period
    /// loop (characteristic loci).
    Margins {
        /// Plant config.
        plant: Option<PathBuf>,
        /// Controller config with the feedback groups (default: the
        /// case-study law).
        #[arg(long)]
        law: Option<PathBuf>,
        /// Hold of plant inputs, `input=period` (default: the fastest group
        /// writing each).
        #[arg(long = "schedule", value_name = "INPUT=PERIOD")]
        schedule: Vec<String>,
        /// Break only at this plant input (repeatable; default: every input
        /// the law feeds back to).
        #[arg(long = "input", value_name = "INPUT")]
        inputs: Vec<String>,
        /// Required gain margin both ways, dB.
        #[arg(long, default_value_t = 6.0, allow_negative_numbers = true)]
        gm: f64,
        /// Required phase margin, deg.
        #[arg(long, default_value_t = 45.0, allow_negative_numbers = true)]
        pm: f64,
        /// Frequency points of the charts.
        #[arg(long, default_value_t = 400)]
        points: usize,
        /// Folder for the SVGs, summary.md and report.html.
        #[arg(long, default_value = "target/design")]
        out: PathBuf,
    },
    /// Robust state-feedback pole placement in the w' plane (and, for
    /// comparison, exactly in z), for closed-loop targets given as s-plane
    /// poles; prints H and the law in the controller config format.
    Place {
        /// Plant config (its states measured: C = I).
        plant: Option<PathBuf>,
        /// Sampling period, s.
        #[arg(long, allow_negative_numbers = true)]
        period: f64,
        /// s-plane targets, one per state: "-4+3j,-4-3j,-0.8,-1.1".
        #[arg(long, allow_hyphen_values = true)]
        poles: String,
        /// Put the exact z-plane design in the law instead of the w' one.
        #[arg(long)]
        exact: bool,
        /// Write the law (controller config TOML) here.
        #[arg(long)]
        law: Option<PathBuf>,
    },
    /// Falb-Wolovich input-output decoupling in the w' plane: each chosen
    /// output follows its own command through the poles given.
    Decouple {
        /// Plant config (its states measured: C = I).
        plant: Option<PathBuf>,
        /// Sampling period, s.
        #[arg(long, allow_negative_numbers = true)]
        period: f64,
        /// Outputs to decouple, one per input: "theta,u".
        #[arg(long, value_delimiter = ',')]
        outputs: Vec<String>,
        /// Real s-plane poles per output: --poles theta=-2,-3 --poles u=-1.
        #[arg(
            long = "poles",
            value_name = "OUTPUT=POLES",
            allow_hyphen_values = true
        )]
        poles: Vec<String>,
        /// Decouple the sampled plant exactly in the z plane (poles at
        /// z = exp(s h)) instead of the study's w'-plane design.
        #[arg(long)]
        exact: bool,
        /// Write the law even when it cancels transmission zeros outside
        /// the stable region (its hidden modes then diverge).
        #[arg(long)]
        insist: bool,
        /// Write the law (controller config TOML) here.
        #[arg(long)]
        law: Option<PathBuf>,
    },
}

fn design(cmd: DesignCmd) -> Result<dfc::design::Report, String> {
    use dfc::design as d;
    match cmd {
        DesignCmd::Policy {
            plant,
            qc,
            thresholds,
            horizon,
            resolution,
            base,
            out,
        } => d::policy(&d::PolicyArgs {
            plant,
            qc,
            thresholds,
            horizon,
            resolution,
            base,
            out,
        }),
        DesignCmd::Boundary { plant } => d::boundary(plant.as_deref()),
        DesignCmd::Place {
            plant,
            period,
            poles,
            exact,
            law,
        } => d::place(&d::PlaceArgs {
            plant,
            period,
            poles,
            exact,
            law,
        }),
        DesignCmd::Decouple {
            plant,
            period,
            outputs,
            poles,
            exact,
            insist,
            law,
        } => d::decouple(&d::DecoupleArgs {
            plant,
            period,
            outputs,
            poles,
            exact,
            insist,
            law,
        }),
        DesignCmd::Wordlength {
            plant,
            sigma_x,
            period,
            periods,
            out,
        } => d::wordlength(
            plant.as_deref(),
            sigma_x,
            period,
            &d::parse_range("--periods", &periods)?,
            &out,
        ),
        DesignCmd::Rootlocus {
            plant,
            input,
            output,
            periods,
            gains,
            out,
        } => d::rootlocus(
            plant.as_deref(),
            &input,
            &output,
            &d::parse_range("--periods", &periods)?,
            &d::parse_range("--gains", &gains)?,
            &out,
        ),
        DesignCmd::Margins {
            plant,
            law,
            schedule,
            inputs,
            gm,
            pm,
            points,
            out,
        } => d::margins(&d::MarginsArgs {
            plant,
            law,
            schedule,
            inputs,
            gm,
            pm,
            points,
            out,
        }),
        DesignCmd::Wplane {
            plant,
            law,
            schedule,
            band,
        } => {
            let b = d::parse_range("--band", &band)?;
            let [lo, hi] = b[..] else {
                return Err(format!("--band {band}: expected min,max"));
            };
            d::wplane(&d::WplaneArgs {
                plant,
                law,
                schedule,
                band: (lo, hi),
            })
        }
    }
}

/// The results file, with a progress bar on a terminal for runs that last
/// more than a second, and warnings on stderr as they come.
struct CliSink {
    csv: CsvSink,
    started: Instant,
    bar: Option<indicatif::ProgressBar>,
    tty: bool,
    /// How long a run goes before the bar shows (1 s, or
    /// `DFC_PROGRESS_AFTER_MS`).
    after: Duration,
    warnings: usize,
}

impl Sink for CliSink {
    fn header(&mut self, columns: &[String], text_columns: &[usize]) -> std::io::Result<()> {
        self.csv.header(columns, text_columns)
    }
    fn row(&mut self, row: &[f64], texts: &[String]) -> std::io::Result<()> {
        self.csv.row(row, texts)
    }
    fn finish(&mut self) -> std::io::Result<()> {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
        self.csv.finish()
    }
    fn progress(&mut self, done: f64) {
        if self.bar.is_none() && self.tty && self.started.elapsed() > self.after {
            // Elapsed time counts from the start of the run, not of the bar.
            let bar = indicatif::ProgressBar::new(1000).with_elapsed(self.started.elapsed());
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {percent:>3}% eta {eta}",
            ) {
                bar.set_style(style);
            }
            self.bar = Some(bar);
        }
        if let Some(b) = &self.bar {
            b.set_position((done * 1000.0) as u64);
        }
    }
    fn warning(&mut self, message: &str) {
        self.warnings += 1;
        match &self.bar {
            Some(b) => b.println(format!("warning: {message}")),
            None => say!("warning: {message}"),
        }
    }
}

/// `--initial-inputs`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum InitialInputs {
    /// Sources' values, propagated in Initialization Mode.
    Propagated,
    /// Start values through the first step.
    Start,
}

/// Writes the command's output to stdout. A closed pipe (`dfc info X |
/// head -1`) or a full disk is an error with its reason, not a panic.
fn emit(text: &str) -> Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .context("writing to stdout")
}

fn main() -> ExitCode {
    // The process ends after its command: FMU binaries are left for the
    // operating system to unmap rather than unloaded one by one.
    master::import::keep_binaries_loaded();
    match run() {
        Ok(code) => code,
        Err(e) => {
            say!(
                "error: {}",
                master::say_once(e.chain().map(|c| c.to_string()))
            );
            ExitCode::FAILURE
        }
    }
}

/// The names of repeated, comma-separated list options.
fn names(lists: &[String]) -> Result<Vec<String>> {
    let mut out = Vec::new();
    for l in lists {
        out.extend(master::csv::split_names(l).map_err(anyhow::Error::msg)?);
    }
    Ok(out)
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    if cli.no_cache {
        master::import::cache::set_enabled(false);
    }
    match cli.command {
        Cmd::Simulate {
            file,
            stop,
            start,
            step,
            output,
            interval,
            sets,
            input,
            jacobi,
            initial_inputs,
            max_steps,
            allow_non_finite,
            record,
            mut interfaces,
            scheduled,
            solver,
            tolerance,
        } => {
            if scheduled {
                interfaces.push("se".to_string());
            }
            let method = master::me::Method::from_name(&solver).ok_or_else(|| {
                anyhow::anyhow!("--solver {solver}: not a solver (dopri5 or rosenbrock23)")
            })?;
            if let Some(t) = tolerance.filter(|t| !master::me::is_valid_tolerance(*t)) {
                anyhow::bail!("--tolerance {t}: a relative tolerance must be in (0, 1)");
            }
            let args = dfc::simulate::SimulateArgs {
                file,
                start,
                stop,
                step,
                interval,
                sets,
                input,
                table: None,
                mode: if jacobi {
                    Mode::Jacobi
                } else {
                    Mode::GaussSeidel
                },
                record: names(&record)?,
                max_steps,
                allow_non_finite,
                interfaces,
                solver: master::me::SolverOptions { method, tolerance },
                initial: match initial_inputs {
                    InitialInputs::Propagated => master::cosim::Initial::Propagated,
                    InitialInputs::Start => master::cosim::Initial::StartValues,
                },
            };
            let signals = stop::on_signals().context("installing the signal handlers")?;
            let mut prepared = dfc::simulate::prepare(&args)?;
            prepared.set_stop_request(Some(signals));
            for n in &prepared.notes {
                say!("note: {n}");
            }
            let mut sink = CliSink {
                csv: CsvSink::create(&output)?,
                started: Instant::now(),
                bar: None,
                tty: std::io::stderr().is_terminal(),
                after: std::env::var("DFC_PROGRESS_AFTER_MS")
                    .ok()
                    .and_then(|v| v.parse().ok())
                    .map_or(Duration::from_secs(1), Duration::from_millis),
                warnings: 0,
            };
            match prepared.run(&mut sink) {
                Ok(report) => {
                    if let Some((component, t)) = &report.terminated_by {
                        let fmi3 = prepared
                            .system()
                            .description(component)
                            .is_some_and(|d| d.fmi_version.starts_with("3."));
                        let me = prepared
                            .system()
                            .interfaces()
                            .iter()
                            .any(|(c, me)| c == component && *me);
                        let how = if me {
                            "an event or an integrator step set terminateSimulation; the last row is the communication point before"
                        } else if fmi3 {
                            "fmi3DoStep, or an event it reported, set terminateSimulation"
                        } else {
                            "fmi2DoStep returned fmi2Discard and fmi2Terminated is true"
                        };
                        say!("note: component '{component}' asked to terminate at t = {} ({how}): the run ends there", master::cosim::time_text(*t));
                    }
                    list_events(&output, &report.events, report.events_not_listed)?;
                    say!(
                        "{} steps of {} s, {} rows written to {}{}",
                        report.steps,
                        report.step,
                        report.rows,
                        output.display(),
                        match sink.warnings {
                            0 => String::new(),
                            1 => ", 1 warning".to_string(),
                            n => format!(", {n} warnings"),
                        }
                    );
                    Ok(ExitCode::SUCCESS)
                }
                Err(SystemError::Stopped { time, code, rows }) => {
                    say!(
                        "stopped by {} at t = {}: {rows} rows written to {}",
                        stop::name(code),
                        master::cosim::time_text(time),
                        output.display()
                    );
                    Ok(ExitCode::from(stop::exit_status(code)))
                }
                Err(e) => {
                    say!("error: {e}");
                    // Only a run that got as far as its first row has a
                    // file to point at.
                    if sink.csv.written() {
                        say!(
                            "the rows recorded up to the failure are in {}",
                            output.display()
                        );
                    }
                    // The events up to the failure, as the rows.
                    let (events, more) = prepared.system().events();
                    list_events(&output, &events, more)?;
                    Ok(ExitCode::FAILURE)
                }
            }
        }
        Cmd::Plot {
            csv,
            vars,
            out,
            title,
        } => {
            let recs = csv
                .iter()
                .map(|p| master::table::read_csv(p))
                .collect::<Result<Vec<_>, _>>()
                .map_err(anyhow::Error::msg)?;
            let labels: Vec<String> = csv
                .iter()
                .map(|p| {
                    p.file_stem()
                        .and_then(|s| s.to_str())
                        .unwrap_or("")
                        .to_string()
                })
                .collect();
            let pairs: Vec<(&str, &master::cosim::Recording)> =
                labels.iter().map(String::as_str).zip(recs.iter()).collect();
            let panels = dfc::plot::panels(&pairs, &names(&vars)?).map_err(anyhow::Error::msg)?;
            let title = title.unwrap_or_else(|| labels.join(" vs "));
            dfc::plot::write_svg(&out, &title, "time (s)", &panels).map_err(anyhow::Error::msg)?;
            say!("{} panels written to {}", panels.len(), out.display());
            Ok(ExitCode::SUCCESS)
        }
        Cmd::CaseStudy { fmus, out } => {
            let study =
                dfc::case_study::run(&fmus, &out, (1.0, 10.0)).map_err(anyhow::Error::msg)?;
            let (summary, report) =
                dfc::case_study::write_summary(&study, &out).map_err(anyhow::Error::msg)?;
            let text = std::fs::read_to_string(&summary)
                .with_context(|| format!("reading {}", summary.display()))?;
            emit(&format!(
                "{text}\nCSV files, SVG plots, summary.md and {} are in {}\n",
                report
                    .file_name()
                    .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
                out.display()
            ))?;
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Sweep { study, workers } => {
            if workers == Some(0) {
                anyhow::bail!("--workers must be at least 1");
            }
            let study =
                std::sync::Arc::new(dfc::sweep::Study::read(&study).map_err(anyhow::Error::msg)?);
            let signals = stop::on_signals().context("installing the signal handlers")?;
            let options = dfc::sweep::SweepOptions {
                workers,
                progress: std::io::stderr().is_terminal(),
                cancel: None,
                stop: Some(signals.clone()),
            };
            let result = dfc::sweep::run(study, &options);
            // The unpacked FMUs go now, whatever the outcome.
            dfc::sweep::release_process_pools();
            let report = match result {
                Ok(r) => r,
                Err(e) => {
                    if let Some(code) = signals.requested() {
                        say!("stopped by {}: {e}", stop::name(code));
                        return Ok(ExitCode::from(stop::exit_status(code)));
                    }
                    anyhow::bail!(e);
                }
            };
            emit(&report.text)?;
            say!(
                "results in {}, summary in {}",
                report.results.display(),
                report.summary.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Design { command } => {
            let report = design(command).map_err(anyhow::Error::msg)?;
            emit(&format!("{}\n", report.text))?;
            for p in &report.plots {
                say!("wrote {}", p.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Cmd::Info { fmu, check: true } => {
            let (_, problems) = master::import::inspect(&fmu)?;
            let mut text = String::new();
            for p in &problems {
                text.push_str(&format!("{p}\n"));
            }
            let errors = problems
                .iter()
                .filter(|p| p.severity == fmi2::check::Severity::Error)
                .count();
            text.push_str(&format!(
                "{}: {errors} error{}, {} warning{}\n",
                fmu.display(),
                if errors == 1 { "" } else { "s" },
                problems.len() - errors,
                if problems.len() - errors == 1 {
                    ""
                } else {
                    "s"
                },
            ));
            emit(&text)?;
            Ok(if errors > 0 {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            })
        }
        Cmd::Info { fmu, check: false } => {
            // An FMU without a binary for this platform is still described.
            let (d, platforms) = match master::import::Fmu::open(&fmu) {
                Ok(f) => (f.description.clone(), f.platforms()),
                Err(
                    master::import::ImportError::NoBinary { .. }
                    | master::import::ImportError::Unsupported { .. },
                ) => master::import::describe(&fmu)?,
                Err(e) => return Err(e.into()),
            };
            let d = &d;
            let mut text = String::new();
            text.push_str(&format!(
                "{} ({})\nGUID {}\nFMI {}, generated by {}\n",
                d.model_name,
                d.description.as_deref().unwrap_or(""),
                d.guid,
                d.fmi_version,
                d.generation_tool.as_deref().unwrap_or("?")
            ));
            if let Some(cs) = &d.co_simulation {
                text.push_str(&format!(
                    "Co-Simulation: {} (variable step {}, FMU state {})\n",
                    cs.model_identifier,
                    cs.can_handle_variable_communication_step_size,
                    cs.can_get_and_set_fmu_state
                ));
            }
            if d.model_exchange.is_some() {
                text.push_str("Model Exchange: also provided\n");
            }
            if d.scheduled_execution.is_some() {
                text.push_str(
                    "Scheduled Execution: also provided (each input clock a model partition: dfc simulate --scheduled)\n",
                );
            }
            text.push_str(&format!(
                "platforms: {} (this dfc loads {})\n",
                if platforms.is_empty() {
                    "none".to_string()
                } else {
                    platforms.join(", ")
                },
                if d.fmi_version.starts_with("3.") {
                    master::import::HOST_TUPLE
                } else {
                    master::import::HOST_PLATFORM.0
                }
            ));
            if let Some(e) = &d.default_experiment {
                text.push_str(&format!(
                    "default experiment: start {:?}, stop {:?}, step {:?}\n",
                    e.start_time, e.stop_time, e.step_size
                ));
            }
            for s in &d.sampling {
                text.push_str(&format!(
                    "samples every {} s from {} s\n",
                    s.period, s.offset
                ));
            }
            for c in &d.clocks.clocks {
                text.push_str(&format!("{}\n", clock_line(c)));
            }
            let fmi3 = d.fmi_version.starts_with("3.");
            for v in &d.model_variables {
                // An FMI 3.0 variable is shown with the FMU's reference
                // and type (an array element with its array's).
                let (vr, ty) = match d.access.get(v.value_reference) {
                    Some(e) => (e.vr, e.ty.name()),
                    None => (v.value_reference, type_name(&v.kind, fmi3)),
                };
                text.push_str(&format!(
                    "  {:>5}  {:<24} {:<11} {:<11} {}\n",
                    vr,
                    v.name,
                    v.causality.as_str(),
                    ty,
                    v.description.as_deref().unwrap_or("")
                ));
            }
            emit(&text)?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// What `dfc info` says of a clock: its name, causality and reference,
/// when it ticks, and its priority.
fn clock_line(c: &fmi2::description::clocks::Clock) -> String {
    let when = match (c.interval_variability.is_periodic(), c.timing.interval()) {
        (true, Some(t)) => format!("ticks every {t} s from {} s", c.timing.shift()),
        (true, None) => "periodic, its interval set before the run".to_string(),
        (false, _) => "aperiodic".to_string(),
    };
    format!(
        "clock '{}' ({} {}, value reference {}): {when}{}",
        c.name,
        c.causality.as_str(),
        c.interval_variability,
        c.value_reference,
        c.priority
            .map(|p| format!(", priority {p}"))
            .unwrap_or_default()
    )
}

/// The type of a variable as its standard names it.
fn type_name(kind: &fmi2::description::VariableKind, fmi3: bool) -> &'static str {
    use fmi2::description::VariableKind;
    match (kind, fmi3) {
        (VariableKind::Real { .. }, false) => "Real",
        (VariableKind::Real { .. }, true) => "Float64",
        (VariableKind::Integer { .. }, false) => "Integer",
        (VariableKind::Integer { .. }, true) => "Int32",
        (VariableKind::Boolean { .. }, _) => "Boolean",
        (VariableKind::String { .. }, _) => "String",
        (VariableKind::Enumeration { .. }, _) => "Enumeration",
    }
}

/// Where the events of a run whose results go to `output` are listed:
/// `results.events.csv` beside `results.csv`.
fn events_file(output: &std::path::Path) -> PathBuf {
    let stem = output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("results");
    output.with_file_name(format!("{stem}.events.csv"))
}

/// Writes the events of Model Exchange components, if there were any, to
/// `results.events.csv` beside `output`, and says so.
fn list_events(
    output: &std::path::Path,
    events: &[(String, master::me::Event)],
    not_listed: u64,
) -> Result<()> {
    if events.is_empty() {
        return Ok(());
    }
    let file = events_file(output);
    dfc::simulate::write_events(&file, events, not_listed)
        .with_context(|| format!("writing {}", file.display()))?;
    say!(
        "{} events in Model Exchange components, listed in {}",
        events.len() as u64 + not_listed,
        file.display()
    );
    Ok(())
}
