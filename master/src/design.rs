//! `dfc design`: the design workflow of the method over the core, driven
//! by the same plant (and controller) config files the FMUs use. Each
//! command returns a markdown report and writes its SVG plots.
//!
//! - `policy`: covariance divergence (exact and the study's Euler rule),
//!   the time each state reaches its accepted variance, the proposed
//!   grouping into power-of-two multiples of a base period, the covariance
//!   under that policy (rows and columns reset when sampled), and the
//!   z-plane margin of every mode at each period;
//! - `boundary`: the largest period each mode allows and the Nyquist limit;
//! - `wordlength`: bits per mode at a period, and bits against period;
//! - `rootlocus`: one channel's two-parameter root locus in z, w and w',
//!   with its transfer-function factors per period;
//! - `wplane`: a multirate law's open-loop w and w' models and closed
//!   loop, with the analysis parameters of every pole and a band check.
//!
//! Without a plant file the default F-4E plant is used, and `policy` then
//! defaults to the thresholds that reproduce the study's policy with
//! `Qc = 0.1 I`: u 0.01 (m/s)^2, w 200 (m/s)^2, q 7 (rad/s)^2, theta 0.04
//! rad^2.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fmu_plant::config::{Plant, PlantConfig};
use sampled_data::analysis::{damping_and_frequency, MarginRule, PoleParameters};
use sampled_data::c2d::{continuous_poles, eigenvalues, zoh};
use sampled_data::design::{
    boundaries, channel, map_factors, policy_history, root_locus, wordlengths, Factors,
    PolicyProblem,
};
use sampled_data::noise::{covariance_euler, Resets};
use sampled_data::wplane::{to_w, to_w_prime, z_to_w};
use sampled_data::{Complex, DMatrix};

use crate::cosim::nearest;
use crate::plot::{write_svg, Panel, Series};

/// The F-4E thresholds documented above, by state name.
pub const F4E_THRESHOLDS: [(&str, f64); 4] =
    [("u", 0.01), ("w", 200.0), ("q", 7.0), ("theta", 0.04)];

/// What a design command produced.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// The tables, as markdown.
    pub text: String,
    /// SVG files written.
    pub plots: Vec<PathBuf>,
}

/// Reads and validates a plant config, or the default F-4E plant.
pub fn load_plant(path: Option<&Path>) -> Result<Plant, String> {
    match path {
        Some(p) => PlantConfig::from_file(p)
            .and_then(|c| c.validate(&p.display().to_string()))
            .map_err(|e| e.to_string()),
        None => PlantConfig::default()
            .validate("<default F-4E plant>")
            .map_err(|e| e.to_string()),
    }
}

fn index_of(kind: &str, names: &[String], want: &str) -> Result<usize, String> {
    names.iter().position(|n| n == want).ok_or_else(|| {
        format!(
            "unknown {kind} '{want}' (nearest: {})",
            nearest(want, names.iter().map(String::as_str))
        )
    })
}

fn names(chs: &[fmi2::config::Signal]) -> Vec<String> {
    chs.iter().map(|c| c.name.clone()).collect()
}

fn fmt_c(z: Complex<f64>) -> String {
    if z.im.abs() < 1e-12 * z.norm().max(1e-300) {
        format!("{:.6}", z.re)
    } else {
        format!(
            "{:.6} {} {:.6}j",
            z.re,
            if z.im < 0.0 { "-" } else { "+" },
            z.im.abs()
        )
    }
}

fn upper(poles: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut v: Vec<Complex<f64>> = poles.iter().copied().filter(|p| p.im >= 0.0).collect();
    v.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    v
}

/// Parses `Qc`: one number (times the identity) or rows `a,b;c,d`.
pub fn parse_qc(text: &str, inputs: usize) -> Result<DMatrix<f64>, String> {
    let bad = |e: String| format!("--qc {text}: {e}");
    let rows: Vec<Vec<f64>> = text
        .split(';')
        .map(|r| {
            r.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .map_err(|_| bad(format!("'{}' is not a number", v.trim())))
                })
                .collect()
        })
        .collect::<Result<_, _>>()?;
    let m = if rows.len() == 1 && rows[0].len() == 1 {
        DMatrix::identity(inputs, inputs) * rows[0][0]
    } else {
        if rows.len() != inputs || rows.iter().any(|r| r.len() != inputs) {
            return Err(bad(format!(
                "give one number or a {inputs} x {inputs} matrix (rows separated by ';')"
            )));
        }
        DMatrix::from_fn(inputs, inputs, |i, j| rows[i][j])
    };
    if m.iter().any(|v| !v.is_finite()) || m.diagonal().iter().any(|v| *v < 0.0) {
        return Err(bad(
            "the intensity must be finite with a non-negative diagonal".to_string(),
        ));
    }
    Ok(m)
}

fn parse_pairs(what: &str, items: &[String]) -> Result<Vec<(String, f64)>, String> {
    items
        .iter()
        .map(|s| {
            let (k, v) = s
                .split_once('=')
                .ok_or_else(|| format!("{what} {s}: expected name=value"))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| format!("{what} {s}: '{}' is not a number", v.trim()))?;
            Ok((k.trim().to_string(), v))
        })
        .collect()
}

fn positive(what: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!(
            "{what} must be a positive number of seconds, got {v}"
        ))
    }
}

