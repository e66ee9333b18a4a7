//! The F-4E case study as a co-simulation: three laws (multirate, unirate
//! 12.5 ms, unirate 50 ms), each with ideal, 8, 10 and 12-bit converters,
//! driven by a 0.1 rad elevator command step (1 s) and a +-0.1 rad doublet
//! (10 s), with the plant stepped at 0.5 ms. Each run writes a CSV; the
//! summary sets the co-simulated responses beside the core's closed-loop
//! analysis of the same law.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use packaging::PackageError;

use sampled_data::analysis::damping_and_frequency;
use sampled_data::c2d::{continuous_poles, eigenvalues, zoh};
use sampled_data::margins::BrokenLoop;
use sampled_data::multirate::{ClosedLoopProgram, FeedbackGroup, MultirateLaw};
use sampled_data::wplane::to_w;
use sampled_data::{Complex, Continuous, DMatrix};

use master::cosim::{Mode, Recording, RunOptions, System};

/// One law of the case study and the converter rates that go with it.
#[derive(Debug, Clone, Copy)]
pub struct Law {
    /// Name (used in FMU names).
    pub name: &'static str,
    /// Base frame, seconds.
    pub base: f64,
    /// Stability-augmentation multiple.
    pub sas: u32,
    /// Decoupling multiple.
    pub decoupling: u32,
    /// ADC periods of u, w, q, theta.
    pub adc: [f64; 4],
    /// DAC periods of eta, thrust.
    pub dac: [f64; 2],
}

/// The three laws.
pub const LAWS: [Law; 3] = [
    Law {
        name: "multirate",
        base: 0.0125,
        sas: 1,
        decoupling: 4,
        adc: [0.05, 0.0125, 0.0125, 0.05],
        dac: [0.0125, 0.05],
    },
    Law {
        name: "uni12",
        base: 0.0125,
        sas: 1,
        decoupling: 1,
        adc: [0.0125; 4],
        dac: [0.0125; 2],
    },
    Law {
        name: "uni50",
        base: 0.05,
        sas: 1,
        decoupling: 1,
        adc: [0.05; 4],
        dac: [0.05; 2],
    },
];

/// Converter wordlengths (`None`: ideal).
pub const BITS: [Option<u32>; 4] = [None, Some(8), Some(10), Some(12)];

/// Plant communication step.
pub const PLANT_STEP: f64 = 0.0005;

