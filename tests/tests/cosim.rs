//! The master algorithm on the F-4E loop of packaged FMUs through the C
//! ABI: Gauss-Seidel with quantisation off equals the core's closed-loop
//! multirate model at every frame to 1e-9; connection errors and algebraic
//! loops are reported before anything is stepped.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use fmu_zoh_quantiser::config::{Bits, IdealTag, ZohConfig};
use integration_tests::{fmu_binaries, fmu_dir, scratch};
use master::cosim::{Mode, System, SystemError};
use packaging::{Export, Standard};
use sampled_data::multirate::simulate_law;
use sampled_data::DVector;

/// Ideal converters and an unlimited law, packaged once.
fn ideal_fmus() -> (PathBuf, PathBuf, PathBuf) {
    static ONCE: std::sync::OnceLock<(PathBuf, PathBuf, PathBuf)> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| ideal_fmus_as(Standard::Fmi2, "cosim-ideal"))
        .clone()
}

/// [`ideal_fmus`] as archives of `std`, into a scratch folder `dir`.
fn ideal_fmus_as(std: Standard, dir: &str) -> (PathBuf, PathBuf, PathBuf) {
    {
        let dir = scratch(dir);
        let q = fmu_binaries().of(Export::Quantiser);
        let mut files = Vec::new();
        for (mut cfg, name) in [
            (ZohConfig::adc(), "IdealADC"),
            (ZohConfig::dac(), "IdealDAC"),
        ] {
            cfg.name = name.to_string();
            for ch in &mut cfg.channels {
                ch.bits = Bits::Ideal(IdealTag::None);
            }
            let path = dir.join(format!("{name}.toml"));
            std::fs::write(&path, cfg.to_toml()).unwrap();
            files.push(
                packaging::package_as(std, Some(&path), ZohConfig::adc(), None, &q, &dir).unwrap(),
            );
        }
        let mut law = fmu_controller::config::ControllerConfig {
            name: "UnlimitedLaw".to_string(),
            ..Default::default()
        };
        for o in &mut law.outputs {
            o.min = None;
            o.max = None;
        }
        let path = dir.join("UnlimitedLaw.toml");
        std::fs::write(&path, law.to_toml()).unwrap();
        let c = packaging::package_as(
            std,
            Some(&path),
            law,
            None,
            &fmu_binaries().of(Export::Controller),
            &dir,
        )
        .unwrap();
        (files[0].clone(), files[1].clone(), c)
    }
}

fn case_study(adc: &Path, dac: &Path, ctrl: &Path) -> System {
    case_study_with(&fmu_dir().join("Aircraft.fmu"), adc, dac, ctrl)
}

fn case_study_with(plant: &Path, adc: &Path, dac: &Path, ctrl: &Path) -> System {
    let mut s = System::new();
    s.add("plant", plant).unwrap();
    s.add("adc", adc).unwrap();
    s.add("controller", ctrl).unwrap();
    s.add("dac", dac).unwrap();
    for x in ["u", "w", "q", "theta"] {
        s.connect(&format!("plant.{x}"), &format!("adc.{x}"))
            .unwrap();
        s.connect(&format!("adc.{x}_out"), &format!("controller.{x}"))
            .unwrap();
    }
    for u in ["eta", "thrust"] {
        s.connect(&format!("controller.{u}"), &format!("dac.{u}"))
            .unwrap();
        s.connect(&format!("dac.{u}_out"), &format!("plant.{u}"))
            .unwrap();
    }
    s
}

#[test]
fn gauss_seidel_loop_equals_the_core_closed_loop_model() {
    let (adc, dac, ctrl) = ideal_fmus();
    gauss_seidel_against_the_core(case_study(&adc, &dac, &ctrl));
}

