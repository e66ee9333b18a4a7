//! The master on an FMU that is not ours: the hand-written C lag of
//! `fixtures/lag` (flat names, shared value references across types, Model
//! Exchange and Co-Simulation in one description, direct feedthrough),
//! compiled with gcc. It runs alone and in chains, agrees with the
//! analytic solution and with fmpy, and its failures are reported with its
//! own log lines while the rows before the failure stay on disk. Every
//! importer error has its message here.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{compile_lag, lag_archive, lag_description, lag_fmu, run_python, scratch};
use master::cosim::{CsvSink, Mode, Recording, RunOptions, System, SystemError, Value};
use master::import::Fmu;
use std::path::Path;

const T: f64 = 0.5;
const D: f64 = 0.25;

fn options(stop: f64, step: f64, mode: Mode, record: &[&str]) -> RunOptions {
    RunOptions {
        start: 0.0,
        stop,
        step: Some(step),
        interval: None,
        mode,
        record: record.iter().map(|s| s.to_string()).collect(),
        initial: master::cosim::Initial::Propagated,
    }
}

#[test]
fn the_c_fixture_reads_with_its_own_conventions() {
    let fmu = Fmu::open(&lag_fmu()).unwrap();
    let d = &fmu.description;
    assert_eq!(d.model_name, "Lag");
    assert_eq!(d.variable_naming_convention.as_deref(), Some("flat"));
    assert_eq!(d.model_exchange.as_ref().unwrap().model_identifier, "Lag");
    assert_eq!(d.co_simulation.as_ref().unwrap().model_identifier, "Lag");
    // Value reference 100 is the Real input, the Integer output, the
    // Boolean input and the String input: references are unique per type
    // only.
    let hundred: Vec<&str> = d
        .model_variables
        .iter()
        .filter(|v| v.value_reference == 100)
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(hundred, ["signalIn", "stepCount", "enableIn", "labelIn"]);
    assert_eq!(d.model_structure.outputs[0].dependencies, Some(vec![1, 3]));
    assert!(d.sampling.is_empty(), "no dfc annotation in a foreign FMU");
}

#[test]
fn alone_it_follows_the_analytic_step_response_and_fmpy() {
    let mut s = System::new();
    s.add("lag", &lag_fmu()).unwrap();
    s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
    let mut rec = Recording::default();
    let report = s
        .run(
            &options(2.0, 0.01, Mode::GaussSeidel, &[]),
            &mut |_, _| {},
            &mut rec,
        )
        .unwrap();
    assert_eq!((report.steps, report.rows), (200, 201));
    // Every output is recorded by default, Integer and Boolean included.
    assert_eq!(
        rec.columns,
        [
            "lag.signalOut",
            "lag.stepCount",
            "lag.countOut",
            "lag.aboveHalf",
            "lag.labelOut"
        ]
    );
    for (k, row) in rec.rows.iter().enumerate() {
        let t = row[0];
        let exact = 1.0 - (-t / T).exp() + D;
        assert!(
            (row[1] - exact).abs() < 1e-13,
            "t = {t}: {} vs {exact}",
            row[1]
        );
        assert_eq!(row[2], k as f64, "stepCount");
    }
    // fmpy validates the fixture and runs it as Co-Simulation.
    let dir = scratch("lag-fmpy");
    let csv = dir.join("fmpy.csv");
    let out = run_python(
        "fmpy_lag.py",
        &[lag_fmu().to_str().unwrap(), csv.to_str().unwrap()],
    );
    // fmpy prints the FMU's log lines before the script's verdict.
    assert!(out.trim().ends_with("ok"), "{out}");
    let theirs = master::table::read_csv(&csv).unwrap();
    // fmpy records the start values at t = 0 before its first step, then
    // the values after each step: the same instants as ours.
    assert_eq!(theirs.rows.len(), rec.rows.len());
    for (a, b) in rec.rows.iter().zip(&theirs.rows) {
        assert!((a[0] - b[0]).abs() < 1e-12);
        assert!(
            (a[1] - b[1]).abs() < 1e-12,
            "t = {}: {} vs {}",
            a[0],
            a[1],
            b[1]
        );
    }
}