/// Packages every FMU variant the case study runs into `out_dir`:
/// `Aircraft.fmu`, `Law_<law>.fmu` and `ADC_<law>_<bits>.fmu` /
/// `DAC_<law>_<bits>.fmu` (bits `ideal`, 8, 10, 12), from the cdylibs in
/// `binaries` (every platform given).
pub fn package(
    binaries: &packaging::Binaries,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PackageError> {
    package_as(packaging::Standard::Fmi2, binaries, out_dir)
}

/// [`package`] as archives of `std`: under FMI 3.0 the converters and
/// the laws carry their clocks.
pub fn package_as(
    std: packaging::Standard,
    binaries: &packaging::Binaries,
    out_dir: &Path,
) -> Result<Vec<PathBuf>, PackageError> {
    use packaging::Export;
    let io = |what: String, source: std::io::Error| PackageError::Io { what, source };
    use fmu_controller::config::ControllerConfig;
    use fmu_zoh_quantiser::config::{Bits, IdealTag, ZohConfig};
    let tmp = out_dir.join("configs");
    std::fs::create_dir_all(&tmp).map_err(|e| io(format!("creating {}", tmp.display()), e))?;
    let mut out = vec![packaging::package_as(
        std,
        None,
        fmu_plant::config::PlantConfig::default(),
        None,
        &binaries.of(Export::Plant),
        out_dir,
    )?];
    for Law {
        name: law,
        base,
        sas: n1,
        decoupling: n2,
        adc: adc_periods,
        dac: dac_periods,
    } in LAWS
    {
        let mut c = ControllerConfig {
            name: format!("Law_{law}"),
            base_period: base,
            ..ControllerConfig::default()
        };
        c.groups[0].multiple = Some(n1);
        c.groups[1].multiple = Some(n2);
        let path = tmp.join(format!("{}.toml", c.name));
        std::fs::write(&path, c.to_toml())
            .map_err(|e| io(format!("writing {}", path.display()), e))?;
        out.push(packaging::package_as(
            std,
            Some(&path),
            ControllerConfig::default(),
            None,
            &binaries.of(Export::Controller),
            out_dir,
        )?);
        for bits in BITS {
            let tag = bits.map_or("ideal".to_string(), |b| b.to_string());
            for (mut cfg, periods, kind) in [
                (ZohConfig::adc(), adc_periods.to_vec(), "ADC"),
                (ZohConfig::dac(), dac_periods.to_vec(), "DAC"),
            ] {
                cfg.name = format!("{kind}_{law}_{tag}");
                for (ch, p) in cfg.channels.iter_mut().zip(periods) {
                    ch.period = p;
                    ch.bits = bits.map_or(Bits::Ideal(IdealTag::None), Bits::Bits);
                }
                let path = tmp.join(format!("{}.toml", cfg.name));
                std::fs::write(&path, cfg.to_toml())
                    .map_err(|e| io(format!("writing {}", path.display()), e))?;
                out.push(packaging::package_as(
                    std,
                    Some(&path),
                    ZohConfig::adc(),
                    None,
                    &binaries.of(Export::Quantiser),
                    out_dir,
                )?);
            }
        }
    }
    Ok(out)
}

/// What one run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Law name.
    pub law: String,
    /// Converter bits.
    pub bits: Option<u32>,
    /// "step" or "doublet".
    pub input: &'static str,
    /// CSV written.
    pub csv: PathBuf,
    /// Largest |q|, rad/s.
    pub peak_q: f64,
    /// Largest deviation of q from the straight line between its values at
    /// consecutive base frames: the intersample ripple at the sampling
    /// frequency, rad/s.
    pub ripple_q: f64,
    /// Peak-to-peak q over the last 2 s (doublet runs): what quantisation
    /// leaves once the response has died out, rad/s.
    pub residual_q: Option<f64>,
}

/// The core's view of a law.
#[derive(Debug, Clone, PartialEq)]
pub struct LawAnalysis {
    /// Law name.
    pub law: String,
    /// Closed-loop short period, exact (zeta, omega_n rad/s).
    pub exact: (f64, f64),
    /// The study's w-plane approximation `A_w - B_w H` (unirate laws).
    pub approx: Option<(f64, f64)>,
    /// The base period, s.
    pub base: f64,
    /// The margins at each loop break, by plant input (eta, thrust).
    pub margins: Vec<(String, sampled_data::margins::Margins)>,
}

impl LawAnalysis {
    /// The 0.35..1.3 short-period damping requirement on the exact value.
    pub fn passes(&self) -> bool {
        (0.35..=1.3).contains(&self.exact.0)
    }
}

fn short_period(poles: &[Complex<f64>]) -> (f64, f64) {
    let s = poles
        .iter()
        .copied()
        .filter(|s| s.im > 0.0)
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or_default();
    damping_and_frequency(s)
}

fn param(d: &fmi2::ModelDescription, name: &str) -> Result<f64, String> {
    d.model_variables
        .iter()
        .find(|v| v.name == name)
        .and_then(|v| match v.kind {
            fmi2::description::VariableKind::Real { start, .. } => start,
            _ => None,
        })
        .ok_or_else(|| format!("{}: no parameter {name}", d.model_name))
}

fn matrix(
    d: &fmi2::ModelDescription,
    name: &str,
    r: usize,
    c: usize,
) -> Result<DMatrix<f64>, String> {
    let mut m = DMatrix::zeros(r, c);
    for i in 0..r {
        for j in 0..c {
            m[(i, j)] = param(d, &format!("{name}[{},{}]", i + 1, j + 1))?;
        }
    }
    Ok(m)
}

