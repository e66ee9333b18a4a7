//! The master on the hand-written C lag of `fixtures/lag` when something
//! fails: a warning is collected and an error stops the run with the FMU's
//! own log lines while the rows before it stay on disk; every importer
//! error has its message here, as do the connection and input errors that
//! come before any step, a status outside the enum, fmi2Fatal, and a
//! non-finite output. The runs that succeed are in `foreign_fmu.rs`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{
    compile_lag, lag_archive, lag_description, lag_fmu, lag_step_response, run_options, scratch,
};
use master::cosim::{CsvSink, Mode, Recording, System, SystemError, Value};
use master::import::Fmu;
use std::path::Path;

#[test]
fn a_warning_is_collected_and_an_error_stops_the_run_with_the_rows_flushed() {
    let mut s = System::new();
    s.add("lag", &lag_fmu()).unwrap();
    s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
    s.set_start("lag.warnAt", Value::Real(0.305)).unwrap();
    let mut rec = Recording::default();
    s.run(
        &run_options(0.4, 0.01, Mode::GaussSeidel, &[]),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    let t = 30.0 * 0.01;
    assert_eq!(
        rec.warnings,
        [format!(
            "component 'lag' at t = {t}: warning: passed warnAt = 0.305 at t = 0.31"
        )]
    );
    assert_eq!(rec.rows.len(), 41, "a warning does not stop the run");

    let dir = scratch("lag-failure");
    let csv = dir.join("out.csv");
    let mut s = System::new();
    s.add("lag", &lag_fmu()).unwrap();
    s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
    s.set_start("lag.failAt", Value::Real(0.505)).unwrap();
    let mut sink = CsvSink::create(&csv).unwrap();
    let e = s
        .run(
            &run_options(1.0, 0.01, Mode::GaussSeidel, &[]),
            &mut |_, _| {},
            &mut sink,
        )
        .unwrap_err();
    let t = 50.0 * 0.01;
    assert_eq!(
        e.to_string(),
        format!("component 'lag' at t = {t}: fmi2DoStep returned fmi2Error: step from t = 0.5: the lag was told to fail after t = 0.505")
    );
    let SystemError::Call {
        component, source, ..
    } = &e
    else {
        panic!("{e:?}")
    };
    assert_eq!(component, "lag");
    assert_eq!(source.status, fmi2::types::fmi2Status::fmi2Error);
    // Every row up to the failure is on disk, the failing instant included.
    drop(sink);
    let rows = master::table::read_csv(&csv).unwrap().rows;
    assert_eq!(rows.len(), 51);
    assert_eq!(rows.last().unwrap()[0], t);
    assert!((rows[50][1] - lag_step_response(t)).abs() < 1e-13);
}

#[test]
fn every_importer_error_names_the_file_and_the_cause() {
    let dir = scratch("import-errors");
    let so = std::fs::read(compile_lag(&dir, "Lag", &[])).unwrap();
    let xml = lag_description();
    let open = |name: &str, description: Option<&str>, binary: Option<Vec<u8>>| {
        let p = dir.join(name);
        match description {
            Some(d) => lag_archive(&p, d, binary),
            None => integration_tests::write_zip(
                &p,
                &[("binaries/linux64/Lag.so", binary.unwrap_or_default())],
            ),
        }
        (
            p.display().to_string(),
            Fmu::open(&p).err().map(|e| e.to_string()),
        )
    };

    let not_zip = dir.join("text.fmu");
    std::fs::write(&not_zip, "not a zip").unwrap();
    let e = Fmu::open(&not_zip).err().unwrap().to_string();
    let prefix = format!("{}: not an FMU (not a zip archive: ", not_zip.display());
    assert!(e.starts_with(&prefix), "{e}");

    let (p, e) = open("nodesc.fmu", None, Some(so.clone()));
    assert_eq!(
        e.unwrap(),
        format!("{p}: no modelDescription.xml in the archive")
    );

    let bad = xml.replace("causality=\"input\"", "causality=\"sideways\"");
    let line = bad.lines().position(|l| l.contains("sideways")).unwrap() + 1;
    let (p, e) = open("badxml.fmu", Some(&bad), Some(so.clone()));
    assert_eq!(
        e.unwrap(),
        format!("{p}: modelDescription.xml, line {line}, column 5: unknown causality 'sideways'")
    );

    let (p, e) = open("nobinary.fmu", Some(&xml), None);
    assert_eq!(
        e.unwrap(),
        format!(
            "{p}: no binary for this platform (linux64): binaries/linux64/Lag.so is missing from the archive (it carries no binaries at all)"
        )
    );

    // A binary that is not one: the platform and its place in the archive
    // are named, then the loader's reason.
    let (p, e) = open("broken.fmu", Some(&xml), Some(b"not an ELF file".to_vec()));
    let e = e.unwrap();
    assert!(
        e.starts_with(&format!(
            "{p}: cannot load its linux64 binary binaries/linux64/Lag.so: "
        )),
        "{e}"
    );

    let without = std::fs::read(compile_lag(&dir, "NoStep", &["LAG_OMIT_DOSTEP"])).unwrap();
    let (p, e) = open("nostep.fmu", Some(&xml), Some(without));
    assert_eq!(
        e.unwrap(),
        format!("{p}: the binary does not export fmi2DoStep")
    );

    let me_only = xml
        .lines()
        .filter(|l| !l.contains("<CoSimulation"))
        .collect::<Vec<_>>()
        .join("\n");
    // An FMU that declares only Model Exchange opens (the master's ME
    // runner integrates it), and a Co-Simulation instance of it is
    // refused by name, before the FMU is called.
    let (p, e) = open("meonly.fmu", Some(&me_only), Some(so.clone()));
    assert_eq!(e, None);
    let fmu = Fmu::open(Path::new(&p)).unwrap();
    assert_eq!(
        fmu.instantiate("cs", false).err().unwrap().to_string(),
        format!("{p}: the FMU provides only Model Exchange, not Co-Simulation")
    );
    assert!(fmu.instantiate_model_exchange("me", false).is_ok());
    let neither = me_only
        .lines()
        .filter(|l| !l.contains("<ModelExchange"))
        .collect::<Vec<_>>()
        .join("\n");
    let (p, e) = open("neither.fmu", Some(&neither), Some(so.clone()));
    assert_eq!(
        e.unwrap(),
        format!("{p}: modelDescription.xml breaks FMI 2.0: the description has neither <CoSimulation> nor <ModelExchange>")
    );

    // A description whose GUID is not the binary's: the FMU refuses to
    // instantiate and says why; the master passes its words on.
    let other = xml.replace(
        "{6a1f3c52-1d2e-4f7b-9a8c-0c5e2b7d9f10}",
        "{00000000-0000-0000-0000-000000000000}",
    );
    let (p, e) = open("guid.fmu", Some(&other), Some(so));
    assert!(e.is_none(), "opening reads, it does not instantiate");
    let fmu = Fmu::open(std::path::Path::new(&p)).unwrap();
    let e = fmu.instantiate("lag", false).err().unwrap().to_string();
    assert_eq!(
        e,
        format!("{p}: fmi2Instantiate failed: GUID {{00000000-0000-0000-0000-000000000000}} does not match this binary's {{6a1f3c52-1d2e-4f7b-9a8c-0c5e2b7d9f10}}")
    );
    let mut s = System::new();
    let e = s
        .add("lag", std::path::Path::new(&p))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("component 'lag': {p}: fmi2Instantiate failed")),
        "{e}"
    );
    assert!(
        s.components().is_empty(),
        "a failed add leaves the system as it was"
    );
}

