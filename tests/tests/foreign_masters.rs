//! Our FMUs and closed systems under other masters: OSP libcosim (through
//! libcosimpy, from the test environment) and fmpy's `simulate_ssp`, each
//! against our own master on the same files.
//!
//! How each tool labels time: libcosim keeps integer nanoseconds and, after
//! the step that ends at `t`, observes the outputs read then (before the
//! connections carry them): exactly what our Jacobi master reads at `t`.
//! It propagates connected values in Initialization Mode, as our
//! `Initial::Propagated` does. fmpy's `simulate_ssp` stamps each row with
//! the step's start time and records the values after the step, and its
//! connections start from 0 (the first step runs on start values, our
//! `Initial::StartValues`). ecos (ecospy 0.7.2) needs the system library
//! libtbb, which the test environment does not have, so it is not a peer
//! here.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;

use integration_tests::{fmu_dir, run_python, scratch};
use master::cosim::{Initial, Mode, Recording, RunOptions, System, Value};

fn libcosim(args: &[&str], name: &str) -> BTreeMap<String, Vec<f64>> {
    let csv = scratch(&format!("libcosim-{name}")).join("out.csv");
    let mut all = vec![args[0], args[1], args[2], args[3], csv.to_str().unwrap()];
    all.extend_from_slice(&args[4..]);
    run_python("libcosim_run.py", &all);
    integration_tests::csv_columns(&csv)
}

/// Compares every column of `theirs` (rows at `theirs["time"]`) with ours
/// at the same times; returns the worst difference relative to each
/// column's largest magnitude (at least 1).
fn worst(theirs: &BTreeMap<String, Vec<f64>>, ours: &Recording, h: f64) -> (f64, String) {
    let times = &theirs["time"];
    let mut worst = (0.0, String::new());
    for (name, col) in theirs {
        if name == "time" {
            continue;
        }
        let k = ours
            .columns
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("we did not record {name}"));
        let scale = col.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (i, t) in times.iter().enumerate() {
            let row = &ours.rows[(t / h).round() as usize];
            assert!((row[0] - t).abs() < 1e-9, "time {t} vs {}", row[0]);
            let d = (row[k + 1] - col[i]).abs() / scale;
            if d > worst.0 {
                worst = (
                    d,
                    format!("{name} at t = {t}: ours {} theirs {}", row[k + 1], col[i]),
                );
            }
        }
    }
    worst
}

fn run(system: &mut System, stop: f64, h: f64, mode: Mode, initial: Initial) -> Recording {
    let opts = RunOptions {
        start: 0.0,
        stop,
        step: Some(h),
        interval: None,
        mode,
        record: Vec::new(),
        initial,
    };
    let mut rec = Recording::default();
    system.run(&opts, &mut |_, _| {}, &mut rec).unwrap();
    rec
}

#[test]
fn each_fmu_alone_under_libcosim_equals_our_importer() {
    let h = 0.0005;
    // Each FMU with constant inputs that make its outputs move: the plant
    // with an elevator step, the ADC and the controller with measurements,
    // the DAC with commands, the pilot on its own.
    let cases: [(&str, &[(&str, f64)]); 5] = [
        ("Aircraft", &[("eta", 0.1), ("thrust", 2.0)]),
        (
            "ADC",
            &[("u", 3.3), ("w", -41.7), ("q", 0.77), ("theta", -0.2)],
        ),
        ("DAC", &[("eta", 0.123), ("thrust", -4.56)]),
        (
            "MultirateController",
            &[("u", 1.5), ("q", 0.2), ("theta", 0.05), ("eta_cmd", 0.1)],
        ),
        ("PilotDoublet", &[]),
    ];
    for (model, inputs) in cases {
        let path = fmu_dir().join(format!("{model}.fmu"));
        let fmu = master::import::Fmu::open(&path).unwrap();
        let vr = |n: &str| integration_tests::vr(&fmu, n);
        let sets: Vec<String> = inputs
            .iter()
            .map(|(n, v)| format!("{}={v}", vr(n)))
            .collect();
        let mut args = vec!["fmu", path.to_str().unwrap(), "500000", "2.5"];
        args.extend(sets.iter().map(String::as_str));
        let theirs = libcosim(&args, model);
        assert_eq!(theirs["time"].len(), 5000, "{model}: libcosim ran 2.5 s");
        let mut s = System::new();
        s.add(model, &path).unwrap();
        for (n, v) in inputs {
            s.set_start(&format!("{model}.{n}"), Value::Real(*v))
                .unwrap();
        }
        let ours = run(&mut s, 2.5, h, Mode::Jacobi, Initial::Propagated);
        let (w, at) = worst(&theirs, &ours, h);
        eprintln!("libcosim, {model} alone: worst relative difference {w:e}");
        assert!(w < 1e-12, "{model}: {w:e} ({at})");
        // Something happened: an output is not zero (the plant and the
        // pilot also change over the run).
        let nonzero = theirs
            .iter()
            .any(|(n, c)| n != "time" && c.iter().any(|v| v.abs() > 1e-6));
        assert!(nonzero, "{model} gave only zeros");
        if matches!(model, "Aircraft" | "PilotDoublet") {
            let moved = theirs
                .iter()
                .any(|(n, c)| n != "time" && c.iter().any(|v| (v - c[0]).abs() > 1e-3));
            assert!(moved, "{model} did not move");
        }
    }
}