/// The same theory test on the FMI 3.0 archives of the same FMUs.
#[test]
fn the_fmi3_gauss_seidel_loop_equals_the_core_closed_loop_model() {
    let (adc, dac, ctrl) = ideal_fmus_as(Standard::Fmi3, "cosim-ideal-fmi3");
    let plant = fmu_dir().join("fmi3").join("Aircraft.fmu");
    for f in [&plant, &adc, &dac, &ctrl] {
        assert!(
            master::import::Fmu::open(f).unwrap().api().is_fmi3(),
            "{}",
            f.display()
        );
    }
    gauss_seidel_against_the_core(case_study_with(&plant, &adc, &dac, &ctrl));
}

fn gauss_seidel_against_the_core(mut s: System) {
    let order = s.initialize(0.0).unwrap();
    let names: Vec<&str> = order.iter().map(|&i| s.components()[i]).collect();
    assert_eq!(
        names,
        ["plant", "adc", "controller", "dac"],
        "feedthrough order"
    );
    let law = integration_tests::f4e_core_law(0);
    let plant = fmu_plant::config::PlantConfig::default()
        .validate("<test>")
        .unwrap()
        .system;
    let frames = 160;
    let command = integration_tests::f4e_command;
    let v: Vec<DVector<f64>> = (0..frames)
        .map(|k| DVector::from_row_slice(&command(k)))
        .collect();
    let reference = simulate_law(&plant, &law, &DVector::zeros(4), &v).unwrap();
    let scale = reference.iter().map(|x| x.amax()).fold(0.0, f64::max);
    let (sub, h) = (25, 0.0005); // the case study's plant step
    let mut worst: f64 = 0.0;
    for k in 0..frames {
        for j in 0..sub {
            let t = (k * sub + j) as f64 * h;
            let c = command(k);
            s.set("controller.eta_cmd", c[0], t).unwrap();
            s.set("controller.thrust_cmd", c[1], t).unwrap();
            s.step(t, h, Mode::GaussSeidel).unwrap();
        }
        let t = ((k + 1) * sub) as f64 * h;
        for (i, x) in ["u", "w", "q", "theta"].iter().enumerate() {
            let got = s.get(&format!("plant.{x}"), t).unwrap();
            worst = worst.max((got - reference[k + 1][i]).abs() / scale);
        }
    }
    assert!(worst < 1e-9, "relative difference {worst:e}");
}

#[test]
fn connection_errors_are_reported_before_anything_runs() {
    let (adc, dac, ctrl) = ideal_fmus();
    let mut s = System::new();
    s.add("plant", &fmu_dir().join("Aircraft.fmu")).unwrap();
    s.add("adc", &adc).unwrap();
    let msg = |e: SystemError| e.to_string();
    assert_eq!(
        msg(s.connect("plnt.q", "adc.q").unwrap_err()),
        "connection plnt.q -> adc.q: unknown component 'plnt' (nearest: 'plant', 'adc')"
    );
    assert_eq!(msg(s.connect("plant.qq", "adc.q").unwrap_err()), "connection plant.qq -> adc.q: component 'plant' has no variable 'qq' (nearest: 'q', 'u', 'w')");
    assert_eq!(
        msg(s.connect("plant.eta", "adc.q").unwrap_err()),
        "connection plant.eta -> adc.q: the source 'plant.eta' has causality input, not output"
    );
    s.connect("plant.q", "adc.q").unwrap();
    assert_eq!(
        msg(s.connect("plant.w", "adc.q").unwrap_err()),
        "connection plant.w -> adc.q: the input 'adc.q' is already connected (from 'plant.q')"
    );
    // Two converters feeding each other's inputs through feedthrough: a loop.
    let mut l = System::new();
    l.add("a", &dac).unwrap();
    l.add("b", &dac).unwrap();
    l.connect("a.eta_out", "b.eta").unwrap();
    l.connect("b.eta_out", "a.eta").unwrap();
    let e = l.initialize(0.0).unwrap_err().to_string();
    assert!(
        e == "algebraic loop: the outputs of a, b depend directly on each other's inputs"
            || e == "algebraic loop: the outputs of b, a depend directly on each other's inputs",
        "{e}"
    );
    let _ = ctrl;
}

