//! `dfc design wplane`: a multirate law's open-loop w and w' models and
//! closed loop, with the analysis parameters of every pole and a band
//! check.

use std::fmt::Write as _;
use std::path::PathBuf;

use sampled_data::analysis::damping_and_frequency;
use sampled_data::analysis::PoleParameters;
use sampled_data::c2d::continuous_poles;
use sampled_data::c2d::eigenvalues;
use sampled_data::c2d::zoh;
use sampled_data::wplane::to_w;
use sampled_data::wplane::to_w_prime;
use sampled_data::wplane::z_to_w;
use sampled_data::Complex;
use sampled_data::DMatrix;

use super::{fmt_c, load_law, load_plant, names, upper, LoadedLaw, Report};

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
    use sampled_data::multirate::{ClosedLoopProgram, InputGroup, ProgramModel, Schedule};
    let plant = load_plant(args.plant.as_deref())?;
    let sys = &plant.system;
    let loaded = load_law(&plant, args.law.as_deref(), &args.schedule)?;
    let holds = loaded.holds_text(&names(&plant.config.inputs));
    let LoadedLaw {
        cfg,
        law,
        core,
        hold,
    } = loaded;
    let base = cfg.base_period;
    let (n, m) = (sys.states(), sys.inputs());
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
        holds,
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
