//! The tests a Rust user of the suite writes: the packaged Aircraft FMU
//! stepped alone, its state saved and restored, and the closed-loop case
//! study run from its SSP, each asserted against the `sampled-data`
//! theory. They need the packaged FMUs (`cargo xtask fmu`, or
//! `DFC_FMU_DIR`).

use dfc_rust_user_example::{f4e, fmu_dir};
use master::cosim::{Initial, Mode, Recording, RunOptions};
use master::import::Fmu;
use sampled_data::c2d::zoh;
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

    let model = zoh(&f4e()?, H)?;
    let mut x = DVector::zeros(4);
    let mut saved = None;
    let mut at_save = Vec::new();
    for k in 0..160 {
        // An elevator doublet and a thrust step, held over each step.
        let u = [
            if (k / 40) % 2 == 0 { 0.01 } else { -0.01 },
            if k >= 80 { 50.0 } else { 0.0 },
        ];
        aircraft.set_real(&inputs, &u)?;
        aircraft.do_step(k as f64 * H, H)?;
        x = model.phi() * &x + model.psi() * DVector::from_row_slice(&u);
        let mut y = [0.0; 4];
        aircraft.get_real(&outputs, &mut y)?;
        for i in 0..4 {
            let tol = 1e-9 * x.amax().max(1e-3);
            assert!(
                (y[i] - x[i]).abs() <= tol,
                "step {k}, output {i}: {} vs {}",
                y[i],
                x[i]
            );
        }
        if k == 99 {
            saved = Some(aircraft.save_state()?);
            at_save = y.to_vec();
        }
    }
    // Back to the saved state: the same outputs, and the same next step.
    aircraft.restore_state(&saved.ok_or("no state saved")?)?;
    let mut y = [0.0; 4];
    aircraft.get_real(&outputs, &mut y)?;
    assert_eq!(y.to_vec(), at_save);
    aircraft.terminate()?;
    Ok(())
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
