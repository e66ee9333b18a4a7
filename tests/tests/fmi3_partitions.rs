//! The multirate law's rate groups as FMI 3.0 Scheduled Execution
//! partitions, checked by a third party: fmpy's FMU3ScheduledExecution,
//! driven as a scheduler would (`tests/python/our_partitions.py`: the
//! frame's inputs set, each ticking clock's partition activated in
//! priority order, the outputs read), gives at every communication point
//! the outputs of `dfc simulate --scheduled`, and of the clocked and the
//! FMI 2.0 runs, on the same input table, bit for bit; each activation
//! the standard forbids is refused naming the clock and the times, and
//! the instance takes the right call after it.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{csv_records, dfc, fmu_binaries, fmu_dir, run_python, scratch};

/// `dfc simulate` of `fmu` on the table, 0.5 ms steps to 0.3 s, with
/// `extra` arguments: the rows of the CSV (written to `tag.csv`).
fn dfc_rows(
    tag: &str,
    fmu: &std::path::Path,
    table: &std::path::Path,
    extra: &[&str],
) -> Vec<Vec<f64>> {
    let out = scratch("fmi3-partitions-dfc").join(format!("{tag}.csv"));
    let mut args = vec![
        "simulate",
        fmu.to_str().unwrap(),
        "--step",
        "0.0005",
        "--stop",
        "0.3",
        "--input",
        table.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    let (ok, _, err) = dfc(&args);
    assert!(ok, "{extra:?}: {err}");
    let records = csv_records(&out);
    assert_eq!(
        records[0],
        [
            "time",
            "MultirateController.eta",
            "MultirateController.thrust"
        ]
    );
    records[1..]
        .iter()
        .map(|r| r.iter().map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn fmpy_scheduling_the_partitions_equals_our_scheduled_clocked_and_fmi2_runs() {
    let dir = scratch("fmi3-partitions");
    let table = dir.join("inputs.csv");
    let v3 = fmu_dir().join("fmi3/MultirateController.fmu");
    let out = run_python(
        "our_partitions.py",
        &[
            v3.to_str().unwrap(),
            "0.0005",
            "0.3",
            "0.0125",
            "5",
            table.to_str().unwrap(),
            fmu_dir().join("fmi3/ADC.fmu").to_str().unwrap(),
        ],
    );
    let mut theirs: Vec<Vec<f64>> = Vec::new();
    let mut rest = Vec::new();
    for line in out.lines() {
        let fields: Vec<&str> = line.split('\t').collect();
        if fields[0] == "row" {
            theirs.push(fields[1..].iter().map(|v| v.parse().unwrap()).collect());
        } else {
            rest.push(line.to_string());
        }
    }
    assert_eq!(theirs.len(), 601);
    // The law's outputs move (the inputs change every frame).
    let distinct: std::collections::BTreeSet<u64> = theirs.iter().map(|r| r[1].to_bits()).collect();
    assert!(
        distinct.len() >= 20,
        "{} distinct elevator values",
        distinct.len()
    );
    let fast = "stability_augmentation.clock";
    assert_eq!(
        rest,
        [
            format!("refused\toff_tick\tfmi3ActivateModelPartition: the activation time t = 0.0005 s is not a tick of the clock '{fast}' (every 0.0125 s from 0 s)"),
            "refused\tslow_off_tick\tfmi3ActivateModelPartition: the activation time t = 0.0125 s is not a tick of the clock 'decoupling.clock' (every 0.05 s from 0 s)".to_string(),
            "refused\tunknown_clock\tfmi3ActivateModelPartition: unknown value reference 12345 for a Clock variable".to_string(),
            format!("refused\tout_of_order\tfmi3ActivateModelPartition: the clock '{fast}' is activated at t = 0.0125 s, before the last activation at t = 0.025 s: partitions are activated in time order"),
            format!("refused\ttwice\tfmi3ActivateModelPartition: the clock '{fast}' was activated at t = 0 s already"),
            "refused\tset_clock\tfmi3SetClock: in Scheduled Execution a clock is not set: its partition is run by fmi3ActivateModelPartition".to_string(),
            // A converter's clocks are no partitions.
            "refused\tnot_scheduled\tfmi3InstantiateScheduledExecution: Scheduled Execution is not supported: this FMU declares no Scheduled Execution".to_string(),
        ]
    );
    let scheduled = dfc_rows("scheduled", &v3, &table, &["--scheduled"]);
    let clocked = dfc_rows("clocked", &v3, &table, &[]);
    let v2 = dfc_rows(
        "v2",
        &fmu_dir().join("MultirateController.fmu"),
        &table,
        &[],
    );
    for (how, ours) in [
        ("scheduled", scheduled),
        ("clocked", clocked),
        ("FMI 2.0", v2),
    ] {
        assert_eq!(ours.len(), theirs.len(), "{how}");
        for (a, b) in ours.iter().zip(&theirs) {
            let (a, b): (Vec<u64>, Vec<u64>) = (
                a.iter().map(|v| v.to_bits()).collect(),
                b.iter().map(|v| v.to_bits()).collect(),
            );
            assert!(a == b, "{how}: {a:?} against fmpy's {b:?}");
        }
    }
}

#[test]
fn a_law_scheduled_execution_cannot_advance_is_refused_at_instantiation() {
    use fmu_controller::config::ControllerConfig;
    let dir = scratch("fmi3-partitions-delay");
    // Groups every 2 and 4 frames, the faster with one frame of delay:
    // between their ticks nothing would advance the delay.
    let mut c = ControllerConfig {
        name: "DelayedLaw".to_string(),
        ..ControllerConfig::default()
    };
    c.groups[0].multiple = Some(2);
    c.groups[0].delay = 1;
    let cfg = dir.join("law.toml");
    std::fs::write(&cfg, c.to_toml()).unwrap();
    let fmu = packaging::package_as(
        packaging::Standard::Fmi3,
        Some(&cfg),
        ControllerConfig::default(),
        None,
        &fmu_binaries().of(packaging::Export::Controller),
        &dir,
    )
    .unwrap();
    let (ok, _, err) = dfc(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--scheduled",
        "--stop",
        "0.1",
        "--output",
        dir.join("out.csv").to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("fmi3InstantiateScheduledExecution: Scheduled Execution is not supported: the rate group 'stability_augmentation' has a computational delay, and no group runs every base frame: Scheduled Execution activates partitions at their ticks only, so nothing would advance the delay between them"),
        "{err}"
    );
    // The same law runs clocked in Co-Simulation.
    let (ok, _, err) = dfc(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--stop",
        "0.1",
        "--output",
        dir.join("cs.csv").to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
}

#[test]
fn dfc_info_says_the_law_provides_scheduled_execution_and_its_periods_as_written() {
    let info = |p: &std::path::Path| {
        let (ok, out, err) = dfc(&["info", p.to_str().unwrap()]);
        assert!(ok, "{err}");
        out
    };
    let v3 = info(&fmu_dir().join("fmi3/MultirateController.fmu"));
    assert!(
        v3.contains("Scheduled Execution: also provided (each input clock a model partition: dfc simulate --scheduled)\n"),
        "{v3}"
    );
    // The configured base period, not 12 500 ticks times 1 us.
    assert!(v3.contains("samples every 0.0125 s from 0 s\n"), "{v3}");
    assert!(
        v3.contains("clock 'decoupling.clock' (input constant, value reference 1342177281): ticks every 0.05 s from 0 s, priority 1\n"),
        "{v3}"
    );
    let v2 = info(&fmu_dir().join("MultirateController.fmu"));
    assert!(!v2.contains("Scheduled Execution"), "{v2}");
    assert!(!v3.contains("0.012499999999999999"), "{v3}");
}
