//! `dfc design margins`: the stability margins of a law at each plant
//! input it feeds back to, one loop broken at a time, against the
//! flight-control requirements (MIL-F-9490D: 6 dB of gain margin both ways
//! and 45 deg of phase margin at each actuator loop break), with Bode and
//! Nichols charts of each broken loop.
//!
//! A multirate law is broken through its program-period (lifted) loop and
//! its margins are those of the characteristic loci (see
//! `sampled_data::margins`); for a unirate law they are the ordinary
//! margins of the sampled loop.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use sampled_data::margins::{bode, BrokenLoop, Margins};
use sampled_data::Complex;

use super::{index_of, load_law, load_plant, names, LoadedLaw, Report};
use crate::plot::{write_svg, Panel, Series};

/// Arguments of `dfc design margins`.
#[derive(Debug, Clone)]
pub struct MarginsArgs {
    /// Plant config (default: the F-4E).
    pub plant: Option<PathBuf>,
    /// Controller config (default: the case-study law).
    pub law: Option<PathBuf>,
    /// Hold of plant inputs, `input=period` (default: the fastest group
    /// writing each).
    pub schedule: Vec<String>,
    /// Break only these plant inputs (default: every input the law feeds
    /// back to).
    pub inputs: Vec<String>,
    /// Required gain margin, dB, both ways.
    pub gm: f64,
    /// Required phase margin, deg.
    pub pm: f64,
    /// Frequency points of the charts.
    pub points: usize,
    /// Folder for the SVGs.
    pub out: PathBuf,
}

/// One break's verdict against the requirements.
fn verdict(m: &Margins, gm: f64, pm: f64) -> String {
    let mut fails = Vec::new();
    if let Some((db, _)) = m.upper_gain {
        if db < gm {
            fails.push(format!("GM high {db:.2} < {gm} dB"));
        }
    }
    if let Some((db, _)) = m.lower_gain {
        if db > -gm {
            fails.push(format!("GM low {db:.2} > -{gm} dB"));
        }
    }
    if let Some((p, _)) = m.phase {
        if p < pm {
            fails.push(format!("PM {p:.2} < {pm} deg"));
        }
    }
    if fails.is_empty() {
        "pass".to_string()
    } else {
        format!("FAIL: {}", fails.join(", "))
    }
}

fn gain_cell(g: Option<(f64, f64)>, none: &str) -> String {
    g.map_or(none.to_string(), |(db, w)| format!("{db:+.2} dB at {w:.2}"))
}

/// A delay margin in ms, or in s from a second up (a slow loop's margin
/// is seconds).
fn delay_cell(tau: f64) -> String {
    if tau < 1.0 {
        format!("{:.2} ms", tau * 1e3)
    } else {
        format!("{tau:.3} s")
    }
}

/// The margins table of `breaks`, each `(name, margins)`, in markdown,
/// judged against `gm` dB and `pm` deg.
pub fn margins_table(breaks: &[(String, Margins)], gm: f64, pm: f64) -> String {
    let mut t = format!(
        "| break | GM low (rad/s) | GM high (rad/s) | PM (rad/s) | disk margin alpha: gains, phase (rad/s) | delay margin | {gm} dB / {pm} deg |\n|---|---|---|---|---|---|---|\n"
    );
    for (name, m) in breaks {
        let d = &m.disk;
        let disk = if d.gains.1.is_finite() {
            format!(
                "{:.4}: {:+.2}..{:+.2} dB, +-{:.2} deg at {:.2}",
                d.alpha,
                20.0 * d.gains.0.log10(),
                20.0 * d.gains.1.log10(),
                d.phase_deg,
                d.frequency
            )
        } else {
            format!(
                "{:.4}: any gain, +-{:.2} deg at {:.2}",
                d.alpha, d.phase_deg, d.frequency
            )
        };
        let _ = writeln!(
            t,
            "| {name} | {} | {} | {} | {disk} | {} | {} |",
            gain_cell(m.lower_gain, "none (stable down to 0)"),
            gain_cell(m.upper_gain, "none"),
            m.phase.map_or("no crossover".to_string(), |(p, w)| format!(
                "{p:.2} deg at {w:.2}"
            )),
            m.delay.map_or("none found".to_string(), delay_cell),
            verdict(m, gm, pm)
        );
    }
    t
}