#[test]
fn gauss_seidel_passes_foreign_feedthrough_at_the_same_instant_jacobi_one_step_late() {
    for mode in [Mode::GaussSeidel, Mode::Jacobi] {
        let mut s = System::new();
        // Downstream first: the order comes from the declared dependencies.
        s.add("b", &lag_fmu()).unwrap();
        s.add("a", &lag_fmu()).unwrap();
        s.connect("a.signalOut", "b.signalIn").unwrap();
        let cmd = s.add_input("cmd", &["a.signalIn"]).unwrap();
        let mut rec = Recording::default();
        s.run(
            &options(
                0.5,
                0.01,
                mode,
                &["a.signalOut", "b.signalIn", "b.signalOut"],
            ),
            &mut |t, v| v[cmd] = t,
            &mut rec,
        )
        .unwrap();
        // A ramp u = t. Gauss-Seidel hands b what a shows at the same
        // instant (a's output with its new input, x + D t). Jacobi records
        // the outputs it reads before setting any input: b then holds what
        // a showed one step before, and a shows its output on the input of
        // one step before (x + D (t - h)).
        let mut x = 0.0;
        for k in 1..rec.rows.len() {
            let (t, a_out, b_in) = (rec.rows[k][0], rec.rows[k][1], rec.rows[k][2]);
            // a's state: the lag stepped exactly for the ramp's value held
            // over each step.
            let u = t - 0.01;
            x = u + (x - u) * (-0.01f64 / 0.5).exp();
            let (want, lag) = match mode {
                Mode::GaussSeidel => (a_out, 0.0),
                Mode::Jacobi => (rec.rows[k - 1][1], 0.01),
            };
            assert!(
                (b_in - want).abs() < 1e-15,
                "{mode:?}, t = {t}: a.signalOut {a_out}, b.signalIn {b_in}"
            );
            assert!(
                (a_out - x - D * (t - lag)).abs() < 1e-12,
                "{mode:?}, t = {t}: a.signalOut {a_out} vs {}",
                x + D * (t - lag)
            );
        }
    }
}

