//! The tests a Rust user of the suite writes: the packaged Aircraft FMU
//! stepped alone, its state saved and restored, and the closed-loop case
//! study run from its SSP, each asserted against the `sampled-data`
//! theory. They need the packaged FMUs (`cargo xtask fmu`, or
//! `DFC_FMU_DIR`).

use dfc_rust_user_example::{f4e, fmu_dir};
use master::cosim::{Initial, Mode, Recording, RunOptions};
use master::import::Fmu;
use sampled_data::multirate::{simulate_law, FeedbackGroup, MultirateLaw};
use sampled_data::{DMatrix, DVector};

type Failure = Box<dyn std::error::Error>;

const H: f64 = 0.0125;

/// Two seconds at one step per frame, recording `column`.
fn two_seconds_of(column: &str) -> RunOptions {
    RunOptions {
        start: 0.0,
        stop: 2.0,
        step: Some(H),
        interval: None,
        mode: Mode::GaussSeidel,
        record: vec![column.to_string()],
        initial: Initial::default(),
    }
}

#[test]
fn the_aircraft_steps_as_its_sampled_model_predicts() -> Result<(), Failure> {
    let fmu = Fmu::open(&fmu_dir().join("Aircraft.fmu"))?;
    let mut aircraft = fmu.instantiate("aircraft", false)?;
    let inputs = fmu.value_references(&["eta", "thrust"])?;
    let outputs = fmu.value_references(&["u", "w", "q", "theta"])?;
    aircraft.setup_experiment(0.0, None)?;
    aircraft.enter_initialization_mode()?;
    aircraft.exit_initialization_mode()?;

    // The reference discretisation is computed here, by a series of its
    // own, not by the function the plant FMU uses.
    let (phi, psi) = series_zoh(&f4e_matrices()?, H);
    let mut x = [0.0; 4];
    let mut saved = None;
    let mut after_save = Vec::new();
    for k in 0..160 {
        // An elevator doublet and a thrust step, held over each step.
        let u = [
            if (k / 40) % 2 == 0 { 0.01 } else { -0.01 },
            if k >= 80 { 50.0 } else { 0.0 },
        ];
        if k == 100 {
            saved = Some(aircraft.save_state()?);
        }
        aircraft.set_real(&inputs, &u)?;
        aircraft.do_step(k as f64 * H, H)?;
        let mut next = [0.0; 4];
        for i in 0..4 {
            next[i] = (0..4).map(|j| phi[i][j] * x[j]).sum::<f64>()
                + (0..2).map(|j| psi[i][j] * u[j]).sum::<f64>();
        }
        x = next;
        let mut y = [0.0; 4];
        aircraft.get_real(&outputs, &mut y)?;
        // Two double-precision discretisations of a 4-state plant agree to
        // about 1e-13 relative; over 160 steps of a stable plant the
        // difference stays far below 1e-9 of the state's size.
        let scale = x.iter().fold(1e-3_f64, |m, v| m.max(v.abs()));
        for i in 0..4 {
            assert!(
                (y[i] - x[i]).abs() <= 1e-9 * scale,
                "step {k}, output {i}: {} vs {}",
                y[i],
                x[i]
            );
        }
        if k >= 100 {
            after_save.push((u, y));
        }
    }
    // Back to the saved state: the next 60 steps again, bit for bit.
    aircraft.restore_state(&saved.ok_or("no state saved")?)?;
    for (n, (u, want)) in after_save.iter().enumerate() {
        let k = 100 + n;
        aircraft.set_real(&inputs, u)?;
        aircraft.do_step(k as f64 * H, H)?;
        let mut y = [0.0; 4];
        aircraft.get_real(&outputs, &mut y)?;
        assert_eq!(&y, want, "step {k} after the restore");
    }
    aircraft.terminate()?;
    Ok(())
}

/// The F-4E's A and B, written out (the same numbers as `f4e()`).
type Matrices = ([[f64; 4]; 4], [[f64; 2]; 4]);

#[allow(clippy::needless_range_loop)] // rows and columns indexed together
fn f4e_matrices() -> Result<Matrices, Failure> {
    let a = f4e()?;
    let mut am = [[0.0; 4]; 4];
    let mut bm = [[0.0; 2]; 4];
    for i in 0..4 {
        for j in 0..4 {
            am[i][j] = a.a()[(i, j)];
        }
        for j in 0..2 {
            bm[i][j] = a.b()[(i, j)];
        }
    }
    Ok((am, bm))
}

