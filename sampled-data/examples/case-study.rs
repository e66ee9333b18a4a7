//! The F-4E case study (Mach 1.1, sea level) in the sampled-data domain:
//! what the numerical core says about the aircraft and the multirate law
//! before any co-simulation. Run with
//! `cargo run --release -p sampled-data --example case-study`.
//!
//! It prints the open-loop modes and flying-qualities check, the sampling
//! boundary, the discretisation at both rates, the study's multirate
//! w-plane model, and the closed-loop short period of the unirate and
//! multirate laws (exact, and the study's w-plane approximation).

use std::error::Error;

use sampled_data::analysis::{damping_and_frequency, MarginRule, PoleParameters};
use sampled_data::c2d::{continuous_poles, eigenvalues, sort_poles, zoh};
use sampled_data::multirate::{
    ClosedLoopProgram, FeedbackGroup, InputGroup, MultirateLaw, ProgramModel, Schedule,
};
use sampled_data::quantise::wordlength_for;
use sampled_data::wplane::to_w;
use sampled_data::{Complex, Continuous, DMatrix};

const H1: f64 = 0.0125;
const H2: f64 = 0.05;

fn f4e() -> Result<Continuous, Box<dyn Error>> {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0, 0.0,
            1.0, 0.0,
        ],
    );
    let b = DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]);
    Ok(Continuous::with_state_output(a, b)?)
}

fn sas_gain() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0])
}

fn decoupling_gain() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.034, -1.27, 0.23, 0.0, 0.0, 0.0])
}

/// The short-period pole (largest |Im s|) among continuous poles.
fn short_period(poles: &[Complex<f64>]) -> Complex<f64> {
    poles
        .iter()
        .copied()
        .filter(|s| s.im >= 0.0)
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or_default()
}

fn fmt(s: Complex<f64>) -> String {
    format!(
        "{:.4} {} j{:.4}",
        s.re,
        if s.im < 0.0 { '-' } else { '+' },
        s.im.abs()
    )
}

fn print_matrix(name: &str, m: &DMatrix<f64>) {
    println!("{name} =");
    for r in m.row_iter() {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:9.4}")).collect();
        println!("  [{}]", cells.join(" "));
    }
}

/// A law with the SAS every `n1` base frames and the decoupling every `n2`;
/// the pilot's commands enter with the decoupling group (mixing I), the SAS
/// only augments (the cascade u = v_sas - H1 x, v_sas = v - H2 x).
fn law(base: f64, n1: usize, n2: usize) -> Result<MultirateLaw, Box<dyn Error>> {
    Ok(MultirateLaw::new(
        base,
        vec![
            FeedbackGroup {
                multiple: n1,
                gain: sas_gain(),
                mixing: DMatrix::zeros(2, 2),
            },
            FeedbackGroup {
                multiple: n2,
                gain: decoupling_gain(),
                mixing: DMatrix::identity(2, 2),
            },
        ],
        0,
    )?)
}

fn main() -> Result<(), Box<dyn Error>> {
    let plant = f4e()?;
    println!("# F-4E, Mach 1.1, sea level: the sampled-data view\n");

    let mut open = eigenvalues(plant.a(), "A")?;
    sort_poles(&mut open);
    println!("## Open loop");
    for s in &open {
        let (zeta, wn) = damping_and_frequency(*s);
        println!(
            "  pole {:>24}   zeta {zeta:.3}   omega_n {wn:.3} rad/s",
            fmt(*s)
        );
    }
    let (zeta, _) = damping_and_frequency(short_period(&open));
    println!(
        "  short-period damping {zeta:.3}: {} the 0.35..1.3 requirement\n",
        if (0.35..=1.3).contains(&zeta) {
            "meets"
        } else {
            "FAILS"
        }
    );

    let margin = MarginRule::default().apply(&open)?;
    println!("## Sampling boundary (exp(sigma h) >= 0.45, omega h <= pi/4)");
    if let Some(h) = margin.max_period {
        println!("  largest admissible period: {h:.4} s");
    }
    if let Some(h) = margin.nyquist_period {
        println!("  Nyquist limit of the fastest mode: {h:.4} s\n");
    }

    let d1 = zoh(&plant, H1)?;
    print_matrix("Phi(h1 = 0.0125 s)", d1.phi());
    print_matrix("Phi(h2 = 0.05 s)", zoh(&plant, H2)?.phi());

    let schedule = Schedule::new(
        H1,
        vec![
            InputGroup {
                multiple: 1,
                inputs: vec![0],
            },
            InputGroup {
                multiple: 4,
                inputs: vec![1],
            },
        ],
        2,
    )?;
    let program = ProgramModel::new(&plant, &schedule)?;
    let w = to_w(&program.at_program_instants()?)?;
    println!(
        "\n## Multirate open loop in the w-plane (h_p = 0.05 s, inputs [eta(0..3), thrust(0)])"
    );
    print_matrix("A_w", &w.a);
    print_matrix("B_w", &w.b);
    print_matrix("D_w", &w.d);

    println!("\n## Closed-loop short period (u = v - H x)");
    println!(
        "  {:<34} {:>24} {:>7} {:>9}  0.35..1.3",
        "law", "pole (s-plane)", "zeta", "omega_n"
    );
    let runs = [
        ("unirate 0.0125 s (SAS + decoupling)", law(H1, 1, 1)?),
        ("unirate 0.05 s (SAS + decoupling)", law(H2, 1, 1)?),
        ("multirate 0.0125 / 0.05 s", law(H1, 1, 4)?),
    ];
    for (name, l) in &runs {
        let cl = ClosedLoopProgram::new(&plant, l)?;
        let z = eigenvalues(&cl.phi_cl, "closed-loop Phi")?;
        let s = continuous_poles(&z, cl.period)?;
        let sp = short_period(&s);
        let (zeta, wn) = damping_and_frequency(sp);
        let ok = if (0.35..=1.3).contains(&zeta) {
            "pass"
        } else {
            "FAIL"
        };
        println!("  {name:<34} {:>24} {zeta:>7.3} {wn:>9.3}  {ok}", fmt(sp));
    }

    println!("\n## Unirate 0.0125 s SAS alone, closed in the w-plane");
    let cl = to_w(&d1)?.close_loop(&sas_gain())?;
    let mut exact = eigenvalues(&cl.exact.a, "exact A_cl")?;
    let mut approx = eigenvalues(&cl.approx_a, "A_w - B_w H")?;
    sort_poles(&mut exact);
    sort_poles(&mut approx);
    println!(
        "  exact (with D_w)        : {}",
        exact.iter().map(|p| fmt(*p)).collect::<Vec<_>>().join(", ")
    );
    println!(
        "  study (A_w - B_w H)     : {}",
        approx
            .iter()
            .map(|p| fmt(*p))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let z = (exact[0] + 1.0) / (1.0 - exact[0]);
    let pp = PoleParameters::of(z)?;
    println!(
        "  short period: {:.1} samples per cycle, decrement {:.4} per cycle, resonance magnification {:.3}",
        pp.samples_per_cycle.unwrap_or(f64::INFINITY),
        pp.decrement_per_cycle.unwrap_or(0.0),
        pp.resonance_magnification.unwrap_or(f64::INFINITY)
    );

    println!("\n## Wordlength for state noise 1e-3 (unit full scale) on the short-period decay");
    for h in [0.00125, H1, H2] {
        println!(
            "  h = {h:<8} s: {:.1} bits",
            wordlength_for(short_period(&open).re, h, 1e-3)?
        );
    }
    Ok(())
}