/// Arguments of `dfc design policy`.
#[derive(Debug, Clone)]
pub struct PolicyArgs {
    /// Plant config (default: the F-4E).
    pub plant: Option<PathBuf>,
    /// Noise intensity (one number or a matrix).
    pub qc: String,
    /// `state=variance`.
    pub thresholds: Vec<String>,
    /// Propagation horizon, s.
    pub horizon: f64,
    /// Record step, s.
    pub resolution: f64,
    /// Base period instead of the proposed one.
    pub base: Option<f64>,
    /// Output folder for the plot.
    pub out: PathBuf,
}

/// `dfc design policy`.
pub fn policy(args: &PolicyArgs) -> Result<Report, String> {
    let plant = load_plant(args.plant.as_deref())?;
    let (states, inputs) = (names(&plant.config.states), names(&plant.config.inputs));
    let sys = &plant.system;
    let qc = parse_qc(&args.qc, inputs.len())?;
    positive("--horizon", args.horizon)?;
    positive("--resolution", args.resolution)?;
    if let Some(b) = args.base {
        positive("--base", b)?;
    }
    let given = parse_pairs("--threshold", &args.thresholds)?;
    let mut thresholds = vec![f64::NAN; states.len()];
    for (name, v) in &given {
        thresholds[index_of("state", &states, name)?] = *v;
    }
    if args.plant.is_none() {
        for (name, v) in F4E_THRESHOLDS {
            if let Some(i) = states.iter().position(|s| s == name) {
                if thresholds[i].is_nan() {
                    thresholds[i] = v;
                }
            }
        }
    }
    if let Some(i) = thresholds.iter().position(|t| t.is_nan()) {
        return Err(format!(
            "no threshold for state '{}': give --threshold {}=VARIANCE for every state",
            states[i], states[i]
        ));
    }
    let problem = PolicyProblem {
        states: &states,
        inputs: &inputs,
        a: sys.a(),
        b: sys.b(),
        qc: &qc,
        thresholds: &thresholds,
        resolution: args.resolution,
        horizon: args.horizon,
        base: args.base,
    };
    let p = problem.propose().map_err(|e| e.to_string())?;
    let q = sys.b() * &qc * sys.b().transpose();
    let n = states.len();
    let records = (args.horizon / args.resolution).ceil() as usize;
    let euler = covariance_euler(
        sys.a(),
        &q,
        &DMatrix::zeros(n, n),
        args.resolution,
        records,
        &Resets::none(n),
    )
    .map_err(|e| e.to_string())?;
    let under = policy_history(&problem, &p).map_err(|e| e.to_string())?;
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# Sampling policy: {}\n\nWhite noise of intensity Qc = {} through B from zero covariance; a state's period is the time its variance reaches the accepted level (exact discrete propagation; the study's Euler rule beside it).\n\n| state | accepted variance | reached, exact (s) | reached, Euler (s) | multiple | period (s) | peak under the policy |\n|---|---:|---:|---:|---:|---:|---:|",
        plant.config.name, args.qc
    );
    for i in 0..n {
        let e = euler
            .time_to_reach(i, thresholds[i])
            .map_or("-".to_string(), |v| format!("{v:.5}"));
        let peak = under.variances.iter().map(|v| v[i]).fold(0.0, f64::max);
        let _ = writeln!(
            t,
            "| {} | {:.4e} | {:.5} | {e} | {} | {} | {:.4e} |",
            states[i],
            thresholds[i],
            p.state_times[i],
            p.state_multiples[i],
            p.base * p.state_multiples[i] as f64,
            peak
        );
    }
    let _ = writeln!(
        t,
        "\n| input | reached (s) | multiple | period (s) |\n|---|---:|---:|---:|"
    );
    for ((name, time), multiple) in inputs.iter().zip(&p.input_times).zip(&p.input_multiples) {
        let _ = writeln!(
            t,
            "| {name} | {} | {multiple} | {} |",
            time.map_or("never".to_string(), |v| format!("{v:.5}")),
            p.base * *multiple as f64
        );
    }
    let mut multiples: Vec<u64> = p
        .state_multiples
        .iter()
        .chain(&p.input_multiples)
        .copied()
        .collect();
    multiples.sort();
    multiples.dedup();
    let _ = writeln!(t, "\nProposed policy, base period {} s:", p.base);
    for m in &multiples {
        let members: Vec<&str> = states
            .iter()
            .zip(&p.state_multiples)
            .chain(inputs.iter().zip(&p.input_multiples))
            .filter(|(_, k)| *k == m)
            .map(|(s, _)| s.as_str())
            .collect();
        let _ = writeln!(
            t,
            "- every {} s: {}",
            p.base * *m as f64,
            members.join(", ")
        );
    }
    let rule = MarginRule::default();
    let modes = boundaries(sys.a(), &rule).map_err(|e| e.to_string())?;
    let _ = write!(
        t,
        "\n## z-plane margin (exp(sigma h) >= 0.45, omega h <= pi/4) at each period\n\n| mode s | zeta | omega_n (rad/s) | largest h (s) |"
    );
    for m in &multiples {
        let _ = write!(t, " h = {} s |", p.base * *m as f64);
    }
    let _ = write!(t, "\n|---|---:|---:|---:|");
    for _ in &multiples {
        t.push_str("---|");
    }
    t.push('\n');
    for b in &modes {
        let (z, w) = damping_and_frequency(b.s);
        let limit = b.limit();
        let _ = write!(
            t,
            "| {} | {z:.3} | {w:.4} | {} |",
            fmt_c(b.s),
            limit.map_or("none".to_string(), |l| format!("{l:.4}"))
        );
        for m in &multiples {
            let h = p.base * *m as f64;
            let ok = limit.is_none_or(|l| h <= l);
            let _ = write!(t, " {} |", if ok { "ok" } else { "VIOLATED" });
        }
        t.push('\n');
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let slowest = p.state_times.iter().copied().fold(0.0, f64::max);
    let panels: Vec<Panel> = (0..n)
        .map(|i| {
            let line = |h: &sampled_data::noise::CovarianceHistory| -> Vec<(f64, f64)> {
                h.times
                    .iter()
                    .zip(&h.variances)
                    .map(|(t, v)| (*t, v[i]))
                    .collect()
            };
            // Up to half again the slowest divergence time, and values up to
            // three times the accepted level: enough to see each state cross
            // its level and the policy keep it below.
            let top = args.horizon.min(1.5 * slowest);
            let cap = 3.0 * thresholds[i];
            let clip = |v: Vec<(f64, f64)>| {
                v.into_iter()
                    .take_while(|(t, x)| *t <= top && *x <= cap)
                    .collect()
            };
            Panel {
                title: format!("{} variance", states[i]),
                series: vec![
                    Series {
                        label: "open loop, exact".into(),
                        points: clip(line(&p.history)),
                    },
                    Series {
                        label: "open loop, Euler".into(),
                        points: clip(line(&euler)),
                    },
                    Series {
                        label: "under the policy".into(),
                        points: clip(line(&under)),
                    },
                    Series {
                        label: "accepted".into(),
                        points: vec![(0.0, thresholds[i]), (top, thresholds[i])],
                    },
                ],
            }
        })
        .collect();
    let path = args.out.join("policy.svg");
    write_svg(
        &path,
        &format!("{}: covariance divergence", plant.config.name),
        "time (s)",
        &panels,
    )?;
    Ok(Report {
        text: t,
        plots: vec![path],
    })
}