/// Phi = exp(A h) and Psi = (integral_0^h exp(A s) ds) B from the Taylor
/// series of the augmented exponential `[[A h, B h], [0, 0]]`, scaled by
/// 2^-8 and squared back: written here so the test does not check the
/// core against itself.
#[allow(clippy::needless_range_loop)] // rows and columns indexed together
fn series_zoh((a, b): &Matrices, h: f64) -> Matrices {
    const N: usize = 6;
    const SQUARINGS: i32 = 8;
    let scale = h / 2f64.powi(SQUARINGS);
    let mut m = [[0.0; N]; N];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = a[i][j] * scale;
        }
        for j in 0..2 {
            m[i][4 + j] = b[i][j] * scale;
        }
    }
    let mul = |x: &[[f64; N]; N], y: &[[f64; N]; N]| {
        let mut z = [[0.0; N]; N];
        for i in 0..N {
            for k in 0..N {
                for j in 0..N {
                    z[i][j] += x[i][k] * y[k][j];
                }
            }
        }
        z
    };
    // exp(M) = sum M^k / k!, 20 terms: every entry of M is below 0.02
    // after the scaling, so the terms left out are far below an ulp.
    let mut e = [[0.0; N]; N];
    let mut term = [[0.0; N]; N];
    for i in 0..N {
        e[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..20 {
        term = mul(&term, &m);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v /= k as f64;
            }
        }
        for i in 0..N {
            for j in 0..N {
                e[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..SQUARINGS {
        e = mul(&e, &e);
    }
    let mut phi = [[0.0; 4]; 4];
    let mut psi = [[0.0; 2]; 4];
    for i in 0..4 {
        phi[i][..4].copy_from_slice(&e[i][..4]);
        psi[i][..2].copy_from_slice(&e[i][4..6]);
    }
    (phi, psi)
}

#[test]
fn a_misspelt_variable_is_an_error_naming_the_nearest() -> Result<(), Failure> {
    let fmu = Fmu::open(&fmu_dir().join("Aircraft.fmu"))?;
    let e = fmu
        .value_reference("theat")
        .err()
        .ok_or("theat was found")?;
    assert!(
        e.to_string()
            .ends_with("no variable 'theat' (nearest: 'theta', 'thrust', 'eta')"),
        "{e}"
    );
    Ok(())
}

#[test]
fn the_closed_loop_case_study_follows_the_multirate_theory() -> Result<(), Failure> {
    // The packaged loop: a 0.1 rad elevator step, 12-bit converters, the
    // multirate law (stability augmentation every frame, decoupling and the
    // thrust every 4 frames).
    let mut opened = master::ssp::open(&fmu_dir().join("CaseStudyStep.ssp"))?;
    let mut rec = Recording::default();
    let opts = two_seconds_of("plant.q");
    opened.system.run(&opts, &mut |_, _| {}, &mut rec)?;
    let q = rec.column("plant.q").ok_or("no q column")?;

    // The theory: the same law frame by frame, ideal converters.
    let h1 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let h2 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.034, -1.27, 0.23, 0.0, 0.0, 0.0]);
    let law = MultirateLaw::new(
        H,
        vec![
            FeedbackGroup {
                multiple: 1,
                gain: h1,
                mixing: DMatrix::zeros(2, 2),
            },
            FeedbackGroup {
                multiple: 4,
                gain: h2,
                mixing: DMatrix::identity(2, 2),
            },
        ],
        0,
    )?
    .with_input_hold(vec![1, 4])?;
    let commands = vec![DVector::from_vec(vec![0.1, 0.0]); 160];
    let x = simulate_law(&f4e()?, &law, &DVector::zeros(4), &commands)?;
    let peak = x.iter().map(|s| s[2].abs()).fold(0.0, f64::max);
    assert!(
        peak > 0.2,
        "the step excites the short period: peak q {peak}"
    );
    let worst = q
        .iter()
        .zip(&x)
        .map(|(a, b)| (a - b[2]).abs())
        .fold(0.0, f64::max);
    eprintln!("closed loop: worst q difference {worst:.3e} rad/s, peak {peak:.4}");
    // The 12-bit converters are the whole difference.
    assert!(
        worst < 0.01 * peak,
        "q differs from the theory by {worst} (peak {peak})"
    );
    Ok(())
}

#[test]
fn the_loop_built_in_code_equals_the_ssp() -> Result<(), Failure> {
    use master::cosim::{System, Value};
    let dir = fmu_dir();
    let mut built = System::new();
    for (name, file) in [
        ("plant", "Aircraft"),
        ("adc", "ADC"),
        ("controller", "MultirateController"),
        ("dac", "DAC"),
    ] {
        built.add(name, &dir.join(format!("{file}.fmu")))?;
    }
    for x in ["u", "w", "q", "theta"] {
        built.connect(&format!("plant.{x}"), &format!("adc.{x}"))?;
        built.connect(&format!("adc.{x}_out"), &format!("controller.{x}"))?;
    }
    for u in ["eta", "thrust"] {
        built.connect(&format!("controller.{u}"), &format!("dac.{u}"))?;
        built.connect(&format!("dac.{u}_out"), &format!("plant.{u}"))?;
    }
    // The SSP's pilot commands a 0.1 rad elevator step from the start.
    built.set_start("controller.eta_cmd", Value::Real(0.1))?;
    let opts = two_seconds_of("plant.q");
    let mut by_hand = Recording::default();
    let report = built.run(&opts, &mut |_, _| {}, &mut by_hand)?;
    assert_eq!(report.steps, 160);
    let mut from_file = Recording::default();
    master::ssp::open(&dir.join("CaseStudyStep.ssp"))?
        .system
        .run(&opts, &mut |_, _| {}, &mut from_file)?;
    assert_eq!(by_hand.column("plant.q"), from_file.column("plant.q"));
    Ok(())
}
