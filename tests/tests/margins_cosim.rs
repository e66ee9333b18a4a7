//! The core's gain margin of the F-4E multirate law, broken at the
//! elevator, checked by co-simulation: the packaged loop
//! (`CaseStudyStep.ssp`: pilot step, 12-bit ADC, MultirateController,
//! DAC, Aircraft) with the elevator path's gain (every group's elevator
//! row of H and G) scaled by 0.98 x GM settles, and by 1.02 x GM does not.
//!
//! The criterion, since the controller limits its elevator command to
//! +-0.5 rad and the converters quantise: below the margin the
//! oscillation decays, the peak |q| over 5..10 s is under 5 % of the peak
//! over the first second; above it the oscillation grows until the
//! command saturates and stays there as a limit cycle, the peak |q| over
//! 5..10 s is over 20 % of the first second's, with the command at its
//! limit.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{csv_columns, dfc, f4e_core_law, f4e_matrices, fmu_dir, scratch};
use sampled_data::margins::multirate_gain_margins;
use sampled_data::Continuous;

/// The elevator rows of the case-study law (written out here): H1, H2 and
/// G2 (G1 is zero).
const ROWS: [(&str, [f64; 4]); 2] = [
    ("stability_augmentation.H", [0.0, 0.0, -0.12, 0.0]),
    ("decoupling.H", [0.0, 0.0, -0.034, -1.27]),
];

fn run(k: f64, tag: &str) -> (f64, f64, f64) {
    let dir = scratch("margins-cosim");
    let csv = dir.join(format!("{tag}.csv"));
    let mut args: Vec<String> = vec![
        "simulate".into(),
        fmu_dir().join("CaseStudyStep.ssp").display().to_string(),
        "--stop".into(),
        "10".into(),
        "--record".into(),
        "plant.q,controller.eta".into(),
        "--output".into(),
        csv.display().to_string(),
    ];
    for (group, row) in ROWS {
        for (j, v) in row.iter().enumerate() {
            args.push("--set".into());
            args.push(format!("controller.{group}[1,{}]={:?}", j + 1, v * k));
        }
    }
    for (j, v) in [1.0, 0.0].iter().enumerate() {
        args.push("--set".into());
        args.push(format!("controller.decoupling.G[1,{}]={:?}", j + 1, v * k));
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (ok, _, err) = dfc(&refs);
    assert!(ok, "{err}");
    let cols = csv_columns(&csv);
    let (t, q, eta) = (&cols["time"], &cols["plant.q"], &cols["controller.eta"]);
    let peak = |from: f64, to: f64, x: &[f64]| {
        t.iter()
            .zip(x)
            .filter(|(t, _)| **t >= from && **t < to)
            .fold(0.0f64, |m, (_, v)| m.max(v.abs()))
    };
    (peak(0.0, 1.0, q), peak(5.0, 10.1, q), peak(5.0, 10.1, eta))
}

#[test]
fn the_loop_settles_just_inside_the_gain_margin_and_not_just_outside() {
    let (a, b) = f4e_matrices();
    let plant = Continuous::with_state_output(a, b).unwrap();
    let (upper, _) = multirate_gain_margins(&plant, &f4e_core_law(0), 0).unwrap();
    let gm = 10f64.powf(upper.expect("an upper gain margin") / 20.0);
    assert!(gm > 2.0, "GM {gm}");
    let (first, late, _) = run(0.98 * gm, "inside");
    assert!(late < 0.05 * first, "inside the margin: {late} vs {first}");
    eprintln!("GM {:.4} dB (k = {gm:.4}); inside: peak q {first:.4} in the first second, {late:.5} over 5..10 s", 20.0 * gm.log10());
    let (first, late, eta) = run(1.02 * gm, "outside");
    eprintln!(
        "outside: peak q {first:.4} in the first second, {late:.4} over 5..10 s, |eta| up to {eta}"
    );
    assert!(late > 0.2 * first, "outside the margin: {late} vs {first}");
    assert!(
        (eta - 0.5).abs() < 1e-9,
        "the elevator command saturates: {eta}"
    );
}