/// The core's analysis of `law`, from the plant's and the law's FMU
/// parameters.
pub fn analyse(
    plant: &fmi2::ModelDescription,
    law_fmu: &fmi2::ModelDescription,
    law: &Law,
) -> Result<LawAnalysis, String> {
    analyse_with_loops(plant, law_fmu, law).map(|(a, _)| a)
}

/// [`analyse`], and the loops broken at each input, in the order of its
/// margins (what the margin charts are drawn from).
fn analyse_with_loops(
    plant: &fmi2::ModelDescription,
    law_fmu: &fmi2::ModelDescription,
    law: &Law,
) -> Result<(LawAnalysis, Vec<BrokenLoop>), String> {
    let sys = Continuous::with_state_output(matrix(plant, "A", 4, 4)?, matrix(plant, "B", 4, 2)?)
        .map_err(|e| e.to_string())?;
    let h1 = matrix(law_fmu, "stability_augmentation.H", 2, 4)?;
    let h2 = matrix(law_fmu, "decoupling.H", 2, 4)?;
    // u = v - H y with the controller's H applied to the measured states.
    let core = MultirateLaw::new(
        law.base,
        vec![
            FeedbackGroup {
                multiple: law.sas as usize,
                gain: h1.clone(),
                mixing: DMatrix::zeros(2, 2),
            },
            FeedbackGroup {
                multiple: law.decoupling as usize,
                gain: h2.clone(),
                mixing: DMatrix::identity(2, 2),
            },
        ],
        0,
    )
    .and_then(|l| {
        l.with_input_hold(
            law.dac
                .iter()
                .map(|p| (p / law.base).round() as usize)
                .collect(),
        )
    })
    .map_err(|e| e.to_string())?;
    let cl = ClosedLoopProgram::new(&sys, &core).map_err(|e| e.to_string())?;
    let z = eigenvalues(&cl.phi_cl, "closed-loop Phi").map_err(|e| e.to_string())?;
    let exact = short_period(&continuous_poles(&z, cl.period).map_err(|e| e.to_string())?);
    let approx = if law.sas == law.decoupling {
        let w =
            to_w(&zoh(&sys, law.base).map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
        let closed = w.close_loop(&(&h1 + &h2)).map_err(|e| e.to_string())?;
        let zs: Vec<Complex<f64>> = eigenvalues(&closed.approx_a, "A_w - B_w H")
            .map_err(|e| e.to_string())?
            .into_iter()
            .map(sampled_data::wplane::w_to_z)
            .collect();
        Some(short_period(
            &continuous_poles(&zs, law.base).map_err(|e| e.to_string())?,
        ))
    } else {
        None
    };
    let mut margins = Vec::new();
    let mut loops = Vec::new();
    for (i, input) in ["eta", "thrust"].iter().enumerate() {
        if core.feeds_back(i) {
            let (l, m) = BrokenLoop::multirate(&sys, &core, i)
                .and_then(|l| l.margins().map(|m| (l, m)))
                .map_err(|e| format!("{}: margins at {input}: {e}", law.name))?;
            margins.push((input.to_string(), m));
            loops.push(l);
        }
    }
    let analysis = LawAnalysis {
        law: law.name.to_string(),
        exact,
        approx,
        base: law.base,
        margins,
    };
    Ok((analysis, loops))
}

fn bits_tag(bits: Option<u32>) -> String {
    bits.map_or("ideal".to_string(), |b| b.to_string())
}

/// Runs one law with one wordlength and one input; returns the recording.
pub fn simulate(
    fmus: &Path,
    law: &Law,
    bits: Option<u32>,
    doublet: bool,
    stop: f64,
) -> Result<Recording, String> {
    simulate_with(fmus, law, bits, doublet, stop, false)
}

/// [`simulate`], with the law run through FMI 3.0 Scheduled Execution
/// when `scheduled` (its rate groups' partitions activated at their
/// ticks).
pub fn simulate_with(
    fmus: &Path,
    law: &Law,
    bits: Option<u32>,
    doublet: bool,
    stop: f64,
    scheduled: bool,
) -> Result<Recording, String> {
    let tag = bits_tag(bits);
    let mut s = System::new();
    let e = |e: master::cosim::SystemError| e.to_string();
    s.add("plant", &fmus.join("Aircraft.fmu")).map_err(e)?;
    s.add("adc", &fmus.join(format!("ADC_{}_{tag}.fmu", law.name)))
        .map_err(e)?;
    s.add("controller", &fmus.join(format!("Law_{}.fmu", law.name)))
        .map_err(e)?;
    if scheduled {
        s.set_interface("controller", master::cosim::Interface::ScheduledExecution)
            .map_err(e)?;
    }
    s.add("dac", &fmus.join(format!("DAC_{}_{tag}.fmu", law.name)))
        .map_err(e)?;
    for x in ["u", "w", "q", "theta"] {
        s.connect(&format!("plant.{x}"), &format!("adc.{x}"))
            .map_err(e)?;
        s.connect(&format!("adc.{x}_out"), &format!("controller.{x}"))
            .map_err(e)?;
    }
    for u in ["eta", "thrust"] {
        s.connect(&format!("controller.{u}"), &format!("dac.{u}"))
            .map_err(e)?;
        s.connect(&format!("dac.{u}_out"), &format!("plant.{u}"))
            .map_err(e)?;
    }
    let eta_cmd = s.add_input("eta_cmd", &["controller.eta_cmd"]).map_err(e)?;
    // The states and the elevator path first (the summary reads them by
    // position), then every converter value, so that a reader of the CSV
    // can check each sample against its input and its code.
    let columns = [
        "plant.u",
        "plant.w",
        "plant.q",
        "plant.theta",
        "controller.eta",
        "dac.eta_out",
        "controller.thrust",
        "dac.thrust_out",
        "dac.eta_code",
        "dac.thrust_code",
        "adc.u_out",
        "adc.w_out",
        "adc.q_out",
        "adc.theta_out",
        "adc.u_code",
        "adc.w_code",
        "adc.q_code",
        "adc.theta_code",
        "adc.saturations",
        "dac.saturations",
    ];
    let opts = RunOptions {
        start: 0.0,
        stop,
        step: Some(PLANT_STEP),
        interval: None,
        mode: Mode::GaussSeidel,
        record: columns.iter().map(|c| c.to_string()).collect(),
        initial: master::cosim::Initial::Propagated,
    };
    // Step: 0.1 rad throughout; doublet: +0.1 on [0, 1), -0.1 on [1, 2).
    let mut drive = |t: f64, v: &mut [f64]| {
        v[eta_cmd] = if !doublet || t < 1.0 {
            0.1
        } else if t < 2.0 {
            -0.1
        } else {
            0.0
        };
    };
    let mut rec = Recording::default();
    s.run(&opts, &mut drive, &mut rec).map_err(e)?;
    Ok(rec)
}

/// Peak q, ripple of q about its frame-to-frame line, and the residual
/// peak-to-peak over the last `tail` seconds.
pub fn measures(rec: &Recording, base: f64, tail: Option<f64>) -> (f64, f64, Option<f64>) {
    let q: Vec<(f64, f64)> = rec.rows.iter().map(|r| (r[0], r[3])).collect();
    let peak = q.iter().fold(0.0f64, |m, (_, v)| m.max(v.abs()));
    let per = (base / PLANT_STEP).round() as usize;
    let mut ripple = 0.0f64;
    for chunk in q.windows(per + 1).step_by(per) {
        let (a, b) = (chunk[0].1, chunk[per].1);
        for (j, (_, v)) in chunk.iter().enumerate() {
            let line = a + (b - a) * j as f64 / per as f64;
            ripple = ripple.max((v - line).abs());
        }
    }
    let residual = tail.map(|tail| {
        let end = q.last().map_or(0.0, |x| x.0);
        let last: Vec<f64> = q
            .iter()
            .filter(|(t, _)| *t >= end - tail)
            .map(|x| x.1)
            .collect();
        last.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - last.iter().copied().fold(f64::INFINITY, f64::min)
    });
    (peak, ripple, residual)
}

/// Everything the study produced.
#[derive(Debug, Clone)]
pub struct Study {
    /// The core's analysis of each law.
    pub analyses: Vec<LawAnalysis>,
    /// Each co-simulated run.
    pub results: Vec<RunResult>,
    /// SVG plots written.
    pub plots: Vec<PathBuf>,
}

/// The plotted states, with their units.
const STATES: [(&str, &str); 4] = [
    ("plant.u", "u (m/s)"),
    ("plant.w", "w (m/s)"),
    ("plant.q", "q (rad/s)"),
    ("plant.theta", "theta (rad)"),
];

fn state_panels(runs: &[(String, &Recording)]) -> Result<Vec<crate::plot::Panel>, String> {
    let labelled: Vec<(&str, &Recording)> = runs.iter().map(|(l, r)| (l.as_str(), *r)).collect();
    let columns: Vec<String> = STATES.iter().map(|(c, _)| c.to_string()).collect();
    let mut panels = crate::plot::panels(&labelled, &columns)?;
    // Titles with units rather than column names.
    for (p, (_, title)) in panels.iter_mut().zip(STATES) {
        p.title = title.to_string();
    }
    Ok(panels)
}

/// Runs the whole study; `stops` are the step and doublet durations.
pub fn run(fmus: &Path, out: &Path, stops: (f64, f64)) -> Result<Study, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("creating {}: {e}", out.display()))?;
    let plant = master::import::Fmu::open(&fmus.join("Aircraft.fmu"))
        .map_err(|e| e.to_string())?
        .description
        .clone();
    let mut analyses = Vec::new();
    let mut results = Vec::new();
    let mut recordings = std::collections::BTreeMap::new();
    let mut margin_plots = Vec::new();
    for law in &LAWS {
        let law_fmu = master::import::Fmu::open(&fmus.join(format!("Law_{}.fmu", law.name)))
            .map_err(|e| e.to_string())?
            .description
            .clone();
        let (analysis, loops) = analyse_with_loops(&plant, &law_fmu, law)?;
        // The Bode and Nichols charts of each loop break, named after the
        // law and the input.
        for (l, (input, m)) in loops.iter().zip(&analysis.margins) {
            let name = format!("{} {input}", law.name);
            margin_plots.extend(crate::design::margin_charts(l, &name, m, 400, out)?);
        }
        analyses.push(analysis);
        for bits in BITS {
            for (input, doublet, stop) in [("step", false, stops.0), ("doublet", true, stops.1)] {
                let rec = simulate(fmus, law, bits, doublet, stop)?;
                let rec = &*recordings.entry((law.name, bits, input)).or_insert(rec);
                let csv = out.join(format!("{}_{}_{input}.csv", law.name, bits_tag(bits)));
                std::fs::write(&csv, rec.to_csv())
                    .map_err(|e| format!("writing {}: {e}", csv.display()))?;
                let (peak_q, ripple_q, residual_q) =
                    measures(rec, law.base, doublet.then_some(2.0));
                results.push(RunResult {
                    law: law.name.to_string(),
                    bits,
                    input,
                    csv,
                    peak_q,
                    ripple_q,
                    residual_q,
                });
            }
        }
    }
    // Plots: per law and input, the four wordlengths; per input, the three
    // laws with ideal converters.
    let mut plots = Vec::new();
    for input in ["step", "doublet"] {
        for law in &LAWS {
            let runs: Vec<(String, &Recording)> = BITS
                .iter()
                .filter_map(|b| {
                    recordings.get(&(law.name, *b, input)).map(|r| {
                        let label = b.map_or("ideal".to_string(), |b| format!("{b} bits"));
                        (label, r)
                    })
                })
                .collect();
            let path = out.join(format!("{}_{input}.svg", law.name));
            let title = format!("F-4E, {} law, {input}: converter wordlengths", law.name);
            crate::plot::write_svg(&path, &title, "time (s)", &state_panels(&runs)?)?;
            plots.push(path);
        }
        let runs: Vec<(String, &Recording)> = LAWS
            .iter()
            .filter_map(|l| {
                recordings
                    .get(&(l.name, None, input))
                    .map(|r| (l.name.to_string(), r))
            })
            .collect();
        let path = out.join(format!("laws_{input}.svg"));
        let title = format!("F-4E, {input}: the three laws, ideal converters");
        crate::plot::write_svg(&path, &title, "time (s)", &state_panels(&runs)?)?;
        plots.push(path);
    }
    plots.extend(margin_plots);
    Ok(Study {
        analyses,
        results,
        plots,
    })
}