#[test]
fn jacobi_mode_delays_each_feedthrough_hop_by_one_communication_step() {
    // plant.q -> a.q, a.q_out -> b.q with two ideal converters sampling at
    // every communication point (direct feedthrough). Gauss-Seidel hands b
    // this instant's q; Jacobi reads a's output before a's input of this
    // instant is set, so b gets the previous instant's q.
    let dir = scratch("jacobi");
    let mut cfg = ZohConfig::adc();
    cfg.name = "Follower".to_string();
    for ch in &mut cfg.channels {
        ch.bits = Bits::Ideal(IdealTag::None);
        ch.period = 0.0;
    }
    let path = dir.join("f.toml");
    std::fs::write(&path, cfg.to_toml()).unwrap();
    let follower =
        packaging::package_quantiser(Some(&path), ZohConfig::adc(), None, &fmu_binaries(), &dir)
            .unwrap();
    for mode in [Mode::GaussSeidel, Mode::Jacobi] {
        let mut s = System::new();
        s.add("plant", &fmu_dir().join("Aircraft.fmu")).unwrap();
        s.add("b", &follower).unwrap();
        s.add("a", &follower).unwrap();
        // Connections listed downstream first: the Gauss-Seidel order, not
        // the list order, must decide.
        s.connect("a.q_out", "b.q").unwrap();
        s.connect("plant.q", "a.q").unwrap();
        s.initialize(0.0).unwrap();
        let h = 0.01;
        let mut q_history = Vec::new();
        for k in 0..50 {
            let t = k as f64 * h;
            s.set("plant.eta", 0.05, t).unwrap();
            q_history.push(s.get("plant.q", t).unwrap());
            s.step(t, h, mode).unwrap();
            let b_in = s.get("b.q", t + h).unwrap();
            let want = match mode {
                Mode::GaussSeidel => q_history[k],
                Mode::Jacobi => {
                    if k == 0 {
                        0.0
                    } else {
                        q_history[k - 1]
                    }
                }
            };
            assert_eq!(b_in, want, "{mode:?}, step {k}");
        }
        assert!(q_history[49] != 0.0, "the plant must move");
    }
}

