//! FMI 3.0 clocks on an FMU the project did not build: a C fixture
//! written here against the fmpy wheel's FMI 3.0 headers
//! (`fixtures/clocks3`: a periodic input clock `tick` every 0.1 s that
//! clocks an input u and a sum of it, and an output clock `full` that
//! ticks once the sum reaches a threshold).
//!
//! - fmpy validates it, and fmpy's FMU3Slave driven by hand in Event
//!   Mode (`tests/python/fmi3_clocks.py`) runs it as its equations say:
//!   the sum of the inputs set at the ticks, a tick count, `full` at the
//!   first tick where the sum reaches the threshold;
//! - the fixture refuses what an importer must not do, with its reason:
//!   setting a clocked input between ticks, stepping past a tick,
//!   activating the clock off its tick, running without event mode;
//! - `dfc simulate` runs it (the importer's adapter activates the input
//!   clock at each tick, sets the tick's inputs, updates, reads the
//!   output clock) and every communication point equals fmpy's run bit
//!   for bit; a step off the ticks, and clocks this master cannot run
//!   (aperiodic input clocks, countdown output clocks, a periodic clock
//!   without an interval, no event mode), are refused before the run
//!   with the reason; `dfc info` lists both clocks.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use integration_tests::{csv_records, dfc, fmi3_fixture, run_python, scratch, write_zip};

fn clocks3() -> PathBuf {
    fmi3_fixture("clocks3", "Clocks3")
}

/// A row of fmpy's run: time, sum, ticks, whether `full` ticked, full_at.
type Row = (f64, f64, i32, bool, f64);

fn fmpy_run(stop: &str, step: &str, inputs: &[&str]) -> (Vec<String>, Vec<Row>, Vec<String>) {
    let fmu = clocks3();
    let mut args = vec![fmu.to_str().unwrap(), stop, step];
    args.extend_from_slice(inputs);
    let out = run_python("fmi3_clocks.py", &args);
    let (mut problems, mut rows, mut refusals) = (Vec::new(), Vec::new(), Vec::new());
    for line in out.lines() {
        let f: Vec<&str> = line.split('\t').collect();
        match f[0] {
            "row" => rows.push((
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
                f[4] == "1",
                f[5].parse().unwrap(),
            )),
            "refused" | "accepted" => refusals.push(f[1..].join(": ")),
            _ => problems.push(line.to_string()),
        }
    }
    (problems, rows, refusals)
}

#[test]
fn fmpy_runs_the_clocked_fixture_as_its_equations_say() {
    // u takes 0.25, 0.5, 0.125 in turn at the ticks (0, 0.1, 0.2, ...).
    let inputs = [0.25, 0.5, 0.125];
    let (problems, rows, _) = fmpy_run("1", "0.05", &["0.25", "0.5", "0.125"]);
    assert_eq!(problems, Vec::<String>::new());
    assert_eq!(rows.len(), 21);
    let mut sum = 0.0;
    let mut ticks = 0;
    let mut full_at = 0.0;
    for (i, &(t, s, n, full, at)) in rows.iter().enumerate() {
        assert_eq!(t, i as f64 * 0.05);
        // A tick at every other point: the sum takes the tick's input
        // there and holds it until the next.
        let mut fired = false;
        if i % 2 == 0 {
            let was = sum;
            sum += inputs[ticks % inputs.len()];
            ticks += 1;
            if was < 1.0 && sum >= 1.0 {
                fired = true;
                full_at = t;
            }
        }
        assert_eq!(
            (s, n, full, at),
            (sum, ticks as i32, fired, full_at),
            "at t = {t}"
        );
    }
    // The sum reaches 1 at the fourth tick (0.25 + 0.5 + 0.125 = 0.875,
    // then 1.125), at t = 3 x 0.1, and `full` ticks once.
    assert_eq!(full_at, 3.0 * 0.1);
    assert_eq!(rows.iter().filter(|r| r.3).count(), 1);
}

#[test]
fn the_clocked_fixture_refuses_what_an_importer_must_not_do() {
    let (_, _, refusals) = fmpy_run("0.1", "0.05", &["1"]);
    assert_eq!(
        refusals,
        [
            "set_u_between_ticks: fmi3SetFloat64: 'u' is clocked by 'tick', which is not active",
            "step_past_a_tick: fmi3DoStep from t = 0 to 0.14999999999999999 passes the tick of 'tick' at 0.10000000000000001: the importer must stop there and activate it",
            "clock_off_its_tick: fmi3SetClock: 'tick' activated at t = 0.050000000000000003, which is not its tick (the next is at 0.10000000000000001)",
            "no_event_mode: Clocks3 has clocks, which are activated in Event Mode: instantiate it with eventModeUsed",
        ]
    );
}

