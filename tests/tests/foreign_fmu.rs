//! The master on an FMU that is not ours: the hand-written C lag of
//! `fixtures/lag` (flat names, shared value references across types, Model
//! Exchange and Co-Simulation in one description, direct feedthrough),
//! compiled with gcc. It runs alone and in chains, agrees with the
//! analytic solution and with fmpy, terminates when it asks to, and
//! connects and records every variable type. Its failures, and every
//! importer error, are in `foreign_fmu_errors.rs`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{
    lag_description, lag_fmu, lag_step_response, run_options, run_python, scratch, LAG_D,
};
use master::cosim::{CsvSink, Mode, Recording, System, Value};
use master::import::Fmu;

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
            &run_options(2.0, 0.01, Mode::GaussSeidel, &[]),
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
        let exact = lag_step_response(t);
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
            &run_options(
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
                (a_out - x - LAG_D * (t - lag)).abs() < 1e-12,
                "{mode:?}, t = {t}: a.signalOut {a_out} vs {}",
                x + LAG_D * (t - lag)
            );
        }
    }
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
    let mut opts = run_options(0.1, 0.02, Mode::GaussSeidel, &[]);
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
            &run_options(2.0, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
            &mut |_, _| {},
            &mut rec,
        )
        .unwrap();
    assert_eq!(report.terminated_by, Some(("lag".to_string(), 0.5)));
    assert_eq!(report.steps, 50);
    assert_eq!(rec.rows.len(), 51);
    assert!((rec.rows[50][0] - 0.5).abs() < 1e-12);
    // The analytic lag at 0.5 s.
    assert!((rec.rows[50][1] - lag_step_response(0.5)).abs() < 1e-12);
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
        &run_options(0.5, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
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
            &run_options(0.5, 0.01, Mode::GaussSeidel, &["lag.signalOut"]),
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
        &run_options(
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
        &run_options(0.02, 0.01, Mode::GaussSeidel, &record),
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
        &run_options(0.01, 0.01, Mode::Jacobi, &[]),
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
        &run_options(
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