/// `dfc design boundary`.
pub fn boundary(plant: Option<&Path>) -> Result<Report, String> {
    let plant = load_plant(plant)?;
    let modes = boundaries(plant.system.a(), &MarginRule::default()).map_err(|e| e.to_string())?;
    let mut t = format!(
        "# Period boundaries: {}\n\n| mode s | zeta | omega_n (rad/s) | h by exp(sigma h) >= 0.45 (s) | h by omega h <= pi/4 (s) | largest h (s) | Nyquist pi/omega (s) |\n|---|---:|---:|---:|---:|---:|---:|\n",
        plant.config.name
    );
    let f = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
    let mut overall: Option<f64> = None;
    for b in &modes {
        let (z, w) = damping_and_frequency(b.s);
        let limit = b.limit();
        if let Some(l) = limit {
            overall = Some(overall.map_or(l, |o| o.min(l)));
        }
        let _ = writeln!(
            t,
            "| {} | {z:.3} | {w:.4} | {} | {} | {} | {} |",
            fmt_c(b.s),
            f(b.by_radius),
            f(b.by_angle),
            f(limit),
            f(b.nyquist)
        );
    }
    let _ = writeln!(t, "\nLargest period for all modes: {} s", f(overall));
    Ok(Report {
        text: t,
        plots: Vec::new(),
    })
}

/// `dfc design wordlength`.
pub fn wordlength(
    plant: Option<&Path>,
    sigma_x: f64,
    period: f64,
    periods: &[f64],
    out: &Path,
) -> Result<Report, String> {
    let plant = load_plant(plant)?;
    positive("--period", period)?;
    if !(sigma_x.is_finite() && sigma_x > 0.0) {
        return Err(format!(
            "--sigma-x must be a positive number, got {sigma_x}"
        ));
    }
    let at = wordlengths(plant.system.a(), sigma_x, period).map_err(|e| e.to_string())?;
    let mut t = format!(
        "# Wordlength: {} (state noise sigma_x = {sigma_x}, h = {period} s)\n\nW = log2(1 / (sqrt(12) sigma_x sqrt(-(lambda h)^2 - 2 lambda h))) per mode lambda = Re(s):\n\n| mode s | lambda | bits |\n|---|---:|---:|\n",
        plant.config.name
    );
    for (s, w) in &at {
        let _ = writeln!(
            t,
            "| {} | {:.4} | {:.2} (use {}) |",
            fmt_c(*s),
            s.re,
            w,
            w.ceil().max(1.0)
        );
    }
    let mut series: Vec<Series> = at
        .iter()
        .map(|(s, _)| Series {
            label: format!("mode {}", fmt_c(*s)),
            points: Vec::new(),
        })
        .collect();
    let _ = write!(t, "\n| h (s) |");
    for (s, _) in &at {
        let _ = write!(t, " {} |", fmt_c(*s));
    }
    let _ = write!(t, "\n|---:|");
    for _ in &at {
        t.push_str("---:|");
    }
    t.push('\n');
    for &h in periods {
        positive("--periods", h)?;
        let row = wordlengths(plant.system.a(), sigma_x, h).map_err(|e| e.to_string())?;
        let _ = write!(t, "| {h} |");
        for (k, (_, w)) in row.iter().enumerate() {
            let _ = write!(t, " {w:.2} |");
            series[k].points.push((h, *w));
        }
        t.push('\n');
    }
    t.push_str("\nFaster sampling needs more bits: there is an upper bound on the useful rate, not only the Nyquist lower bound.\n");
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let path = out.join("wordlength.svg");
    write_svg(
        &path,
        &format!("{}: bits against sampling period", plant.config.name),
        "period (s)",
        &[Panel {
            title: "bits".into(),
            series,
        }],
    )?;
    Ok(Report {
        text: t,
        plots: vec![path],
    })
}

