//! The master algorithm on the F-4E loop of packaged FMUs through the C
//! ABI: Gauss-Seidel with quantisation off equals the core's closed-loop
//! multirate model at every frame to 1e-9; connection errors and algebraic
//! loops are reported before anything is stepped.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use fmu_zoh_quantiser::config::{Bits, IdealTag, ZohConfig};
use integration_tests::{binary_dir, fmu_dir, scratch};
use master::cosim::{Mode, System, SystemError};
use sampled_data::multirate::simulate_law;
use sampled_data::DVector;

/// Ideal converters and an unlimited law, packaged once.
fn ideal_fmus() -> (PathBuf, PathBuf, PathBuf) {
    static ONCE: std::sync::OnceLock<(PathBuf, PathBuf, PathBuf)> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = scratch("cosim-ideal");
        let q = binary_dir().join("libfmu_zoh_quantiser_export.so");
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
                packaging::package_quantiser(Some(&path), ZohConfig::adc(), None, &q, &dir)
                    .unwrap(),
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
        let path = dir.join("law.toml");
        std::fs::write(&path, law.to_toml()).unwrap();
        let c = packaging::package_controller(
            Some(&path),
            None,
            &binary_dir().join("libfmu_controller_export.so"),
            &dir,
        )
        .unwrap();
        (files[0].clone(), files[1].clone(), c)
    })
    .clone()
}

fn case_study(adc: &Path, dac: &Path, ctrl: &Path) -> System {
    let mut s = System::new();
    s.add("plant", &fmu_dir().join("Aircraft.fmu")).unwrap();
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
    let mut s = case_study(&adc, &dac, &ctrl);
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
    let follower = packaging::package_quantiser(
        Some(&path),
        ZohConfig::adc(),
        None,
        &binary_dir().join("libfmu_zoh_quantiser_export.so"),
        &dir,
    )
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
    let mut s = System::new();
    for (name, file) in [
        ("plant", "Aircraft.fmu"),
        ("adc", "ADC.fmu"),
        ("controller", "MultirateController.fmu"),
        ("dac", "DAC.fmu"),
    ] {
        s.add(name, &fmu_dir().join(file)).unwrap();
    }
    for (from, to) in master::ssp::case_study_connections() {
        s.connect(&from, &to).unwrap();
    }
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
        s.set("controller.eta_cmd", if k == 0 { 0.0 } else { 0.1 }, t)
            .unwrap();
        s.set("controller.thrust_cmd", 0.0, t).unwrap();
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