/// `dfc design margins`.
pub fn margins(args: &MarginsArgs) -> Result<Report, String> {
    if !(args.gm.is_finite() && args.gm >= 0.0) {
        return Err(format!(
            "--gm {}: give a gain margin of at least 0 dB",
            args.gm
        ));
    }
    if !(args.pm.is_finite() && (0.0..=180.0).contains(&args.pm)) {
        return Err(format!(
            "--pm {}: give a phase margin from 0 to 180 deg",
            args.pm
        ));
    }
    if args.points < 2 {
        return Err(format!(
            "--points {}: the frequency grid needs at least 2 points",
            args.points
        ));
    }
    let plant = load_plant(args.plant.as_deref())?;
    let loaded = load_law(&plant, args.law.as_deref(), &args.schedule)?;
    let inputs = names(&plant.config.inputs);
    let holds = loaded.holds_text(&inputs);
    let LoadedLaw { cfg, core, .. } = loaded;
    let chosen: Vec<usize> = if args.inputs.is_empty() {
        (0..inputs.len()).filter(|&i| core.feeds_back(i)).collect()
    } else {
        args.inputs
            .iter()
            .map(|name| {
                let i = index_of("input", &inputs, name)?;
                if core.feeds_back(i) {
                    Ok(i)
                } else {
                    Err(format!(
                        "--input {name}: the law '{}' does not feed back to this input (its rows of H are zero), so there is no loop to break",
                        cfg.name
                    ))
                }
            })
            .collect::<Result<_, String>>()?
    };
    if chosen.is_empty() {
        return Err(format!(
            "the law '{}' feeds back to no plant input: there is no loop to break",
            cfg.name
        ));
    }
    let base = cfg.base_period;
    let mut breaks = Vec::new();
    let mut loops = Vec::new();
    for &i in &chosen {
        let l = BrokenLoop::multirate(&plant.system, &core, i).map_err(|e| {
            let text = e.to_string();
            match text.strip_prefix("loop break: the closed loop is unstable before the break") {
                Some(rest) => format!(
                    "the law '{}' does not stabilise the plant '{}'{rest}",
                    cfg.name, plant.config.name
                ),
                None => format!("breaking at '{}': {text}", inputs[i]),
            }
        })?;
        let m = l
            .margins()
            .map_err(|e| format!("breaking at '{}': {e}", inputs[i]))?;
        breaks.push((inputs[i].clone(), m));
        loops.push(l);
    }
    let period = loops[0].period();
    let frames = loops[0].frames();
    let mut t = format!(
        "# Stability margins: {} with {}\n\nOne loop broken at a time at each plant input the law feeds back to (u = v - H x), the other loops closed; base period {base} s, program period {period} s; input holds: {}. Requirements: gain margin {} dB both ways, phase margin {} deg (MIL-F-9490D).\n\n",
        plant.config.name,
        cfg.name,
        holds,
        args.gm,
        args.pm
    );
    if frames > 1 {
        let _ = writeln!(
            t,
            "The law is multirate: each break is the program-period (lifted) loop, {frames} frames per period, and its margins are those of its characteristic loci, one per value the input takes in a period ({frames} divided by the input's hold), taken together (a gain, phase or disk factor common to every frame); frequencies are folded into 0..pi/T = {:.2} rad/s, so a crossing at the base rate's Nyquist frequency shows at 0 or pi/T.\n",
            PI / period
        );
    }
    t.push_str(&margins_table(&breaks, args.gm, args.pm));
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let mut plots = Vec::new();
    for (l, (name, m)) in loops.iter().zip(&breaks) {
        plots.extend(charts(l, name, m, args.points, &args.out)?);
    }
    let _ = writeln!(
        t,
        "\nBode (z, w' and the continuous loop) and Nichols charts: {}.",
        plots
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(Report { text: t, plots })
}

/// Magnitude (dB) and phase (deg) branches of the loci on a grid, the
/// loci sorted by magnitude at each frequency (a unirate loop has one).
fn branches(response: &[Vec<Complex<f64>>]) -> Vec<Vec<(f64, f64)>> {
    let r = response.first().map_or(0, Vec::len);
    (0..r)
        .map(|k| {
            let values: Vec<Complex<f64>> = response
                .iter()
                .map(|loci| {
                    let mut sorted = loci.clone();
                    sorted.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
                    sorted[k]
                })
                .collect();
            bode(&values)
        })
        .collect()
}

/// Writes the Bode and Nichols charts of one break.
fn charts(
    l: &BrokenLoop,
    name: &str,
    m: &Margins,
    points: usize,
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let period = l.period();
    let nyquist = PI / period;
    // Log-spaced from two decades below the crossover (or 0.01 rad/s) to
    // just below the (lifted) Nyquist frequency, then Nyquist itself.
    let low = m
        .phase
        .map_or(0.01, |(_, w)| (w / 100.0).max(1e-4))
        .min(nyquist / 1000.0);
    let omegas: Vec<f64> = (0..points)
        .map(|k| {
            let f = k as f64 / (points - 1) as f64;
            (low * (nyquist / low).powf(f)).min(nyquist)
        })
        .collect();
    let z = l.response(&omegas).map_err(|e| e.to_string())?;
    let s = l.continuous_response(&omegas).map_err(|e| e.to_string())?;
    let s = bode(&s);
    // w': the same values at nu = (2/T) tan(w T / 2), the warped axis.
    let nus: Vec<f64> = omegas
        .iter()
        .map(|w| (2.0 / period) * (w * period / 2.0).tan())
        .collect();
    let z_branches = branches(&z);
    let log = |w: f64| w.max(1e-300).log10();
    let series = |pick: &dyn Fn(&(f64, f64)) -> f64, axis: &[f64], label: &str| -> Vec<Series> {
        z_branches
            .iter()
            .enumerate()
            .map(|(k, b)| Series {
                label: if k == 0 {
                    label.to_string()
                } else {
                    String::new()
                },
                points: axis
                    .iter()
                    .zip(b)
                    .filter(|(w, _)| w.is_finite())
                    .map(|(w, p)| (log(*w), pick(p)))
                    .collect(),
            })
            .collect()
    };
    let magnitude = |p: &(f64, f64)| p.0;
    let phase = |p: &(f64, f64)| p.1;
    // The w' axis runs to infinity at Nyquist: keep it to a decade above.
    let finite_nus: Vec<f64> = nus
        .iter()
        .map(|&n| {
            if n.is_finite() && n <= 10.0 * nyquist {
                n
            } else {
                f64::NAN
            }
        })
        .collect();
    let mut mag = series(&magnitude, &omegas, "z = e^{jwT} (against w)");
    mag.extend(series(&magnitude, &finite_nus, "w' = j nu (against nu)"));
    mag.push(Series {
        label: "continuous loop, s = jw".to_string(),
        points: omegas.iter().zip(&s).map(|(w, p)| (log(*w), p.0)).collect(),
    });
    let mut ph = series(&phase, &omegas, "z = e^{jwT} (against w)");
    ph.extend(series(&phase, &finite_nus, "w' = j nu (against nu)"));
    ph.push(Series {
        label: "continuous loop, s = jw".to_string(),
        points: omegas.iter().zip(&s).map(|(w, p)| (log(*w), p.1)).collect(),
    });
    let stem = name.replace(|c: char| !c.is_ascii_alphanumeric(), "_");
    let bode_path = out.join(format!("margins-{stem}-bode.svg"));
    write_svg(
        &bode_path,
        &format!("Loop broken at {name}: Bode"),
        "log10 frequency (rad/s)",
        &[
            Panel {
                title: "magnitude (dB)".to_string(),
                series: mag,
            },
            Panel {
                title: "phase (deg)".to_string(),
                series: ph,
            },
        ],
    )?;
    let mut nichols: Vec<Series> = z_branches
        .iter()
        .enumerate()
        .map(|(k, b)| Series {
            label: if k == 0 {
                "sampled loop".to_string()
            } else {
                String::new()
            },
            points: b.iter().map(|(db, p)| (*p, *db)).collect(),
        })
        .collect();
    nichols.push(Series {
        label: "continuous loop".to_string(),
        points: s.iter().map(|(db, p)| (*p, *db)).collect(),
    });
    // The critical point -1 at -180 deg, 0 dB.
    nichols.push(Series {
        label: "-1 (0 dB, -180 deg)".to_string(),
        points: vec![(-185.0, 0.0), (-175.0, 0.0)],
    });
    let nichols_path = out.join(format!("margins-{stem}-nichols.svg"));
    write_svg(
        &nichols_path,
        &format!("Loop broken at {name}: Nichols"),
        "phase (deg)",
        &[Panel {
            title: "magnitude (dB)".to_string(),
            series: nichols,
        }],
    )?;
    Ok(vec![bode_path, nichols_path])
}