/// Writes `summary.md` and `report.html` into `out`; returns their paths.
pub fn write_summary(study: &Study, out: &Path) -> Result<(PathBuf, PathBuf), String> {
    let text = summary(study);
    let path = out.join("summary.md");
    std::fs::write(&path, &text).map_err(|e| format!("writing {}: {e}", path.display()))?;
    let report = crate::report::write(
        out,
        "F-4E case study: co-simulated loop",
        &text,
        &study.plots,
    )?;
    Ok((path, report))
}

/// The summary as markdown.
pub fn summary(study: &Study) -> String {
    let (analyses, results) = (&study.analyses, &study.results);
    let mut s = String::from("# F-4E case study (Mach 1.1, sea level): co-simulated loop\n\n## Closed-loop short period (core, u = v - H x)\n\n| law | zeta exact | omega_n exact (rad/s) | zeta, study's w-plane approx | 0.35..1.3 |\n|---|---:|---:|---:|---|\n");
    for a in analyses {
        let approx = a.approx.map_or("n/a (multirate)".to_string(), |(z, w)| {
            format!("{z:.3} ({w:.2} rad/s)")
        });
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.2} | {approx} | {} |",
            a.law,
            a.exact.0,
            a.exact.1,
            if a.passes() { "pass" } else { "FAIL" }
        );
    }
    s.push_str("\n## Stability margins (core, one loop broken at a time at each plant input; multirate laws through their program-period loop; frequencies in rad/s)\n\n");
    let breaks: Vec<(String, sampled_data::margins::Margins)> = analyses
        .iter()
        .flat_map(|a| {
            a.margins
                .iter()
                .map(|(input, m)| (format!("{} at {input}", a.law), m.clone()))
        })
        .collect();
    s.push_str(&crate::design::margins_table(&breaks, 6.0, 45.0));
    s.push_str("\n## Responses (plant stepped at 0.5 ms; q in rad/s)\n\n| law | converters | input | peak q | q ripple at the sampling frequency | residual q p-p (last 2 s) |\n|---|---|---|---:|---:|---:|\n");
    for r in results {
        let bits = r.bits.map_or("ideal".to_string(), |b| format!("{b} bits"));
        let residual = r.residual_q.map_or("-".to_string(), |v| format!("{v:.2e}"));
        let _ = writeln!(
            s,
            "| {} | {bits} | {} | {:.4} | {:.2e} | {residual} |",
            r.law, r.input, r.peak_q, r.ripple_q
        );
    }
    if !study.plots.is_empty() {
        s.push_str("\n## Plots\n\nTime histories of u, w, q and theta per law and input; the Bode and Nichols charts of each loop break (`margins-<law>_<input>-*.svg`).\n\n");
        for p in &study.plots {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let _ = writeln!(s, "- [{name}]({name})");
        }
    }
    s
}