#[test]
fn a_warning_is_collected_and_an_error_stops_the_run_with_the_rows_flushed() {
    let mut s = System::new();
    s.add("lag", &lag_fmu()).unwrap();
    s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
    s.set_start("lag.warnAt", Value::Real(0.305)).unwrap();
    let mut rec = Recording::default();
    s.run(
        &options(0.4, 0.01, Mode::GaussSeidel, &[]),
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
            &options(1.0, 0.01, Mode::GaussSeidel, &[]),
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
    assert!((rows[50][1] - (1.0 - (-t / T).exp() + D)).abs() < 1e-13);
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
            &options(0.1, 0.01, Mode::GaussSeidel, &[]),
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
        &options(0.1, 0.01, Mode::GaussSeidel, &[]),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    assert_eq!(rec.rows.len(), 11);
}

#[test]
fn the_grid_holds_every_declared_sample_instant_or_the_run_is_refused() {
    let mut s = System::new();
    s.add("adc", &integration_tests::fmu_dir().join("ADC.fmu"))
        .unwrap();
    s.add("lag", &lag_fmu()).unwrap();
    // The ADC samples every 12.5 ms (w, q) and 50 ms (u, theta); the lag
    // recommends 10 ms: the largest step under 10 ms holding both
    // schedules is 12.5 ms / 2.
    assert_eq!(s.grid(None).unwrap(), 0.00625);
    assert_eq!(s.grid(Some(0.0025)).unwrap(), 0.0025);
    assert_eq!(
        s.grid(Some(0.003)).unwrap_err().to_string(),
        "communication grid: the step 0.003 s does not divide the sampling period 0.05 s of component 'adc'; use 0.05 s divided by a whole number"
    );
    let mut rec = Recording::default();
    let mut opts = options(0.1, 0.02, Mode::GaussSeidel, &[]);
    let e = s.run(&opts, &mut |_, _| {}, &mut rec).unwrap_err();
    assert!(
        e.to_string()
            .contains("does not divide the sampling period"),
        "{e}"
    );
    opts.step = Some(0.00625);
    opts.stop = 0.1;
    opts.interval = Some(0.01);
    assert_eq!(
        s.run(&opts, &mut |_, _| {}, &mut rec).unwrap_err().to_string(),
        "communication grid: the output interval 0.01 s is not a whole number of steps of 0.00625 s"
    );
}

/// The rows of a `time,...` CSV (NaN in String columns).
fn csv_rows(path: &std::path::Path) -> Vec<Vec<f64>> {
    master::table::read_csv(path).unwrap().rows
}

#[test]
fn an_fmu_that_asks_to_terminate_ends_the_run_normally_as_in_fmpy() {
    // stopAt = 0.5: the step from 0.5 returns fmi2Discard and the FMU says
    // fmi2Terminated (the Reference FMUs' Stair at 8.8 s).
    let mut s = System::new();
    s.add("lag", &lag_fmu()).unwrap();
    s.set_start("lag.stopAt", Value::Real(0.5)).unwrap();
    s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
    let mut rec = master::cosim::Recording::default();
    let report = s
        .run(
            &options(2.0, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
            &mut |_, _| {},
            &mut rec,
        )
        .unwrap();
    assert_eq!(report.terminated_by, Some(("lag".to_string(), 0.5)));
    assert_eq!(report.steps, 50);
    assert_eq!(rec.rows.len(), 51);
    assert!((rec.rows[50][0] - 0.5).abs() < 1e-12);
    // The analytic lag at 0.5 s: y = 1 - exp(-t/T) + D.
    assert!((rec.rows[50][1] - (1.0 - (-0.5f64 / 0.5).exp() + 0.25)).abs() < 1e-12);
    // dfc: rows kept, a note, exit status 0.
    let dir = scratch("terminate");
    let out = dir.join("run.csv");
    let (ok, _, err) = integration_tests::dfc(&[
        "simulate",
        lag_fmu().to_str().unwrap(),
        "--stop",
        "2",
        "--set",
        "stopAt=0.5",
        "--set",
        "signalIn=1",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        err.contains("note: component 'Lag' asked to terminate at t = 0.5 (fmi2DoStep returned fmi2Discard and fmi2Terminated is true): the run ends there"),
        "{err}"
    );
    assert!(err.contains("50 steps of 0.01 s, 51 rows written"), "{err}");
    let rows = csv_rows(&out);
    assert_eq!(rows.len(), 51);
    // fmpy ends at the same time with the same value.
    let fmpy = dir.join("fmpy.csv");
    let said = integration_tests::run_python(
        "fmpy_lag.py",
        &[
            "--default",
            lag_fmu().to_str().unwrap(),
            "2",
            fmpy.to_str().unwrap(),
            "stopAt=0.5",
            "signalIn=1",
        ],
    );
    assert!(said.trim().ends_with("ok"), "{said}");
    let theirs = csv_rows(&fmpy);
    let last = theirs.last().unwrap();
    assert!((last[0] - 0.5).abs() < 1e-12, "fmpy ended at {}", last[0]);
    assert!((last[1] - rows[50][1]).abs() < 1e-12);
}

#[test]
fn without_a_default_step_dfc_takes_fmpys_rule_and_says_so() {
    assert_eq!(master::cosim::fmpy_step(2.0), 0.004);
    assert_eq!(master::cosim::fmpy_step(10.0), 0.02);
    assert_eq!(master::cosim::fmpy_step(1.0), 0.002);
    assert_eq!(master::cosim::fmpy_step(3.0), 0.005);
    let description = lag_description().replace(" stepSize=\"0.01\"", "");
    assert!(!description.contains("stepSize"));
    let fmu = integration_tests::lag_variant("no-step", &[], Some(&description));
    let dir = fmu.parent().unwrap().to_path_buf();
    let out = dir.join("run.csv");
    let (ok, _, err) = integration_tests::dfc(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--set",
        "signalIn=1",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert!(
        err.contains("note: no FMU gives a default step (DefaultExperiment stepSize) or a sample schedule: using 0.004 s, fmpy's rule for a run of 2 s (give --step to choose)"),
        "{err}"
    );
    // fmpy, left to itself, takes the same points and values.
    let fmpy = dir.join("fmpy.csv");
    integration_tests::run_python(
        "fmpy_lag.py",
        &[
            "--default",
            fmu.to_str().unwrap(),
            "2",
            fmpy.to_str().unwrap(),
            "signalIn=1",
        ],
    );
    let (ours, theirs) = (csv_rows(&out), csv_rows(&fmpy));
    assert_eq!(ours.len(), 501);
    assert_eq!(ours.len(), theirs.len());
    let y = |r: &Vec<f64>| r[1];
    for (a, b) in ours.iter().zip(&theirs) {
        assert!((a[0] - b[0]).abs() < 1e-9, "time {} vs {}", a[0], b[0]);
        assert!(
            (y(a) - b[1]).abs() < 1e-12,
            "at {}: {} vs {}",
            a[0],
            y(a),
            b[1]
        );
    }
}

#[test]
fn a_status_outside_the_enum_is_an_error_not_undefined_behaviour() {
    let fmu_path = integration_tests::lag_variant("bad-status", &["LAG_BAD_STATUS"], None);
    let mut s = System::new();
    s.add("lag", &fmu_path).unwrap();
    let mut rec = Recording::default();
    let e = s
        .run(
            &options(1.0, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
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
fn the_default_experiments_tolerance_reaches_fmi2_setup_experiment() {
    let description =
        lag_description().replace("stepSize=\"0.01\"", "stepSize=\"0.01\" tolerance=\"1e-07\"");
    let fmu = integration_tests::lag_variant("tolerance", &[], Some(&description));
    let mut s = System::new();
    s.add("lag", &fmu).unwrap();
    s.initialize(0.0).unwrap();
    let log: Vec<String> = s.log_of("lag").into_iter().map(|l| l.message).collect();
    assert!(
        log.contains(&"fmi2SetupExperiment: tolerance 1e-07".to_string()),
        "{log:?}"
    );
    // Without one, none is passed.
    let mut s = System::new();
    s.add("lag", &lag_fmu()).unwrap();
    s.initialize(0.0).unwrap();
    assert!(s
        .log_of("lag")
        .iter()
        .all(|l| !l.message.contains("tolerance")));
}

#[test]
fn an_fmu_without_the_optional_functions_runs_and_says_what_it_lacks() {
    // No FMU states, derivatives, cancel or status functions: loading and
    // running need none of them.
    let fmu_path = integration_tests::lag_variant("no-optional", &["LAG_OMIT_OPTIONAL"], None);
    let fmu = Fmu::open(&fmu_path).unwrap();
    assert!(fmu.api().get_fmu_state.is_none() && fmu.api().get_boolean_status.is_none());
    let mut s = System::new();
    s.add("lag", &fmu_path).unwrap();
    s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
    let mut rec = Recording::default();
    s.run(
        &options(0.5, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    assert_eq!(rec.rows.len(), 51);
    // Asking for what it lacks is an error naming the function.
    let mut i = integration_tests::started(&fmu, "x");
    let e = i.save_state().unwrap_err();
    assert_eq!(
        e.to_string(),
        "fmi2GetFMUstate returned fmi2Error: fmi2GetFMUstate: the FMU's binary does not export it"
    );
}

#[test]
fn an_asynchronous_step_is_waited_for_and_gives_the_synchronous_result() {
    let fmu_path = integration_tests::lag_variant("async", &["LAG_ASYNC"], None);
    let mut runs = Vec::new();
    for path in [fmu_path.clone(), lag_fmu()] {
        let mut s = System::new();
        s.add("lag", &path).unwrap();
        s.set_start("lag.signalIn", Value::Real(1.0)).unwrap();
        let mut rec = Recording::default();
        s.run(
            &options(0.5, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
            &mut |_, _| {},
            &mut rec,
        )
        .unwrap();
        runs.push(rec.rows);
    }
    assert_eq!(runs[0].len(), 51);
    assert_eq!(
        runs[0], runs[1],
        "the pending steps finished with the same values"
    );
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
fn integer_and_boolean_variables_connect_record_and_order_like_reals() {
    // a.countOut = 2 a.countIn feeds b.countIn (feedthrough: a goes first
    // whatever the order they were added in); a.aboveHalf enables b.
    let mut s = System::new();
    s.add("b", &lag_fmu()).unwrap();
    s.add("a", &lag_fmu()).unwrap();
    s.connect("a.countOut", "b.countIn").unwrap();
    s.connect("a.aboveHalf", "b.enableIn").unwrap();
    s.set_start("a.countIn", Value::Integer(3)).unwrap();
    s.set_start("a.signalIn", Value::Real(1.0)).unwrap();
    s.set_start("b.signalIn", Value::Real(1.0)).unwrap();
    let mut rec = Recording::default();
    s.run(
        &options(
            1.0,
            0.01,
            Mode::GaussSeidel,
            &[
                "b.countOut",
                "a.aboveHalf",
                "b.enableIn",
                "b.lagState",
                "a.lagState",
            ],
        ),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    let mut enabled_at = None;
    for row in &rec.rows {
        let (t, count, above, enable, xb, xa) = (row[0], row[1], row[2], row[3], row[4], row[5]);
        assert_eq!(count, 12.0, "b.countOut = 2 (2 * 3) at {t}");
        assert_eq!(above, enable, "b.enableIn is a.aboveHalf at {t}");
        assert_eq!(above, f64::from(u8::from(xa > 0.5)));
        if enable == 0.0 {
            assert_eq!(xb, 0.0, "b holds while disabled ({t})");
        } else if enabled_at.is_none() {
            enabled_at = Some(t);
        }
    }
    // a's lag passes 0.5 at T ln 2 = 0.347 s: the first step after it.
    assert!((enabled_at.unwrap() - 0.35).abs() < 1e-9, "{enabled_at:?}");
    assert!(
        rec.rows.last().unwrap()[4] > 0.3,
        "b integrates once enabled"
    );
    // Types must match; Strings are refused by name.
    let e = s
        .connect("a.countOut", "b.signalIn")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "connection a.countOut -> b.signalIn: type mismatch: 'a.countOut' is Integer, 'b.signalIn' is Real");
}

#[test]
fn string_variables_connect_set_record_and_survive_csv_quoting() {
    // labelOut = labelIn "#" countIn, with direct feedthrough from both: b
    // (added first) must follow a, whose label holds a comma and quotes.
    let label = r#"say "hi", then"#;
    let mut s = System::new();
    s.add("b", &lag_fmu()).unwrap();
    s.add("a", &lag_fmu()).unwrap();
    s.connect("a.labelOut", "b.labelIn").unwrap();
    s.connect("a.countOut", "b.countIn").unwrap();
    s.set_start("a.labelIn", Value::String(label.to_string()))
        .unwrap();
    s.set_start("a.countIn", Value::Integer(3)).unwrap();
    let dir = scratch("lag-strings");
    let csv = dir.join("strings.csv");
    let mut sink = CsvSink::create(&csv).unwrap();
    let record = ["b.labelOut", "a.labelOut", "b.countIn"];
    s.run(
        &options(0.02, 0.01, Mode::GaussSeidel, &record),
        &mut |_, _| {},
        &mut sink,
    )
    .unwrap();
    drop(sink);
    let text = std::fs::read_to_string(&csv).unwrap();
    let row = r#""say ""hi"", then#3#6","say ""hi"", then#3",6.0"#;
    assert_eq!(
        text,
        format!("time,b.labelOut,a.labelOut,b.countIn\n0.0,{row}\n0.01,{row}\n0.02,{row}\n")
    );
    // The file reads back with its String columns as text.
    let back = master::table::read_csv(&csv).unwrap();
    assert_eq!(back.text_columns, [0, 1]);
    assert_eq!(
        back.text_column("b.labelOut").unwrap(),
        vec![format!("{label}#3#6"); 3]
    );
    assert_eq!(back.column("b.countIn").unwrap(), [6.0; 3]);
    assert_eq!(
        back.column("b.labelOut"),
        None,
        "a String column is no number"
    );

    // The same run in memory, and a String read by name.
    let mut s = System::new();
    s.add("a", &lag_fmu()).unwrap();
    s.set_start("a.labelIn", Value::String("x".into())).unwrap();
    let mut rec = Recording::default();
    s.run(
        &options(0.01, 0.01, Mode::Jacobi, &[]),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    // Every output is a default column, the String one included.
    assert_eq!(
        rec.columns,
        [
            "a.signalOut",
            "a.stepCount",
            "a.countOut",
            "a.aboveHalf",
            "a.labelOut"
        ]
    );
    assert_eq!(rec.text_column("a.labelOut").unwrap(), ["x#0", "x#0"]);
    assert!(rec.rows[0][5].is_nan());
    assert!(
        rec.to_csv().ends_with("\n0.01,0.0,1.0,0.0,0.0,x#0\n"),
        "{}",
        rec.to_csv()
    );

    // Refusals, by name.
    let mut s = System::new();
    s.add("a", &lag_fmu()).unwrap();
    s.add("b", &lag_fmu()).unwrap();
    assert_eq!(
        s.connect("a.labelOut", "b.countIn").unwrap_err().to_string(),
        "connection a.labelOut -> b.countIn: type mismatch: 'a.labelOut' is String, 'b.countIn' is Integer"
    );
    assert_eq!(
        s.set_start("a.labelIn", Value::String("a\0b".into()))
            .unwrap_err()
            .to_string(),
        "a.labelIn: is a String; the value given holds a NUL byte, which no FMI string can carry"
    );
    assert_eq!(
        s.set_start("a.labelIn", Value::Real(1.0))
            .unwrap_err()
            .to_string(),
        "a.labelIn: is String; the value given is a Real (1.0)"
    );
    // The FMU's own refusal of a value too long for it reaches the user.
    s.set_start("a.labelIn", Value::String("x".repeat(300)))
        .unwrap();
    let e = s.initialize(0.0).unwrap_err().to_string();
    assert!(
        e.contains("fmi2SetString returned fmi2Error")
            && e.contains("labelIn takes at most 255 bytes"),
        "{e}"
    );
    let mut s = System::new();
    s.add("a", &lag_fmu()).unwrap();
    s.initialize(0.0).unwrap();
    assert_eq!(
        s.get_value("a.labelOut", 0.0).unwrap(),
        Value::String("none#0".into())
    );
    assert_eq!(
        s.get("a.labelOut", 0.0).unwrap_err().to_string(),
        "a.labelOut: is a String, not a number"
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
        &options(1.0, 0.01, Mode::GaussSeidel, &[]),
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
            &options(0.05, 0.01, Mode::GaussSeidel, &record),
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
            &options(0.05, 0.01, Mode::GaussSeidel, &["b.stepCount"]),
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
        &options(0.05, 0.01, Mode::GaussSeidel, &record),
        &mut |_, _| {},
        &mut rec,
    )
    .unwrap();
    assert_eq!(rec.rows.len(), 6);
    assert!(rec.rows.iter().all(|r| r[1].is_infinite() || r[1].is_nan()));
}

#[test]
fn a_component_name_with_a_comma_keeps_the_csv_columns_aligned() {
    // The black-box case: `pl,ant` wrote a header of more fields than its
    // rows. Quoted, the file reads back with one column per variable.
    let mut s = System::new();
    s.add("pl,ant", &lag_fmu()).unwrap();
    s.set_start("pl,ant.signalIn", Value::Real(1.0)).unwrap();
    let dir = scratch("lag-comma");
    let csv = dir.join("comma.csv");
    let mut sink = CsvSink::create(&csv).unwrap();
    s.run(
        &options(
            0.02,
            0.01,
            Mode::GaussSeidel,
            &["pl,ant.signalOut", "pl,ant.stepCount"],
        ),
        &mut |_, _| {},
        &mut sink,
    )
    .unwrap();
    drop(sink);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.starts_with("time,\"pl,ant.signalOut\",\"pl,ant.stepCount\"\n0.0,0.25,0.0\n"),
        "{text}"
    );
    let back = master::table::read_csv(&csv).unwrap();
    assert_eq!(back.columns, ["pl,ant.signalOut", "pl,ant.stepCount"]);
    assert!(back.rows.iter().all(|r| r.len() == 3));
}