#[test]
fn jacobi_mode_equals_fmpy_simulate_ssp_on_case_study_ssp() {
    let dir = scratch("fmpy-ssp");
    let csv = dir.join("fmpy.csv");
    let (stop, h) = (0.5, 0.0005);
    integration_tests::run_python(
        "fmpy_ssp.py",
        &[
            fmu_dir().join("CaseStudy.ssp").to_str().unwrap(),
            &stop.to_string(),
            &h.to_string(),
            csv.to_str().unwrap(),
        ],
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // The same file, read by our SSP reader.
    let mut opened = master::ssp::open(&fmu_dir().join("CaseStudy.ssp")).unwrap();
    let s = &mut opened.system;
    let eta = s.input_index("eta_cmd").unwrap();
    s.initialize(0.0).unwrap();
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    // fmpy stamps each row with the step's start time and records the
    // values after the step; it accumulates time by repeated addition. Its
    // system inputs reach a component through a connection, applied after
    // the components step, so the command arrives one step late.
    let mut t = 0.0;
    for (k, row) in rows.iter().enumerate() {
        assert!((row[0] - t).abs() < 1e-12);
        s.set_input(eta, if k == 0 { 0.0 } else { 0.1 });
        s.step(t, h, Mode::Jacobi).unwrap();
        t += h;
        for (i, x) in ["u", "w", "q", "theta"].iter().enumerate() {
            let ours = s.get(&format!("plant.{x}"), t).unwrap();
            worst = worst.max((ours - row[i + 1]).abs());
            scale = scale.max(ours.abs());
        }
    }
    assert!(rows.len() >= 999, "fmpy ran {} steps", rows.len());
    assert!(scale > 0.1, "the loop must respond");
    assert!(
        worst / scale < 1e-12,
        "relative difference {:e}",
        worst / scale
    );
}

#[test]
fn the_ideal_case_study_as_an_ssp_file_reads_back_and_its_gauss_seidel_run_equals_the_core() {
    let (adc, dac, ctrl) = ideal_fmus();
    let dir = scratch("ideal-ssp");
    let ssp = dir.join("IdealCaseStudy.ssp");
    let plant = fmu_dir().join("Aircraft.fmu");
    master::ssp::write_ssp(
        &ssp,
        &master::ssp::SspSystem {
            name: "IdealCaseStudy",
            components: vec![
                ("plant", &plant),
                ("adc", &adc),
                ("controller", &ctrl),
                ("dac", &dac),
            ],
            connections: packaging::case_study_connections(),
            inputs: vec![
                ("eta_cmd", "controller.eta_cmd".to_string()),
                ("thrust_cmd", "controller.thrust_cmd".to_string()),
            ],
            // A structured name through a binding, at its published value
            // (the lag tests show that bound values change results).
            parameters: vec![(
                "plant.A[1,1]".to_string(),
                master::cosim::Value::Real(-0.068),
            )],
            stop_time: 2.0,
        },
    )
    .unwrap();
    let out = integration_tests::run_python("fmpy_lag.py", &["--ssp", ssp.to_str().unwrap()]);
    assert_eq!(out.trim(), "ok", "fmpy's schema validation");
    let mut opened = master::ssp::open(&ssp).unwrap();
    assert_eq!(opened.file.name, "IdealCaseStudy");
    assert_eq!(opened.file.inputs, ["eta_cmd", "thrust_cmd"]);
    assert_eq!(opened.file.stop_time, Some(2.0));
    assert_eq!(
        opened
            .file
            .components
            .iter()
            .map(|c| c.0.as_str())
            .collect::<Vec<_>>(),
        ["plant", "adc", "controller", "dac"]
    );
    let params: Vec<_> = opened
        .file
        .parameters
        .iter()
        .map(|p| (p.name.as_str(), p.value.clone()))
        .collect();
    assert_eq!(
        params,
        [("plant.A[1,1]", master::cosim::Value::Real(-0.068))]
    );
    assert_eq!(
        opened.system.connections(),
        packaging::case_study_connections()
    );
    assert!(opened.ignored.is_empty(), "{:?}", opened.ignored);
    let (eta, thrust) = (
        opened.system.input_index("eta_cmd").unwrap(),
        opened.system.input_index("thrust_cmd").unwrap(),
    );
    // The grid the FMUs' schedules give with the plant's 0.5 ms step.
    assert_eq!(opened.system.grid(None).unwrap(), 0.0005);
    let frames = 160;
    let opts = master::cosim::RunOptions {
        start: 0.0,
        stop: frames as f64 * 0.0125,
        step: None,
        interval: Some(0.0125),
        mode: Mode::GaussSeidel,
        record: ["plant.u", "plant.w", "plant.q", "plant.theta"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        initial: master::cosim::Initial::Propagated,
    };
    let mut rec = master::cosim::Recording::default();
    let command = integration_tests::f4e_command;
    opened
        .system
        .run(
            &opts,
            &mut |t, v| {
                let c = command((t / 0.0125 + 1e-9).floor() as usize);
                v[eta] = c[0];
                v[thrust] = c[1];
            },
            &mut rec,
        )
        .unwrap();
    assert_eq!(rec.rows.len(), frames + 1);
    let law = integration_tests::f4e_core_law(0);
    let plant = fmu_plant::config::PlantConfig::default()
        .validate("<test>")
        .unwrap()
        .system;
    let v: Vec<DVector<f64>> = (0..frames)
        .map(|k| DVector::from_row_slice(&command(k)))
        .collect();
    let reference = simulate_law(&plant, &law, &DVector::zeros(4), &v).unwrap();
    let scale = reference.iter().map(|x| x.amax()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for (k, row) in rec.rows.iter().enumerate() {
        for i in 0..4 {
            worst = worst.max((row[i + 1] - reference[k][i]).abs() / scale);
        }
    }
    assert!(worst < 1e-9, "relative difference {worst:e}");
}

#[test]
fn jacobi_mode_equals_the_cores_delay_augmented_model() {
    // Every FMU acting at every communication point h: converters that
    // follow their input (period 0, ideal) and a law whose frame is h. In
    // Jacobi each feedthrough hop then costs exactly one step: x reaches
    // the ADC's output one step later, the law's output two, the DAC's
    // output three, so the plant receives u(j) = -H x(j - 3) + v(j - 2).
    // The core's model with three periods of input delay,
    // x_a(n + 1) = Phi_a x_a(n) + Psi_a (-H x(n) + v(n + 1)), is the same.
    let h = 0.0005;
    let dir = scratch("jacobi-core");
    let q = fmu_binaries();
    let mut converters = Vec::new();
    for (mut cfg, name) in [
        (ZohConfig::adc(), "FollowADC"),
        (ZohConfig::dac(), "FollowDAC"),
    ] {
        cfg.name = name.to_string();
        for ch in &mut cfg.channels {
            ch.bits = Bits::Ideal(IdealTag::None);
            ch.period = 0.0;
        }
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, cfg.to_toml()).unwrap();
        converters.push(
            packaging::package_quantiser(Some(&path), ZohConfig::adc(), None, &q, &dir).unwrap(),
        );
    }
    let mut law = fmu_controller::config::ControllerConfig {
        name: "FastLaw".to_string(),
        base_period: h,
        ..Default::default()
    };
    for g in &mut law.groups {
        g.multiple = Some(1);
    }
    for o in &mut law.outputs {
        o.min = None;
        o.max = None;
    }
    let ctrl = integration_tests::package_law(&dir, &law);
    let mut s = case_study(&converters[0], &converters[1], &ctrl);
    let eta = s.add_input("eta_cmd", &["controller.eta_cmd"]).unwrap();
    let steps = 2000;
    let opts = master::cosim::RunOptions {
        start: 0.0,
        stop: steps as f64 * h,
        step: Some(h),
        interval: None,
        mode: Mode::Jacobi,
        record: ["plant.u", "plant.w", "plant.q", "plant.theta"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        initial: master::cosim::Initial::Propagated,
    };
    let mut rec = master::cosim::Recording::default();
    s.run(
        &opts,
        &mut |t, v| v[eta] = if t > h / 2.0 { 0.1 } else { 0.0 },
        &mut rec,
    )
    .unwrap();
    let plant = fmu_plant::config::PlantConfig::default()
        .validate("<test>")
        .unwrap()
        .system;
    let d = sampled_data::c2d::zoh(&plant, h).unwrap();
    let delayed = d.with_input_delay().with_input_delay().with_input_delay();
    let gain = sampled_data::DMatrix::from_row_slice(
        2,
        4,
        &[0.0, 0.0, -0.154, -1.27, 0.23, 0.0, 0.0, 0.0],
    );
    let mut xa: DVector<f64> = DVector::zeros(delayed.states());
    let mut worst: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for row in &rec.rows {
        let x = xa.rows(0, 4).into_owned();
        for i in 0..4 {
            worst = worst.max((row[i + 1] - x[i]).abs());
            scale = scale.max(x[i].abs());
        }
        let w = -&gain * &x + DVector::from_row_slice(&[0.1, 0.0]);
        xa = delayed.step(&xa, &w).unwrap();
    }
    assert!(scale > 0.1, "the loop must respond");
    assert!(
        worst / scale < 1e-9,
        "relative difference {:e}",
        worst / scale
    );
}