#[test]
fn connection_and_input_errors_come_before_any_step() {
    let mut s = System::new();
    s.add("a", &lag_fmu()).unwrap();
    s.add("b", &lag_fmu()).unwrap();
    let msg = |e: SystemError| e.to_string();
    assert_eq!(
        msg(s.connect("a.stepCount", "b.signalIn").unwrap_err()),
        "connection a.stepCount -> b.signalIn: type mismatch: 'a.stepCount' is Integer, 'b.signalIn' is Real"
    );
    assert_eq!(
        msg(s.connect("a.signalOut", "b.signalOt").unwrap_err()),
        "connection a.signalOut -> b.signalOt: component 'b' has no variable 'signalOt' (nearest: 'signalOut', 'signalIn', 'countOut')"
    );
    s.connect("a.signalOut", "b.signalIn").unwrap();
    assert_eq!(
        msg(s.add_input("cmd", &["b.signalIn"]).unwrap_err()),
        "connection cmd -> b.signalIn: the input 'b.signalIn' is already connected (from 'a.signalOut')"
    );
    assert_eq!(
        msg(s.set_start("b.signalIn", Value::Real(1.0)).unwrap_err()),
        "b.signalIn: is an input already connected (from 'a.signalOut'); a value set now would be overwritten"
    );
    assert_eq!(
        msg(s
            .set_start("a.timeConstant", Value::Integer(2))
            .unwrap_err()),
        "a.timeConstant: is Real; the value given is an Integer (2)"
    );
    assert_eq!(
        msg(s.set_start("a.signalOut", Value::Real(2.0)).unwrap_err()),
        "a.signalOut: has causality output; only parameters and inputs can be set"
    );

    // An input without a start value that nothing feeds.
    let dir = scratch("unfed");
    let no_start = lag_description().replacen("<Real start=\"0\"/>", "<Real/>", 1);
    let p = dir.join("NoStart.fmu");
    let so = std::fs::read(compile_lag(&dir, "Lag", &[])).unwrap();
    lag_archive(&p, &no_start, Some(so));
    let mut s = System::new();
    s.add("lag", &p).unwrap();
    let mut rec = Recording::default();
    let e = s
        .run(
            &run_options(0.1, 0.01, Mode::GaussSeidel, &[]),
            &mut |_, _| {},
            &mut rec,
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "input 'lag.signalIn' is not connected, not set and has no start value"
    );
    assert!(rec.rows.is_empty());
    // Given a value, the same system runs.
    s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
    s.run(
        &run_options(0.1, 0.01, Mode::GaussSeidel, &[]),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    assert_eq!(rec.rows.len(), 11);
}

#[test]
fn a_status_outside_the_enum_is_an_error_not_undefined_behaviour() {
    let fmu_path = integration_tests::lag_variant("bad-status", &["LAG_BAD_STATUS"], None);
    let mut s = System::new();
    s.add("lag", &fmu_path).unwrap();
    let mut rec = Recording::default();
    let e = s
        .run(
            &run_options(1.0, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
            &mut |_, _| {},
            &mut rec,
        )
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "component 'lag' at t = 0: fmi2DoStep returned out-of-range status 7"
    );
    assert_eq!(rec.rows.len(), 1, "the row before the failing step is kept");
}

#[test]
fn printf_style_messages_are_kept_as_far_as_they_can_be_read() {
    let fmu = Fmu::open(&lag_fmu()).unwrap();
    let mut i = integration_tests::started(&fmu, "x");
    i.take_log();
    i.reset().unwrap();
    let log: Vec<String> = i.take_log().into_iter().map(|l| l.message).collect();
    assert_eq!(
        log,
        [
            "reset: 100% done",
            "reset number %d [printf arguments not expanded]"
        ]
    );
}

#[test]
fn a_failed_run_terminates_every_instance_but_the_failed_one() {
    // b fails at 0.5 s; a is terminated before the error returns, b, which
    // returned fmi2Error, is not (FMI 2.0 then allows only fmi2Reset and
    // fmi2FreeInstance); a reset clears that.
    let (mut s, e) = failing_pair(&lag_fmu());
    assert!(e.to_string().starts_with("component 'b' at t = 0.5"), "{e}");
    for (c, terminated) in [("a", true), ("b", false)] {
        let log: Vec<String> = s.log_of(c).into_iter().map(|l| l.message).collect();
        assert_eq!(
            log.contains(&"fmi2Terminate".to_string()),
            terminated,
            "{c}: {log:?}"
        );
    }
    // The system runs again after a reset (b's error is cleared), to the
    // same failure, and again terminates only a.
    let mark = s.start_mark();
    s.reset(mark).unwrap();
    s.set_start("b.failAt", Value::Real(0.505)).unwrap();
    let e = run_to_failure(&mut s);
    assert!(e.to_string().starts_with("component 'b' at t = 0.5"), "{e}");
}

/// Two instances of `fmu` (a Lag), a feeding b, b told to fail at 0.505
/// s, run to 1 s: the system and the run's error.
fn failing_pair(fmu: &Path) -> (System, SystemError) {
    let mut s = System::new();
    s.add("a", fmu).unwrap();
    s.add("b", fmu).unwrap();
    s.connect("a.signalOut", "b.signalIn").unwrap();
    s.set_start("b.failAt", Value::Real(0.505)).unwrap();
    let e = run_to_failure(&mut s);
    (s, e)
}

/// Runs `s` to 1 s at 10 ms, which must fail: the error.
fn run_to_failure(s: &mut System) -> SystemError {
    s.run(
        &run_options(1.0, 0.01, Mode::GaussSeidel, &[]),
        &mut |_, _| {},
        &mut Recording::default(),
    )
    .unwrap_err()
}

#[test]
fn after_fmi2fatal_no_instance_of_the_fmu_is_called_again() {
    // b returns fmi2Fatal at 0.5 s: FMI 2.0 says every instance of the FMU
    // is then corrupted, so a (the same FMU) is not terminated either,
    // a reset is refused without a call, and so is a new instance.
    let fatal = integration_tests::lag_variant("lag-fatal", &["LAG_FATAL"], None);
    let (mut s, e) = failing_pair(&fatal);
    assert!(
        e.to_string().contains("fmi2DoStep returned fmi2Fatal"),
        "{e}"
    );
    for c in ["a", "b"] {
        let log: Vec<String> = s.log_of(c).into_iter().map(|l| l.message).collect();
        assert!(!log.contains(&"fmi2Terminate".to_string()), "{c}: {log:?}");
    }
    let mark = s.start_mark();
    let e = s.reset(mark).unwrap_err().to_string();
    assert!(
        e.ends_with("fmi2Reset not called: an instance of this FMU returned fmi2Fatal: FMI 2.0 allows no further call to any of its instances"),
        "{e}"
    );
    let e = s.duplicate().err().unwrap().to_string();
    assert!(
        e.contains("returned fmi2Fatal: FMI 2.0 allows no further call"),
        "{e}"
    );
}

#[test]
fn a_non_finite_output_stops_the_run_where_it_appears_unless_allowed() {
    let record = ["a.signalOut"];
    // Recorded: the row that holds it is written, then the run stops.
    let mut s = System::new();
    s.add("a", &lag_fmu()).unwrap();
    s.set_start("a.signalIn", Value::Real(f64::INFINITY))
        .unwrap();
    let mut rec = Recording::default();
    let e = s
        .run(
            &run_options(0.05, 0.01, Mode::GaussSeidel, &record),
            &mut |_, _| {},
            &mut rec,
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "component 'a' at t = 0: the output 'signalOut' is inf; the run stops here (--allow-non-finite records it and goes on)"
    );
    assert_eq!(rec.rows.len(), 1);

    // Connected but not recorded: caught where it leaves the FMU, before
    // it reaches the next one. A NaN input gives a NaN output.
    let mut s = System::new();
    s.add("a", &lag_fmu()).unwrap();
    s.add("b", &lag_fmu()).unwrap();
    s.connect("a.signalOut", "b.signalIn").unwrap();
    s.set_start("a.signalIn", Value::Real(f64::NAN)).unwrap();
    let e = s
        .run(
            &run_options(0.05, 0.01, Mode::GaussSeidel, &["b.stepCount"]),
            &mut |_, _| {},
            &mut Recording::default(),
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "component 'a' at t = 0: the output 'signalOut' is NaN; the run stops here (--allow-non-finite records it and goes on)"
    );

    // Allowed: recorded as it is, to the end.
    let mut s = System::new();
    s.add("a", &lag_fmu()).unwrap();
    s.set_start("a.signalIn", Value::Real(f64::INFINITY))
        .unwrap();
    s.set_allow_non_finite(true);
    let mut rec = Recording::default();
    s.run(
        &run_options(0.05, 0.01, Mode::GaussSeidel, &record),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    assert_eq!(rec.rows.len(), 6);
    assert!(rec.rows.iter().all(|r| r[1].is_infinite() || r[1].is_nan()));
}