/// The input table that holds u at `inputs[j % 3]` around the j-th tick
/// (it jumps halfway between ticks), as the fmpy run sets it at the ticks.
fn input_table(dir: &std::path::Path) -> PathBuf {
    let inputs = [0.25, 0.5, 0.125];
    let mut text = format!("time,u\n0,{:?}\n", inputs[0]);
    for j in 1..12 {
        let m = j as f64 * 0.1 - 0.05;
        text.push_str(&format!(
            "{m:?},{:?}\n{m:?},{:?}\n",
            inputs[(j - 1) % 3],
            inputs[j % 3]
        ));
    }
    text.push_str(&format!("1.2,{:?}\n", inputs[11 % 3]));
    let path = dir.join("u.csv");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn dfc_runs_the_clocked_fixture_as_fmpy_does_bit_for_bit() {
    let dir = scratch("fmi3-clocks-run");
    let fmu = clocks3();
    let out = dir.join("dfc.csv");
    let table = input_table(&dir);
    let (ok, _, err) = dfc(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--stop",
        "1",
        "--step",
        "0.05",
        "--input",
        table.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let records = csv_records(&out);
    assert_eq!(
        records[0],
        ["time", "Clocks3.sum", "Clocks3.ticks", "Clocks3.full_at"]
    );
    let ours: Vec<Vec<f64>> = records[1..]
        .iter()
        .map(|r| r.iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let (problems, theirs, _) = fmpy_run("1", "0.05", &["0.25", "0.5", "0.125"]);
    assert_eq!(problems, Vec::<String>::new());
    assert_eq!(ours.len(), theirs.len());
    for (row, &(t, sum, ticks, _, full_at)) in ours.iter().zip(&theirs) {
        assert_eq!(row[..], [t, sum, ticks as f64, full_at], "at t = {t}");
    }
    // Without --step, the step is the largest that holds every tick and
    // the FMU's default step (0.05 s): the same run.
    let again = dir.join("default.csv");
    let (ok, _, err) = dfc(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--stop",
        "1",
        "--input",
        table.to_str().unwrap(),
        "--output",
        again.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_eq!(csv_records(&again), records);
}

#[test]
fn a_step_off_the_ticks_or_a_clock_the_master_cannot_run_is_refused_before_the_run() {
    let fmu = clocks3();
    let path = fmu.to_str().unwrap();
    let (ok, _, err) = dfc(&["simulate", path, "--stop", "1", "--step", "0.03"]);
    assert!(!ok);
    assert_eq!(
        err,
        "error: communication grid: the step 0.03 s does not divide the interval 0.1 s of the clock 'tick' of component 'Clocks3'; use 0.1 s divided by a whole number\n"
    );
    // Descriptions this master refuses, each in an archive of its own
    // (refused before any binary is looked for).
    let dir = scratch("fmi3-clocks-refused");
    let xml = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("fixtures/clocks3/modelDescription.xml"),
    )
    .unwrap();
    let cases = [
        (
            "NoEventMode",
            xml.replace("hasEventMode=\"true\"", ""),
            "the clock 'tick' needs Co-Simulation with Event Mode (hasEventMode), which the FMU does not declare: a clock is activated in Event Mode",
        ),
        (
            "TriggeredInput",
            xml.replace(
                "intervalVariability=\"constant\"\n      intervalDecimal=\"0.1\"",
                "intervalVariability=\"triggered\"",
            ),
            "the triggered input clock 'tick' is not supported: its ticks are the importer's to choose, and this master has no rule for them",
        ),
        (
            "FixedNoInterval",
            xml.replace(
                "intervalVariability=\"constant\"\n      intervalDecimal=\"0.1\"",
                "intervalVariability=\"fixed\"",
            ),
            "the fixed input clock 'tick' gives no interval in the description, and this master does not set clock intervals",
        ),
        (
            "Countdown",
            xml.replace(
                "causality=\"output\" intervalVariability=\"triggered\"",
                "causality=\"output\" intervalVariability=\"countdown\"",
            ),
            "the countdown output clock 'full' is not supported: this master reads triggered output clocks only",
        ),
    ];
    for (name, text, what) in cases {
        assert_ne!(text, xml, "{name}: the case changes the description");
        let bad = dir.join(format!("{name}.fmu"));
        write_zip(&bad, &[("modelDescription.xml", text.into_bytes())]);
        let bad = bad.to_str().unwrap();
        let (ok, _, err) = dfc(&["simulate", bad, "--stop", "1"]);
        assert!(!ok, "{name}");
        assert_eq!(
            err,
            format!("error: component '{name}': {bad}: {what}\n"),
            "{name}"
        );
    }
}

#[test]
fn dfc_describes_the_clocked_fixture_with_its_clocks() {
    let fmu = clocks3();
    let path = fmu.to_str().unwrap();
    let (ok, out, err) = dfc(&["info", path]);
    assert!(ok, "{err}");
    let clocks: Vec<&str> = out.lines().filter(|l| l.starts_with("clock ")).collect();
    assert_eq!(
        clocks,
        [
            "clock 'tick' (input constant, value reference 1): ticks every 0.1 s from 0 s, priority 0",
            "clock 'full' (output triggered, value reference 5): aperiodic",
        ]
    );
    let (ok, out, err) = dfc(&["info", "--check", path]);
    assert!(ok, "{err}");
    assert_eq!(out, format!("{path}: 0 errors, 0 warnings\n"));
}