fn factors_row(plane: &str, f: &Factors) -> String {
    let list = |v: &[Complex<f64>]| {
        if v.is_empty() {
            "-".to_string()
        } else {
            v.iter().map(|z| fmt_c(*z)).collect::<Vec<_>>().join(", ")
        }
    };
    format!(
        "| {plane} | {:.6e} | {} | {} |\n",
        f.gain,
        list(&f.zeros),
        list(&f.poles)
    )
}

/// `dfc design rootlocus`.
pub fn rootlocus(
    plant: Option<&Path>,
    input: &str,
    output: &str,
    periods: &[f64],
    gains: &[f64],
    out: &Path,
) -> Result<Report, String> {
    let plant = load_plant(plant)?;
    let i = index_of("input", &names(&plant.config.inputs), input)?;
    let o = index_of("output", &names(&plant.config.outputs), output)?;
    if periods.is_empty() || gains.is_empty() {
        return Err("give at least one period and one gain".to_string());
    }
    for &h in periods {
        positive("--periods", h)?;
    }
    let locus = root_locus(&plant.system, i, o, periods, gains).map_err(|e| e.to_string())?;
    let mut t = format!(
        "# Root locus: {}, {input} -> {output}, u = v - K y, K from {} to {}\n",
        plant.config.name,
        gains[0],
        gains[gains.len() - 1]
    );
    for &h in periods {
        let ch = channel(&plant.system, i, o, h).map_err(|e| e.to_string())?;
        let _ = writeln!(
            t,
            "\n## h = {h} s\n\n| plane | gain | zeros | poles |\n|---|---:|---|---|"
        );
        t.push_str(&factors_row("z", &ch.z));
        t.push_str(&factors_row("w", &map_factors(&ch, 1.0)));
        t.push_str(&factors_row("w'", &map_factors(&ch, 2.0 / h)));
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut plots = Vec::new();
    for (plane, name) in [
        ("z", "rootlocus_z.svg"),
        ("w", "rootlocus_w.svg"),
        ("w'", "rootlocus_w_prime.svg"),
    ] {
        let mut series = Vec::new();
        for (ip, &h) in periods.iter().enumerate() {
            let map = |z: Complex<f64>| match plane {
                "z" => z,
                "w" => z_to_w(z),
                _ => z_to_w(z) * (2.0 / h),
            };
            let n = locus[ip][0].len();
            // One line per branch (roots keep their order along the gains).
            for b in 0..n {
                series.push(Series {
                    label: if b == 0 {
                        format!("h = {h} s")
                    } else {
                        String::new()
                    },
                    points: locus[ip]
                        .iter()
                        .map(|roots| {
                            let w = map(roots[b]);
                            (w.re, w.im)
                        })
                        .collect(),
                });
            }
        }
        if plane == "z" {
            series.push(Series {
                label: "unit circle".into(),
                points: (0..=200)
                    .map(|k| {
                        let a = k as f64 * std::f64::consts::PI / 100.0;
                        (a.cos(), a.sin())
                    })
                    .collect(),
            });
        }
        let path = out.join(name);
        write_svg(
            &path,
            &format!(
                "{}: root locus of {input} -> {output} in the {plane} plane",
                plant.config.name
            ),
            "real part",
            &[Panel {
                title: format!("imaginary part ({plane})"),
                series,
            }],
        )?;
        plots.push(path);
    }
    Ok(Report { text: t, plots })
}

/// Arguments of `dfc design wplane`.
#[derive(Debug, Clone)]
pub struct WplaneArgs {
    /// Plant config (default: the F-4E).
    pub plant: Option<PathBuf>,
    /// Controller config (default: the case-study law).
    pub law: Option<PathBuf>,
    /// `input=period` holds of the plant inputs (default: the frame of
    /// the fastest group writing each).
    pub schedule: Vec<String>,
    /// Accepted damping band of oscillatory closed-loop modes.
    pub band: (f64, f64),
}

/// `dfc design wplane`.
pub fn wplane(args: &WplaneArgs) -> Result<Report, String> {
    use fmu_controller::config::ControllerConfig;
    use sampled_data::multirate::{
        ClosedLoopProgram, FeedbackGroup, InputGroup, MultirateLaw, ProgramModel, Schedule,
    };
    let plant = load_plant(args.plant.as_deref())?;
    let sys = &plant.system;
    let (cfg, file) = match &args.law {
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
    if sys.d().iter().any(|v| *v != 0.0) {
        return Err("the plant has D != 0: the w-plane law analysis needs y = C x".to_string());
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
    for (name, period) in parse_pairs("--schedule", &args.schedule)? {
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
    let cl = ClosedLoopProgram::new(sys, &core).map_err(|e| e.to_string())?;
    // Open loop over the program period: one input group per hold.
    let mut by_hold: Vec<(usize, Vec<usize>)> = Vec::new();
    for (i, &h) in hold.iter().enumerate() {
        match by_hold.iter_mut().find(|(k, _)| *k == h) {
            Some((_, v)) => v.push(i),
            None => by_hold.push((h, vec![i])),
        }
    }
    by_hold.sort();
    let schedule = Schedule::new(
        base,
        by_hold
            .iter()
            .map(|(k, v)| InputGroup {
                inputs: v.clone(),
                multiple: *k,
            })
            .collect(),
        m,
    )
    .map_err(|e| e.to_string())?;
    let program = ProgramModel::new(sys, &schedule).map_err(|e| e.to_string())?;
    let open = program.at_program_instants().map_err(|e| e.to_string())?;
    let hp = schedule.program_period();
    let w_open = to_w(&open).map_err(|e| e.to_string())?;
    let wp_open = to_w_prime(&open).map_err(|e| e.to_string())?;
    let mut t = format!(
        "# Multirate w-plane analysis: {} with {}\n\nBase period {base} s, program period {hp} s; input holds: {}; feedback u = v - H x per group ({}).\n",
        plant.config.name,
        cfg.name,
        inputs
            .iter()
            .zip(&hold)
            .map(|(n, k)| format!("{n} every {} s", *k as f64 * base))
            .collect::<Vec<_>>()
            .join(", "),
        law.groups
            .iter()
            .map(|g| format!("{} every {} s", g.name, g.multiple as f64 * base))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let open_w = eigenvalues(&w_open.a, "A_w").map_err(|e| e.to_string())?;
    let open_wp = eigenvalues(&wp_open.a, "A_w'").map_err(|e| e.to_string())?;
    let _ = writeln!(
        t,
        "\n## Open loop over the program period\n\n| w pole | w' pole |\n|---|---|"
    );
    for (a, b) in upper(&open_w).iter().zip(upper(&open_wp)) {
        let _ = writeln!(t, "| {} | {} |", fmt_c(*a), fmt_c(b));
    }
    let z_cl = eigenvalues(&cl.phi_cl, "closed-loop Phi").map_err(|e| e.to_string())?;
    let s_cl = continuous_poles(&z_cl, cl.period).map_err(|e| e.to_string())?;
    let _ = writeln!(
        t,
        "\n## Closed loop, exact (the loop closed inside the program period)\n\n| z pole | w pole | w' pole | s equivalent | zeta | samples per cycle | decrement per cycle | natural frequency (rad/sample) | resonance magnification | band {}..{} |\n|---|---|---|---|---:|---:|---:|---:|---:|---|",
        args.band.0, args.band.1
    );
    let mut pairs: Vec<(Complex<f64>, Complex<f64>)> = z_cl
        .iter()
        .zip(&s_cl)
        .filter(|(z, _)| z.im >= 0.0)
        .map(|(z, s)| (*z, *s))
        .collect();
    pairs.sort_by(|a, b| b.1.norm().total_cmp(&a.1.norm()));
    let mut flagged = Vec::new();
    for (z, s) in &pairs {
        let w = z_to_w(*z);
        let (zeta, _) = damping_and_frequency(*s);
        let pp = PoleParameters::of(*z).ok();
        let f = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
        let osc = z.im > 1e-12;
        let in_band = !osc || (args.band.0..=args.band.1).contains(&zeta);
        if !in_band {
            flagged.push(fmt_c(*s));
        }
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {zeta:.3} | {} | {} | {} | {} | {} |",
            fmt_c(*z),
            fmt_c(w),
            fmt_c(w * (2.0 / cl.period)),
            fmt_c(*s),
            f(pp.as_ref()
                .filter(|_| osc)
                .and_then(|p| p.samples_per_cycle)),
            f(pp.as_ref()
                .filter(|_| osc)
                .and_then(|p| p.decrement_per_cycle)),
            f(pp.as_ref().filter(|_| osc).map(|p| p.natural_frequency)),
            f(pp.as_ref()
                .filter(|_| osc)
                .and_then(|p| p.resonance_magnification)),
            if !osc {
                "real"
            } else if in_band {
                "ok"
            } else {
                "OUTSIDE"
            }
        );
    }
    // The study's approximation exists in closed form for a unirate law:
    // A_w - B_w H beside the exact A_w - B_w (I + H D_w)^-1 H C_w.
    if law
        .groups
        .iter()
        .all(|g| g.multiple == law.groups[0].multiple)
        && hold.iter().all(|&k| k as u64 == law.groups[0].multiple)
    {
        let h = law.groups[0].multiple as f64 * base;
        let w = to_w(&zoh(sys, h).map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
        let gain = core
            .groups()
            .iter()
            .fold(DMatrix::zeros(m, n), |acc, g| acc + &g.gain);
        let closed = w.close_loop(&gain).map_err(|e| e.to_string())?;
        let exact = eigenvalues(&closed.exact.a, "A_cl").map_err(|e| e.to_string())?;
        let approx = eigenvalues(&closed.approx_a, "A_w - B_w H").map_err(|e| e.to_string())?;
        let _ = writeln!(
            t,
            "\n## w-plane closed loop at h = {h} s: exact (with D_w) and the study's A_w - B_w H\n\n| exact w pole | zeta | study's w pole | zeta |\n|---|---:|---|---:|"
        );
        for (a, b) in upper(&exact).iter().zip(upper(&approx)) {
            let za = damping_and_frequency(
                continuous_poles(&[sampled_data::wplane::w_to_z(*a)], h)
                    .map_err(|e| e.to_string())?[0],
            )
            .0;
            let zb = damping_and_frequency(
                continuous_poles(&[sampled_data::wplane::w_to_z(b)], h)
                    .map_err(|e| e.to_string())?[0],
            )
            .0;
            let _ = writeln!(t, "| {} | {za:.3} | {} | {zb:.3} |", fmt_c(*a), fmt_c(b));
        }
    } else {
        t.push_str("\n(The study's w-plane approximation A_w - B_w H is defined for unirate laws; this law is multirate, so only the exact closed loop is given.)\n");
    }
    if flagged.is_empty() {
        let _ = writeln!(
            t,
            "\nEvery oscillatory closed-loop mode is inside the damping band {}..{}.",
            args.band.0, args.band.1
        );
    } else {
        let _ = writeln!(
            t,
            "\nOutside the damping band {}..{}: {}.",
            args.band.0,
            args.band.1,
            flagged.join(", ")
        );
    }
    Ok(Report {
        text: t,
        plots: Vec::new(),
    })
}

/// Parses `a:b:step` or a comma list into values.
pub fn parse_range(what: &str, text: &str) -> Result<Vec<f64>, String> {
    let num = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("{what} {text}: '{}' is not a number", v.trim()))
    };
    if let [a, b, s] = text.split(':').collect::<Vec<_>>()[..] {
        let (a, b, s) = (num(a)?, num(b)?, num(s)?);
        if !(s > 0.0 && b >= a) {
            return Err(format!(
                "{what} {text}: expected start:stop:step with stop >= start and step > 0"
            ));
        }
        let n = ((b - a) / s + 1e-9).floor() as usize;
        if n > 1_000_000 {
            return Err(format!("{what} {text}: more than a million values"));
        }
        return Ok((0..=n).map(|k| a + k as f64 * s).collect());
    }
    text.split(',').map(num).collect()
}

/// Parses a list of complex numbers: `-3+2j, -3-2j, -0.5`.
pub fn parse_complex_list(what: &str, text: &str) -> Result<Vec<Complex<f64>>, String> {
    text.split(',')
        .map(|item| {
            let t = item.trim().replace(' ', "");
            let bad = || format!("{what} {text}: '{t}' is not a number like -3, -3+2j or -3-2j");
            if let Some(body) = t.strip_suffix('j').or_else(|| t.strip_suffix('i')) {
                // Split at the sign that starts the imaginary part.
                let cut = body
                    .char_indices()
                    .skip(1)
                    .filter(|(k, c)| (*c == '+' || *c == '-') && !body[..*k].ends_with('e'))
                    .map(|(k, _)| k)
                    .last();
                let (re, im) = match cut {
                    Some(k) => (&body[..k], &body[k..]),
                    None => ("0", body),
                };
                let im = match im {
                    "+" | "" => "1",
                    "-" => "-1",
                    x => x,
                };
                Ok(Complex::new(
                    re.parse().map_err(|_| bad())?,
                    im.parse().map_err(|_| bad())?,
                ))
            } else {
                Ok(Complex::new(t.parse().map_err(|_| bad())?, 0.0))
            }
        })
        .collect()
}

/// The s-plane target `s` as a w'-plane pole at period `h`: `z = exp(s h)`
/// and `w = (z - 1) / (z + 1) = tanh(s h / 2)`, so `w' = (2/h) tanh(s h/2)`.
fn s_to_w_prime(s: Complex<f64>, h: f64) -> Complex<f64> {
    (s * (h / 2.0)).tanh() * (2.0 / h)
}

fn state_feedback_plant(plant: &Plant, what: &str) -> Result<(), String> {
    let sys = &plant.system;
    let identity = sys.c().is_square() && sys.c().is_identity(0.0);
    if !identity || sys.d().iter().any(|v| *v != 0.0) {
        return Err(format!(
            "{what} designs state feedback: the plant must measure its states (C = I, D = 0)"
        ));
    }
    Ok(())
}

fn law_config(
    plant: &Plant,
    name: &str,
    h: f64,
    commands: Vec<String>,
    gain: &DMatrix<f64>,
    mixing: &DMatrix<f64>,
) -> fmu_controller::config::ControllerConfig {
    use fmu_controller::config::{ControllerConfig, GroupConfig, Output};
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> {
        (0..m.nrows())
            .map(|i| m.row(i).iter().copied().collect())
            .collect()
    };
    ControllerConfig {
        name: name.to_string(),
        description: Some(format!(
            "state feedback designed by dfc design at h = {h} s"
        )),
        base_period: h,
        measurements: plant.config.states.clone(),
        commands: commands
            .iter()
            .map(|c| fmi2::config::Signal {
                name: c.clone(),
                unit: None,
                display_unit: None,
                base_unit: None,
                description: Some("command".to_string()),
            })
            .collect(),
        outputs: plant
            .config
            .inputs
            .iter()
            .map(|i| Output {
                name: i.name.clone(),
                unit: i.unit.clone(),
                display_unit: i.display_unit.clone(),
                base_unit: i.base_unit.clone(),
                description: i.description.clone(),
                min: None,
                max: None,
            })
            .collect(),
        groups: vec![GroupConfig {
            name: "designed".to_string(),
            multiple: Some(1),
            period: None,
            inputs: plant.config.states.iter().map(|s| s.name.clone()).collect(),
            h: rows(gain),
            g: rows(mixing),
            delay: 0,
        }],
        ..ControllerConfig::default()
    }
}

fn s_equivalents(phi_cl: &DMatrix<f64>, h: f64) -> Result<Vec<Complex<f64>>, String> {
    let z = eigenvalues(phi_cl, "closed-loop Phi").map_err(|e| e.to_string())?;
    let mut s = continuous_poles(&z, h).map_err(|e| e.to_string())?;
    s.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    Ok(s)
}

/// Arguments of `dfc design place`.
#[derive(Debug, Clone)]
pub struct PlaceArgs {
    /// Plant config (default: the F-4E).
    pub plant: Option<PathBuf>,
    /// Sampling period, s.
    pub period: f64,
    /// Closed-loop targets as s-plane poles.
    pub poles: String,
    /// Use the exact z-plane placement for the law instead of the w' one.
    pub exact: bool,
    /// Where to write the controller config (TOML).
    pub law: Option<PathBuf>,
}

/// `dfc design place`: robust state-feedback placement in the w' plane.
pub fn place(args: &PlaceArgs) -> Result<Report, String> {
    use sampled_data::design::place_poles;
    let plant = load_plant(args.plant.as_deref())?;
    state_feedback_plant(&plant, "place")?;
    let h = positive("--period", args.period)?;
    let targets = parse_complex_list("--poles", &args.poles)?;
    let sys = &plant.system;
    let d = zoh(sys, h).map_err(|e| e.to_string())?;
    let wp = to_w_prime(&d).map_err(|e| e.to_string())?;
    let w_targets: Vec<Complex<f64>> = targets.iter().map(|&s| s_to_w_prime(s, h)).collect();
    let z_targets: Vec<Complex<f64>> = targets.iter().map(|&s| (s * h).exp()).collect();
    let h_w = place_poles(&wp.a, &wp.b, &w_targets).map_err(|e| e.to_string())?;
    let h_z = place_poles(d.phi(), d.psi(), &z_targets).map_err(|e| e.to_string())?;
    let s_w = s_equivalents(&(d.phi() - d.psi() * &h_w), h)?;
    let s_z = s_equivalents(&(d.phi() - d.psi() * &h_z), h)?;
    let mut sorted = targets.clone();
    sorted.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    let mut t = format!(
        "# Pole placement: {} at h = {h} s (u = v - H x)\n\nThe targets are s-plane poles, mapped to w' = (2/h) tanh(s h / 2). The w'-plane design places the poles of A_w' - B_w' H (the study's method, which ignores D_w'); the exact design places those of Phi - Psi H at z = exp(s h). Both are checked on the sampled loop Phi - Psi H:\n\n| target s | w' target | w' design, achieved s | exact design, achieved s |\n|---|---|---|---|\n",
        plant.config.name
    );
    for k in 0..sorted.len() {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} |",
            fmt_c(sorted[k]),
            fmt_c(s_to_w_prime(sorted[k], h)),
            fmt_c(s_w[k]),
            fmt_c(s_z[k])
        );
    }
    let chosen = if args.exact { &h_z } else { &h_w };
    let _ = writeln!(
        t,
        "\nH ({} design; rows {}, columns {}):\n\n```\n{}```",
        if args.exact { "exact" } else { "w'" },
        names(&plant.config.inputs).join(", "),
        names(&plant.config.states).join(", "),
        matrix_text(chosen)
    );
    let commands = plant
        .config
        .inputs
        .iter()
        .map(|i| format!("{}_cmd", i.name))
        .collect();
    let m = sys.inputs();
    let cfg = law_config(
        &plant,
        "PlacedLaw",
        h,
        commands,
        chosen,
        &DMatrix::identity(m, m),
    );
    finish_law(t, &cfg, args.law.as_deref())
}

fn matrix_text(m: &DMatrix<f64>) -> String {
    let mut s = String::new();
    for i in 0..m.nrows() {
        let row: Vec<String> = m.row(i).iter().map(|v| format!("{v:>14.6e}")).collect();
        let _ = writeln!(s, "{}", row.join(" "));
    }
    s
}

fn finish_law(
    mut t: String,
    cfg: &fmu_controller::config::ControllerConfig,
    path: Option<&Path>,
) -> Result<Report, String> {
    // The law must be one the controller FMU takes as it is.
    cfg.validate("<designed law>").map_err(|e| e.to_string())?;
    let toml = cfg.to_toml();
    match path {
        Some(p) => {
            std::fs::write(p, &toml).map_err(|e| format!("{}: {e}", p.display()))?;
            let _ = writeln!(
                t,
                "\nThe law, in the controller config format, is in {} (package it with `cargo xtask fmu --controller {}`).",
                p.display(),
                p.display()
            );
        }
        None => {
            let _ = writeln!(
                t,
                "\nThe law, in the controller config format:\n\n```toml\n{toml}```"
            );
        }
    }
    Ok(Report {
        text: t,
        plots: Vec::new(),
    })
}

/// Arguments of `dfc design decouple`.
#[derive(Debug, Clone)]
pub struct DecoupleArgs {
    /// Plant config (default: the F-4E).
    pub plant: Option<PathBuf>,
    /// Sampling period, s.
    pub period: f64,
    /// The outputs to decouple (as many as inputs).
    pub outputs: Vec<String>,
    /// `output=p1,p2` s-plane poles per output (its relative degree many).
    pub poles: Vec<String>,
    /// Where to write the controller config (TOML).
    pub law: Option<PathBuf>,
}

/// `dfc design decouple`: Falb-Wolovich decoupling in the w' plane.
pub fn decouple(args: &DecoupleArgs) -> Result<Report, String> {
    let plant = load_plant(args.plant.as_deref())?;
    state_feedback_plant(&plant, "decouple")?;
    let h = positive("--period", args.period)?;
    let sys = &plant.system;
    let states = names(&plant.config.states);
    let m = sys.inputs();
    if args.outputs.len() != m {
        return Err(format!(
            "--outputs: give {m} outputs (one per input), got {}",
            args.outputs.len()
        ));
    }
    let idx: Vec<usize> = args
        .outputs
        .iter()
        .map(|o| index_of("output", &names(&plant.config.outputs), o))
        .collect::<Result<_, _>>()?;
    let mut poles = vec![Vec::new(); m];
    for p in &args.poles {
        let (name, list) = p
            .split_once('=')
            .ok_or_else(|| format!("--poles {p}: expected output=p1,p2,..."))?;
        let k = args
            .outputs
            .iter()
            .position(|o| o == name.trim())
            .ok_or_else(|| format!("--poles {p}: '{}' is not one of --outputs", name.trim()))?;
        let s = parse_complex_list("--poles", list)?;
        if let Some(c) = s.iter().find(|c| c.im != 0.0) {
            return Err(format!(
                "--poles {p}: {} is complex; each channel takes real poles",
                fmt_c(*c)
            ));
        }
        poles[k] = s.iter().map(|c| s_to_w_prime(*c, h).re).collect();
    }
    let d = zoh(sys, h).map_err(|e| e.to_string())?;
    let wp = to_w_prime(&d).map_err(|e| e.to_string())?;
    let c_sel = DMatrix::from_fn(m, sys.states(), |i, j| wp.c[(idx[i], j)]);
    // The study's w'-plane design: D_w' is left out (as in A_w - B_w H).
    let dec = sampled_data::design::decouple(&wp.a, &wp.b, &c_sel, &DMatrix::zeros(m, m), &poles)
        .map_err(|e| {
        // Name the outputs: the core counts them.
        let mut text = format!("{e} (in the w' model at h = {h} s)");
        for (k, o) in args.outputs.iter().enumerate() {
            text = text.replace(&format!("output {k} "), &format!("output '{o}' "));
        }
        text
    })?;
    let mut t = format!(
        "# Falb-Wolovich decoupling: {} at h = {h} s, outputs {}\n\nDesigned on the w' model (A_w', B_w', C_w'; D_w' left out, as the study's A_w - B_w H does), u = v_g - F x, v_g = G v. Relative degrees: {}.\n",
        plant.config.name,
        args.outputs.join(", "),
        args.outputs
            .iter()
            .zip(&dec.degrees)
            .map(|(o, k)| format!("{o} {k}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    // The sampled loop: coupling |T_ij| / |T_ii| at a few frequencies.
    let phi_cl = d.phi() - d.psi() * &dec.f;
    let psi_cl = d.psi() * &dec.g;
    let _ = writeln!(
        t,
        "\n| omega (rad/s) | worst off-diagonal / diagonal, sampled loop |\n|---:|---:|"
    );
    for omega in [0.0, 0.5, 2.0, 5.0] {
        let z = Complex::new(0.0, omega * h).exp();
        let mut m_inv = phi_cl.map(|v| Complex::new(-v, 0.0));
        for i in 0..sys.states() {
            m_inv[(i, i)] += z;
        }
        let Some(inv) = m_inv.try_inverse() else {
            let _ = writeln!(t, "| {omega} | (a closed-loop pole on the unit circle) |");
            continue;
        };
        let tf = c_sel.map(|v| Complex::new(v, 0.0)) * inv * psi_cl.map(|v| Complex::new(v, 0.0));
        let mut worst: f64 = 0.0;
        for i in 0..m {
            for j in 0..m {
                if i != j {
                    worst = worst.max(tf[(i, j)].norm() / tf[(i, i)].norm().max(1e-300));
                }
            }
        }
        let _ = writeln!(t, "| {omega} | {worst:.3e} |");
    }
    let s_cl = s_equivalents(&phi_cl, h)?;
    let unstable: Vec<String> = s_cl
        .iter()
        .filter(|s| s.re >= 0.0)
        .map(|s| fmt_c(*s))
        .collect();
    let _ = writeln!(
        t,
        "\nClosed-loop poles (s equivalents of the sampled loop): {}{}",
        s_cl.iter()
            .map(|s| fmt_c(*s))
            .collect::<Vec<_>>()
            .join(", "),
        if unstable.is_empty() {
            String::new()
        } else {
            format!(
                "\n\nWARNING: unstable: {} (the decoupling law cancels plant zeros; with zeros in the right half plane the remaining dynamics diverge)",
                unstable.join(", ")
            )
        }
    );
    let _ = writeln!(
        t,
        "\nF (rows {}, columns {}):\n\n```\n{}```\nG (rows inputs, columns commands {}):\n\n```\n{}```",
        names(&plant.config.inputs).join(", "),
        states.join(", "),
        matrix_text(&dec.f),
        args.outputs.iter().map(|o| format!("{o}_cmd")).collect::<Vec<_>>().join(", "),
        matrix_text(&dec.g)
    );
    let commands = args.outputs.iter().map(|o| format!("{o}_cmd")).collect();
    let cfg = law_config(&plant, "DecouplingLaw", h, commands, &dec.f, &dec.g);
    finish_law(t, &cfg, args.law.as_deref())
}
