//! FMI 3.0 Co-Simulation with Event Mode and early return in the
//! importer, on a C fixture written here against the fmpy wheel's FMI 3.0
//! headers (`fixtures/events3`: a level that rises at rate r and falls
//! back by one each time it reaches one, an event that takes two updates).
//!
//! - `dfc simulate` instantiates it with event mode and early return
//!   (it declares both), stops at each event inside a step, iterates the
//!   updates and goes on: every communication point equals fmpy's own
//!   loop with `use_event_mode` and `early_return_allowed`, bit for bit,
//!   and the events fall where the equations put them (t = k / r);
//! - without event mode (fmpy's default) the FMU handles its events
//!   itself and the points agree to rounding;
//! - a request to terminate from an update ends the run normally at the
//!   event; an iteration that does not converge is an error naming the
//!   function and the time.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use integration_tests::{csv_records, dfc, fmi3_fixture, run_python, scratch};

fn events3() -> PathBuf {
    fmi3_fixture("events3", "Events3")
}

fn run_dfc(out: &Path, extra: &[&str]) -> (bool, String) {
    let fmu = events3();
    let mut args = vec![
        "simulate",
        fmu.to_str().unwrap(),
        "--stop",
        "10",
        "--step",
        "0.25",
        "--output",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (ok, _, err) = dfc(&args);
    (ok, err)
}

fn run_fmpy(out: &Path, event_mode: bool, early: bool) -> usize {
    let fmu = events3();
    let text = run_python(
        "fmi3_events.py",
        &[
            fmu.to_str().unwrap(),
            out.to_str().unwrap(),
            "10",
            "0.25",
            if event_mode { "1" } else { "0" },
            if early { "1" } else { "0" },
        ],
    );
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1, "fmpy's validation found problems:\n{text}");
    lines[0].strip_prefix("events ").unwrap().parse().unwrap()
}

#[test]
fn events_inside_steps_are_handled_in_event_mode_as_fmpy_handles_them() {
    let dir = scratch("fmi3-events");
    let ours = dir.join("ours.csv");
    let (ok, err) = run_dfc(&ours, &[]);
    assert!(ok, "{err}");
    let theirs = dir.join("fmpy.csv");
    // fmpy records the instants of the events inside steps besides the
    // points, before and after each: t = 1 / 0.3 and 2 / 0.3 (the third
    // falls at the last point).
    assert_eq!(run_fmpy(&theirs, true, true), 4);
    let (a, b) = (csv_records(&ours), csv_records(&theirs));
    assert_eq!(a[0], b[0]);
    assert_eq!(a.len(), 42, "the header and 41 points");
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b).skip(1) {
        for (c, (p, q)) in x.iter().zip(y).enumerate() {
            let (p, q): (f64, f64) = (p.parse().unwrap(), q.parse().unwrap());
            assert_eq!(p.to_bits(), q.to_bits(), "t = {}: {}", x[0], a[0][c]);
        }
    }
    // The equations: events at t = k / r, r = 0.3, each handled here
    // after an early return.
    let col = |name: &str| {
        a[0].iter()
            .position(|h| h == &format!("Events3.{name}"))
            .unwrap()
    };
    let last = &a[a.len() - 1];
    assert_eq!(last[0], "10.0");
    // The third event falls at the last point, t = 10, which the last
    // step reaches without passing: two events, both handled here after
    // an early return.
    assert_eq!(last[col("count")], "2.0");
    assert_eq!(last[col("by_master")], "2.0");
    assert_eq!(last[col("early")], "2.0");
    let t_last: f64 = last[col("last")].parse().unwrap();
    assert!((t_last - 2.0 / 0.3).abs() < 1e-12, "{t_last}");
    for row in &a[1..] {
        let t: f64 = row[0].parse().unwrap();
        let count: f64 = row[col("count")].parse().unwrap();
        let x: f64 = row[col("x")].parse().unwrap();
        // Away from an event's instant, the count is floor(r t) and x
        // the rest.
        let rt = 0.3 * t;
        if (rt - rt.round()).abs() > 1e-9 {
            assert_eq!(count, rt.floor(), "t = {t}");
            assert!((x - (rt - rt.floor())).abs() < 1e-12, "t = {t}: x = {x}");
        }
    }

    // Without event mode the FMU handles the events itself: the same
    // points to rounding, none handled by the importer.
    let internal = dir.join("internal.csv");
    assert_eq!(run_fmpy(&internal, false, false), 0);
    let c = csv_records(&internal);
    for (x, y) in a.iter().zip(&c).skip(1) {
        for name in ["x", "count", "last"] {
            let (p, q): (f64, f64) = (x[col(name)].parse().unwrap(), y[col(name)].parse().unwrap());
            assert!(
                (p - q).abs() < 1e-12,
                "t = {}: {name} {p} against {q}",
                x[0]
            );
        }
        assert_eq!(y[col("by_master")], "0.0");
    }
}

#[test]
fn a_request_to_terminate_ends_the_run_at_the_event_and_an_endless_iteration_is_an_error() {
    let dir = scratch("fmi3-events-stop");
    let out = dir.join("stop.csv");
    let (ok, err) = run_dfc(&out, &["--set", "max_count=2"]);
    assert!(ok, "{err}");
    let rows = csv_records(&out);
    let last = rows.last().unwrap();
    // The second event, at t = 2 / 0.3 = 6.67, asks to stop: the run ends
    // with the point before it, normally.
    assert_eq!(last[0], "6.5", "{rows:?}");
    assert!(
        err.contains("note: component 'Events3' asked to terminate at t = 6.5 (fmi3DoStep, or an event it reported, set terminateSimulation): the run ends there"),
        "{err}"
    );

    let (ok, err) = run_dfc(&dir.join("endless.csv"), &["--set", "endless=true"]);
    assert!(!ok);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(
        lines[0],
        "error: component 'Events3' at t = 3.25: fmi3UpdateDiscreteStates returned fmi3Error: fmi3UpdateDiscreteStates asked for another update 1000 times at t = 3.33333333333: the event iteration does not converge"
    );
    assert!(
        lines[1].starts_with("the rows recorded up to the failure are in "),
        "{err}"
    );
}
