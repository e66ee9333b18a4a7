//! `dfc design place` and `decouple`: state-feedback laws by robust pole
//! placement and by Falb-Wolovich decoupling, written as controller
//! configs the FMU runs.

use std::fmt::Write as _;
use std::path::Path;
use std::path::PathBuf;

use fmu_plant::config::Plant;
use sampled_data::c2d::continuous_poles;
use sampled_data::c2d::eigenvalues;
use sampled_data::c2d::zoh;
use sampled_data::design::Plane;
use sampled_data::wplane::to_w_prime;
use sampled_data::Complex;
use sampled_data::DMatrix;

use super::{
    fmt_c, index_of, load_plant, names, parse_complex_list, positive, s_to_w_prime,
    state_feedback_plant, Report,
};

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
    /// Decouple the sampled plant exactly in the z plane.
    pub exact: bool,
    /// Write the law even when it cancels zeros outside the stable region.
    pub insist: bool,
    /// Where to write the controller config (TOML).
    pub law: Option<PathBuf>,
}

/// A cancelled zero in the design's plane, as z, and as s where it has one.
type Zero = (Complex<f64>, Complex<f64>, Option<Complex<f64>>);

/// One decoupling design and what it cancels.
struct Design {
    dec: sampled_data::design::Decoupling,
    zeros: Vec<Zero>,
    /// Closed-loop poles of the sampled loop (z).
    z_cl: Vec<Complex<f64>>,
}

impl Design {
    fn unstable_zeros(&self, plane: Plane) -> Vec<Complex<f64>> {
        self.zeros
            .iter()
            .filter(|(p, _, _)| !plane.is_stable(*p))
            .map(|(p, _, _)| *p)
            .collect()
    }
    fn stable_loop(&self) -> bool {
        self.z_cl.iter().all(|z| z.norm() < 1.0)
    }
    fn unstable_poles(&self) -> Vec<Complex<f64>> {
        self.z_cl
            .iter()
            .filter(|z| z.norm() >= 1.0)
            .copied()
            .collect()
    }
}

fn list(v: &[Complex<f64>]) -> String {
    v.iter().map(|z| fmt_c(*z)).collect::<Vec<_>>().join(", ")
}

/// Sampled poles as s equivalents, or as z where none exists (on the
/// negative real axis: a mode at the Nyquist frequency).
fn s_list(z: &[Complex<f64>], h: f64) -> String {
    let mut v: Vec<String> = Vec::new();
    for p in z {
        match continuous_poles(&[*p], h) {
            Ok(s) if p.im >= 0.0 => v.push(fmt_c(s[0])),
            Ok(_) => {}
            Err(_) => v.push(format!(
                "z = {} (no s equivalent: at the Nyquist frequency)",
                fmt_c(*p)
            )),
        }
    }
    v.join(", ")
}