#[test]
fn the_closed_doublet_under_libcosim_equals_our_jacobi_to_10_s() {
    let ssp = fmu_dir().join("CaseStudyDoublet.ssp");
    let theirs = libcosim(&["ssp", ssp.to_str().unwrap(), "500000", "10"], "closed");
    assert_eq!(theirs["time"].len(), 20_000, "libcosim ran to 10 s");
    assert!((theirs["time"][19_999] - 10.0).abs() < 1e-12);
    let mut opened = master::ssp::open(&ssp).unwrap();
    let ours = run(
        &mut opened.system,
        10.0,
        0.0005,
        Mode::Jacobi,
        Initial::Propagated,
    );
    let (w, at) = worst(&theirs, &ours, 0.0005);
    eprintln!("libcosim, closed doublet: worst relative difference {w:e}");
    assert!(w < 1e-12, "{w:e} ({at})");
    // The doublet moved the aircraft, and the quantised loop held it.
    let q = &theirs["plant.q"];
    assert!(q.iter().any(|v| v.abs() > 0.05), "q responds");
    // The step system loads and runs too.
    let step = fmu_dir().join("CaseStudyStep.ssp");
    let theirs = libcosim(
        &["ssp", step.to_str().unwrap(), "500000", "1"],
        "closed-step",
    );
    let mut opened = master::ssp::open(&step).unwrap();
    let ours = run(
        &mut opened.system,
        1.0,
        0.0005,
        Mode::Jacobi,
        Initial::Propagated,
    );
    let (w, at) = worst(&theirs, &ours, 0.0005);
    assert!(w < 1e-12, "step: {w:e} ({at})");
}

#[test]
fn fmpy_simulate_ssp_on_the_closed_doublet_equals_our_jacobi_from_start_values() {
    let ssp = fmu_dir().join("CaseStudyDoublet.ssp");
    let csv = scratch("fmpy-closed").join("fmpy.csv");
    let (stop, h) = (3.0, 0.0005);
    run_python(
        "fmpy_ssp.py",
        &[
            ssp.to_str().unwrap(),
            &stop.to_string(),
            &h.to_string(),
            csv.to_str().unwrap(),
            "closed",
        ],
    );
    let mut theirs = integration_tests::csv_columns(&csv);
    // fmpy's row at t holds the values after the step from t: ours at t + h.
    for t in theirs.get_mut("time").unwrap() {
        *t += h;
    }
    let n = theirs["time"].len();
    assert!(n >= 5999, "fmpy ran {n} steps");
    let mut opened = master::ssp::open(&ssp).unwrap();
    let ours = run(
        &mut opened.system,
        stop + h,
        h,
        Mode::Jacobi,
        Initial::StartValues,
    );
    let (w, at) = worst(&theirs, &ours, h);
    eprintln!("fmpy simulate_ssp, closed doublet: worst relative difference {w:e}");
    assert!(w < 1e-12, "{w:e} ({at})");
    assert!(
        theirs["plant.q"].iter().any(|v| v.abs() > 0.05),
        "q responds"
    );
}