/// `dfc design decouple`: Falb-Wolovich decoupling in the w' plane (the
/// study's design) or exactly in the z plane, refusing a law that cancels
/// transmission zeros outside the stable region unless told to insist.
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
    let mut poles_s = vec![Vec::new(); m];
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
        poles_s[k] = s.iter().map(|c| c.re).collect();
    }
    let d = zoh(sys, h).map_err(|e| e.to_string())?;
    let wp = to_w_prime(&d).map_err(|e| e.to_string())?;
    let name_outputs = |e: sampled_data::Error, plane: &str| {
        // Name the outputs: the core counts them.
        let mut text = format!("{e} (in the {plane} at h = {h} s)");
        for (k, o) in args.outputs.iter().enumerate() {
            text = text.replace(&format!("output {k} "), &format!("output '{o}' "));
        }
        text
    };
    let sampled = |f: &DMatrix<f64>| {
        eigenvalues(&(d.phi() - d.psi() * f), "the sampled loop").map_err(|e| e.to_string())
    };
    // One design in either plane: the study's on the w' model (D_w' left
    // out, as in A_w - B_w H), or the exact one on the sampled plant with
    // the poles at z = exp(s h).
    let design = |plane: Plane| -> Result<Design, String> {
        let (a, b, c, what) = match plane {
            Plane::Continuous => (&wp.a, &wp.b, &wp.c, "w' model"),
            Plane::Discrete => (d.phi(), d.psi(), d.c(), "sampled plant"),
        };
        let pole = |s: f64| match plane {
            Plane::Continuous => s_to_w_prime(Complex::new(s, 0.0), h).re,
            Plane::Discrete => (s * h).exp(),
        };
        let as_z = |p: Complex<f64>| match plane {
            Plane::Continuous => sampled_data::wplane::w_to_z(p * (h / 2.0)),
            Plane::Discrete => p,
        };
        let poles: Vec<Vec<f64>> = poles_s
            .iter()
            .map(|ps| ps.iter().map(|s| pole(*s)).collect())
            .collect();
        let c_sel = DMatrix::from_fn(m, sys.states(), |i, j| c[(idx[i], j)]);
        let dec =
            sampled_data::design::decouple_in(plane, a, b, &c_sel, &DMatrix::zeros(m, m), &poles)
                .map_err(|e| name_outputs(e, what))?;
        let zeros = sampled_data::design::cancelled_zeros(a, b, &dec, &poles)
            .map_err(|e| e.to_string())?
            .into_iter()
            .map(|p| {
                let z = as_z(p);
                (p, z, continuous_poles(&[z], h).ok().map(|s| s[0]))
            })
            .collect();
        Ok(Design {
            z_cl: sampled(&dec.f)?,
            dec,
            zeros,
        })
    };
    let plane = if args.exact {
        Plane::Discrete
    } else {
        Plane::Continuous
    };
    let chosen = design(plane)?;
    // Beside the w' design, the exact one is only an offer: a plant it
    // cannot decouple leaves the w' design as it is.
    let other = if args.exact {
        None
    } else {
        design(Plane::Discrete).ok()
    };
    let unstable = chosen.unstable_zeros(plane);
    if !args.insist && (!unstable.is_empty() || !chosen.stable_loop()) {
        let what = if args.exact {
            format!("the exact z-plane decoupling of {} at h = {h} s cancels transmission zeros of the sampled plant outside the unit circle: z = {}", args.outputs.join(", "), list(&unstable))
        } else {
            format!("the w'-plane decoupling of {} at h = {h} s cancels transmission zeros of the w' model outside the stable region: w' = {}", args.outputs.join(", "), list(&unstable))
        };
        let offer = match &other {
            Some(z) if z.stable_loop() && z.unstable_zeros(Plane::Discrete).is_empty() => format!(
                "; the exact z-plane decoupling is stable here (sampled-loop poles, s equivalents: {}): give --exact for it",
                s_list(&z.z_cl, h)
            ),
            Some(_) => "; the exact z-plane decoupling is no better (it cancels zeros outside the unit circle too): these outputs cannot be decoupled stably".to_string(),
            None => String::new(),
        };
        return Err(format!(
            "{what}, which leaves the sampled loop unstable (poles at s = {}){offer}; or give --insist to write this law anyway",
            s_list(&chosen.unstable_poles(), h)
        ));
    }
    let dec = &chosen.dec;
    let mut t = format!(
        "# Falb-Wolovich decoupling: {} at h = {h} s, outputs {}\n\n{} u = v_g - F x, v_g = G v. Relative degrees: {}.\n",
        plant.config.name,
        args.outputs.join(", "),
        if args.exact {
            "Designed exactly on the sampled plant (Phi, Psi, C), the poles at z = exp(s h)."
        } else {
            "Designed on the w' model (A_w', B_w', C_w'; D_w' left out, as the study's A_w - B_w H does)."
        },
        args.outputs
            .iter()
            .zip(&dec.degrees)
            .map(|(o, k)| format!("{o} {k}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if chosen.zeros.is_empty() {
        let _ = writeln!(
            t,
            "\nThe law cancels no transmission zeros (the relative degrees add up to the states)."
        );
    } else {
        let (head, rule) = if args.exact {
            ("| z | s equivalent | stable |", "|---|---|---|")
        } else {
            ("| w' | z | s equivalent | stable |", "|---|---|---|---|")
        };
        let _ = writeln!(
            t,
            "\nTransmission zeros the law cancels (its zero dynamics, unobservable from the outputs):\n\n{head}\n{rule}"
        );
        for (p, z, s) in &chosen.zeros {
            let w = if args.exact {
                String::new()
            } else {
                format!(" {} |", fmt_c(*p))
            };
            let _ = writeln!(
                t,
                "|{w} {} | {} | {} |",
                fmt_c(*z),
                s.map_or("- (negative real z)".to_string(), fmt_c),
                if plane.is_stable(*p) { "yes" } else { "NO" }
            );
        }
    }
    // The sampled loop: coupling |T_ij| / |T_ii| at a few frequencies.
    let c_sel = DMatrix::from_fn(m, sys.states(), |i, j| d.c()[(idx[i], j)]);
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
    let unstable = chosen.unstable_poles();
    let _ = writeln!(
        t,
        "\nClosed-loop poles (s equivalents of the sampled loop): {}{}",
        s_list(&chosen.z_cl, h),
        if unstable.is_empty() {
            String::new()
        } else {
            format!(
                "\n\nWARNING: unstable: {} (written because of --insist: the law cancels plant zeros outside the stable region, and the modes it hides diverge)",
                s_list(&unstable, h)
            )
        }
    );
    // A cancelled zero near z = -1 is a mode that alternates every sample:
    // the outputs do not show it at the sampling instants, the continuous
    // plant does between them.
    let ringing: Vec<Complex<f64>> = chosen
        .zeros
        .iter()
        .map(|(_, z, _)| *z)
        .filter(|z| z.re < -0.5 && z.im.abs() < 1e-9 && z.norm() < 1.0)
        .collect();
    if !ringing.is_empty() {
        let _ = writeln!(
            t,
            "\nNote: the law cancels z = {}, a mode near the Nyquist frequency that alternates every sample; hidden from the outputs at the sampling instants, it shows between them as intersample ripple (simulate the loop to see it).",
            list(&ringing)
        );
    }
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
