//! The master's Model Exchange runner on FMUs it did not write (C fixtures
//! against the fmpy wheel's headers) and on our plant: state events at the
//! bouncing ball's analytic bounce times, time events on the exact
//! instants, termination, a stiff system with known eigenvalues, the plant
//! against its exact discretisation alone and closed in the case-study
//! loop with Co-Simulation FMUs, and every bad case a clear error.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{
    dfc, doublet, fmu_dir, me2_fixture, me_options as options, run_alone, scratch,
};
use master::cosim::{Initial, Interface, Mode, Recording, RunOptions, System, Value};
use master::me::{EventKind, Method, SolverOptions};

/// The bouncing ball's impacts from rest at height 1: t1 = sqrt(2 / g),
/// then each flight 2 e^k g t1 / g long.
fn bounce_times(n: usize, g: f64, e: f64) -> Vec<f64> {
    let t1 = (2.0 / g).sqrt();
    let v1 = g * t1;
    let mut t = vec![t1];
    for k in 1..n {
        let last = t[k - 1];
        t.push(last + 2.0 * e.powi(k as i32) * v1 / g);
    }
    t
}

#[test]
fn the_bouncing_ball_bounces_at_the_analytic_times() {
    let fmu = me2_fixture("ball", "BouncingBall");
    // Its DefaultExperiment: to 2 s at tolerance 1e-8, before the bounces
    // accumulate (at 2.559 s).
    let opts = options(2.0, 0.01, &["m.h", "m.v", "m.bounces"]);
    let (report, rec) = run_alone(&fmu, &[], SolverOptions::default(), &opts).unwrap();
    // Four impacts before 2 s (the fifth is at 2.053 s).
    let exact = bounce_times(5, 9.81, 0.7);
    assert!(exact[3] < 2.0 && exact[4] > 2.0);
    let exact = &exact[..4];
    let events: Vec<f64> = report.events.iter().map(|(_, e)| e.time).collect();
    assert_eq!(events.len(), 4, "{events:?}");
    assert!(report
        .events
        .iter()
        .all(|(c, e)| c == "m" && e.kind == EventKind::State));
    for (k, (got, want)) in events.iter().zip(exact).enumerate() {
        assert!(
            (got - want).abs() < 1e-6,
            "bounce {k}: {got} against {want}"
        );
    }
    // The first bounces to well within that.
    assert!(
        (events[0] - exact[0]).abs() < 1e-9,
        "{}",
        events[0] - exact[0]
    );
    // Heights at the communication points, against the parabola of each
    // flight; the counter counts the bounces so far.
    let (h, v, n) = (
        rec.column("m.h").unwrap(),
        rec.column("m.v").unwrap(),
        rec.column("m.bounces").unwrap(),
    );
    let g = 9.81;
    for (k, row) in rec.rows.iter().enumerate() {
        let t = row[0];
        let done = exact.iter().filter(|&&b| b <= t).count();
        assert_eq!(n[k], done as f64, "bounces at t = {t}");
        let (t0, v0) = if done == 0 {
            (0.0, 0.0)
        } else {
            (exact[done - 1], 0.7f64.powi(done as i32) * g * exact[0])
        };
        let dt = t - t0;
        let (h_exact, v_exact) = if done == 0 {
            (1.0 - 0.5 * g * dt * dt, -g * dt)
        } else {
            (v0 * dt - 0.5 * g * dt * dt, v0 - g * dt)
        };
        assert!(
            (h[k] - h_exact).abs() < 1e-6,
            "h at t = {t}: {} against {h_exact}",
            h[k]
        );
        assert!(
            (v[k] - v_exact).abs() < 1e-5,
            "v at t = {t}: {} against {v_exact}",
            v[k]
        );
        assert!(
            h[k] >= -1e-9,
            "the ball is under the floor at t = {t}: {}",
            h[k]
        );
    }
}

#[test]
fn a_requested_termination_ends_the_run_at_its_time() {
    let fmu = me2_fixture("ball", "BouncingBall");
    let opts = options(2.0, 0.01, &["m.bounces"]);
    let (report, rec) = run_alone(
        &fmu,
        &[("maxBounces", Value::Integer(3))],
        SolverOptions::default(),
        &opts,
    )
    .unwrap();
    let exact = bounce_times(3, 9.81, 0.7);
    let (who, when) = report.terminated_by.clone().unwrap();
    assert_eq!(who, "m");
    assert!(
        (when - exact[2]).abs() < 1e-6,
        "{when} against {}",
        exact[2]
    );
    // The last row is the communication point before the third bounce.
    let last = rec.rows.last().unwrap()[0];
    assert!(
        last < when && when - last <= 0.01 + 1e-12,
        "last row at {last}"
    );
    assert_eq!(report.steps as usize + 1, rec.rows.len());
    assert_eq!(report.events.len(), 3);

    // Asked by a time event on a communication point: that point's row is
    // written and is the last.
    let timer = me2_fixture("timer", "Timer");
    let opts = options(2.0, 0.01, &["m.x", "m.ticks"]);
    let (report, rec) = run_alone(
        &timer,
        &[("terminateAt", Value::Real(1.3))],
        SolverOptions::default(),
        &opts,
    )
    .unwrap();
    assert_eq!(report.terminated_by, Some(("m".to_string(), 1.3)));
    assert_eq!(rec.rows.last().unwrap()[0], 1.3);
    assert_eq!(rec.rows.len(), 131);
    assert_eq!(rec.column("m.ticks").unwrap().last(), Some(&5.0));
}

#[test]
fn time_events_fall_on_their_instants_exactly() {
    let fmu = me2_fixture("timer", "Timer");
    // A communication step that does not divide the period: the events
    // still fall on k * 0.25 exactly, between communication points.
    let opts = options(2.0, 0.03, &["m.x", "m.u", "m.ticks"]);
    let opts = RunOptions { stop: 1.98, ..opts };
    let solver = SolverOptions {
        method: Method::Dopri5,
        tolerance: Some(1e-10),
    };
    let (report, rec) = run_alone(&fmu, &[], solver, &opts).unwrap();
    let times: Vec<f64> = report.events.iter().map(|(_, e)| e.time).collect();
    let want: Vec<f64> = (1..=7).map(|k| k as f64 * 0.25).collect();
    assert_eq!(times, want);
    assert!(report.events.iter().all(|(_, e)| e.kind == EventKind::Time));
    // x relaxes towards the square wave with T = 0.1: closed form between
    // the toggles.
    let x = rec.column("m.x").unwrap();
    for (k, row) in rec.rows.iter().enumerate() {
        let t = row[0];
        let (mut xe, mut u, mut t0) = (0.0f64, 0.0, 0.0);
        for &te in want.iter().filter(|&&te| te <= t) {
            xe = u + (xe - u) * (-(te - t0) / 0.1f64).exp();
            u = 1.0 - u;
            t0 = te;
        }
        xe = u + (xe - u) * (-(t - t0) / 0.1f64).exp();
        assert!(
            (x[k] - xe).abs() < 1e-8,
            "x at t = {t}: {} against {xe}",
            x[k]
        );
        assert_eq!(rec.column("m.u").unwrap()[k], u, "u at t = {t}");
    }
}

#[test]
fn the_stiff_system_to_its_eigenvalues_with_either_method() {
    let fmu = me2_fixture("stiff", "Stiff");
    let opts = options(5.0, 0.01, &["m.x1", "m.x2"]);
    for (method, tolerance, bound) in [
        (Method::Dopri5, 1e-8, 1e-7),
        (Method::Rosenbrock23, 1e-8, 1e-6),
    ] {
        let solver = SolverOptions {
            method,
            tolerance: Some(tolerance),
        };
        let (_, rec) = run_alone(&fmu, &[], solver, &opts).unwrap();
        let (x1, x2) = (rec.column("m.x1").unwrap(), rec.column("m.x2").unwrap());
        for (k, row) in rec.rows.iter().enumerate() {
            let t = row[0];
            let e1 = (-t).exp();
            let e2 = e1 - (-1e4 * t).exp();
            assert!(
                (x1[k] - e1).abs() < bound,
                "{} x1 at {t}: {}",
                method.name(),
                x1[k]
            );
            assert!(
                (x2[k] - e2).abs() < bound,
                "{} x2 at {t}: {}",
                method.name(),
                x2[k]
            );
        }
    }
}

#[test]
fn the_plant_as_model_exchange_equals_its_exact_discretisation() {
    // The doublet held over each 10 ms step, as the exact discretisation
    // holds it; rtol 1e-10.
    let (a, b) = integration_tests::f4e_matrices();
    let (phi, psi) = sampled_data::c2d::phi_psi(&a, &b, 0.01).unwrap();
    let mut x = sampled_data::DVector::<f64>::zeros(4);
    let mut exact = Vec::new();
    for k in 0..=1000 {
        exact.push(x.clone());
        x = &phi * &x + &psi * sampled_data::DVector::from_vec(vec![doublet(k as f64 * 0.01), 0.0]);
    }
    let mut s = System::new();
    s.set_solver(SolverOptions {
        method: Method::Dopri5,
        tolerance: Some(1e-10),
    });
    s.add_with(
        "plant",
        &fmu_dir().join("Aircraft.fmu"),
        Interface::ModelExchange,
    )
    .unwrap();
    assert_eq!(s.interfaces(), vec![("plant", true)]);
    s.add_input("eta", &["plant.eta"]).unwrap();
    let names = ["plant.u", "plant.w", "plant.q", "plant.theta"];
    let opts = options(10.0, 0.01, &names);
    let mut rec = Recording::default();
    s.run(&opts, &mut |t, v| v[0] = doublet(t), &mut rec)
        .unwrap();
    assert_eq!(rec.rows.len(), 1001);
    let mut worst: f64 = 0.0;
    for i in 0..4 {
        let scale = exact.iter().map(|x| x[i].abs()).fold(0.0, f64::max);
        for (k, row) in rec.rows.iter().enumerate() {
            worst = worst.max((row[i + 1] - exact[k][i]).abs() / scale);
        }
    }
    assert!(worst < 1e-8, "ME at rtol 1e-10 against exact: {worst:e}");
    assert!(
        exact.iter().any(|x| x[1].abs() > 10.0),
        "the doublet excites w"
    );
}

#[test]
fn the_plant_as_model_exchange_in_the_closed_loop() {
    // The case study's doublet system with the plant integrated by the ME
    // runner (its inputs held between the 0.5 ms communication points)
    // against the same system all Co-Simulation (the plant exact): every
    // recorded signal within 1e-7 of its range.
    let ssp = fmu_dir().join("CaseStudyDoublet.ssp");
    let run = |me: bool| {
        let mut opened = master::ssp::open(&ssp).unwrap();
        let system = &mut opened.system;
        let plant = system
            .components()
            .into_iter()
            .find(|c| {
                system
                    .description(c)
                    .is_some_and(|d| d.model_exchange.is_some())
            })
            .unwrap()
            .to_string();
        if me {
            system.set_solver(SolverOptions {
                method: Method::Dopri5,
                tolerance: Some(1e-10),
            });
            system
                .set_interface(&plant, Interface::ModelExchange)
                .unwrap();
        }
        let mut rec = Recording::default();
        let opts = RunOptions {
            start: 0.0,
            stop: opened.file.stop_time.unwrap_or(10.0),
            step: None,
            interval: Some(0.01),
            mode: Mode::GaussSeidel,
            record: Vec::new(),
            initial: Initial::Propagated,
        };
        system.run(&opts, &mut |_, _| {}, &mut rec).unwrap();
        (plant, rec)
    };
    let (plant, cs) = run(false);
    let (_, me) = run(true);
    assert_eq!(cs.columns, me.columns);
    assert_eq!(cs.rows.len(), me.rows.len());
    assert!(cs
        .columns
        .iter()
        .any(|c| c.starts_with(&format!("{plant}."))));
    for (j, name) in cs.columns.iter().enumerate() {
        let range = cs.rows.iter().map(|r| r[j + 1].abs()).fold(0.0, f64::max);
        let worst = cs
            .rows
            .iter()
            .zip(&me.rows)
            .map(|(a, b)| (a[j + 1] - b[j + 1]).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-7 * range.max(1e-3),
            "{name}: ME differs from CS by {worst:e} (range {range:e})"
        );
    }
}

/// The error of a run that must fail.
fn failure(fmu: &std::path::Path, sets: &[(&str, Value)], stop: f64) -> String {
    let opts = options(stop, 0.01, &[]);
    run_alone(fmu, sets, SolverOptions::default(), &opts)
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_model_exchange_behaviour_is_a_clear_error() {
    let ball = me2_fixture("ball", "BouncingBall");
    // Past 2.559 s the bounces accumulate (a Zeno point).
    let e = failure(&ball, &[], 3.0);
    assert!(
        e.starts_with("component 'm': 101 events in a row, each less than 2.5586339")
            && e.contains("s after the one before, up to t = 2.55863")
            && e.ends_with(
                "(the last a state event): the events chatter or accumulate at one instant"
            ),
        "{e}"
    );
    // A ball that does not rebound chatters at its first impact.
    let e = failure(&ball, &[("e", Value::Real(0.0))], 1.0);
    assert!(
        e.contains("events in a row") && e.contains("up to t = 0.451523"),
        "{e}"
    );
    // An event iteration that never ends: the limit, then the time.
    assert_eq!(
        failure(&ball, &[("neverSettles", Value::Integer(1))], 1.0),
        "component 'm': the event iteration at t = 0 did not converge: fmi2NewDiscreteStates still asked for new discrete states after 1000 calls"
    );
    // A description that declares two event indicators for a binary with
    // one: the FMU's refusal, with the call, the component and the time.
    let dir = scratch("me-ni-mismatch");
    let two = dir.join("BouncingBall.fmu");
    let xml = String::from_utf8(integration_tests::zip_entry(&ball, "modelDescription.xml"))
        .unwrap()
        .replace(
            "numberOfEventIndicators=\"1\"",
            "numberOfEventIndicators=\"2\"",
        );
    integration_tests::write_zip(
        &two,
        &[
            ("modelDescription.xml", xml.into_bytes()),
            (
                "binaries/linux64/BouncingBall.so",
                integration_tests::zip_entry(&ball, "binaries/linux64/BouncingBall.so"),
            ),
        ],
    );
    assert_eq!(
        failure(&two, &[], 1.0),
        "component 'm' at t = 0: fmi2GetEventIndicators returned fmi2Error: fmi2GetEventIndicators: 2 values for the model's 1"
    );
    // T = 0: the lag's derivative is 0/0.
    let timer = me2_fixture("timer", "Timer");
    assert_eq!(
        failure(&timer, &[("T", Value::Real(0.0))], 1.0),
        "component 'm': the state derivative 'der(x)' is NaN at t = 0"
    );
    // An ME-only FMU asked for Co-Simulation.
    let mut s = System::new();
    let e = s
        .add_with("m", &ball, Interface::CoSimulation)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "component 'm': {}: the FMU provides only Model Exchange, not Co-Simulation",
            ball.display()
        )
    );
    // The rows up to a failure are kept.
    let dir = scratch("me-failure-rows");
    let out = dir.join("r.csv");
    let (ok, _, err) = dfc(&[
        "simulate",
        ball.to_str().unwrap(),
        "--stop",
        "3",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(err.contains("the events chatter"), "{err}");
    let rows = integration_tests::csv_records(&out);
    let last: f64 = rows.last().unwrap()[0].parse().unwrap();
    assert!((last - 2.55).abs() < 1e-12, "{:?}", rows.last());
    // So are the events: the bounces, then the accumulation.
    let events = integration_tests::csv_records(&dir.join("r.events.csv"));
    assert!(events.len() > 101, "{} events", events.len() - 1);
    assert!(
        err.contains(&format!("listed in {}", dir.join("r.events.csv").display())),
        "{err}"
    );
    let first: f64 = events[1][0].parse().unwrap();
    assert!((first - bounce_times(1, 9.81, 0.7)[0]).abs() < 1e-9);
}

#[test]
fn dfc_runs_a_model_exchange_fmu_and_lists_its_events() {
    let ball = me2_fixture("ball", "BouncingBall");
    let dir = scratch("me-dfc-ball");
    let out = dir.join("ball.csv");
    let (ok, _, err) = dfc(&[
        "simulate",
        ball.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let events_file = dir.join("ball.events.csv");
    assert!(
        err.contains(&format!(
            "4 events in Model Exchange components, listed in {}",
            events_file.display()
        )),
        "{err}"
    );
    let events = integration_tests::csv_records(&events_file);
    assert_eq!(events[0], ["time", "component", "kind"]);
    assert_eq!(events.len(), 5);
    let exact = bounce_times(4, 9.81, 0.7);
    for (row, want) in events[1..].iter().zip(&exact) {
        assert_eq!(row[1], "BouncingBall");
        assert_eq!(row[2], "state");
        assert!((row[0].parse::<f64>().unwrap() - want).abs() < 1e-6);
    }
    // The interface, the solver and the tolerance, each checked.
    for (args, message) in [
        (
            vec!["--interface", "cs"],
            "error: --interface cs: component 'BouncingBall' does not provide Co-Simulation",
        ),
        (
            vec!["--interface", "xy"],
            "error: --interface xy: 'xy' is not an interface (me, cs or se, or component=me|cs|se)",
        ),
        (
            vec!["--solver", "euler"],
            "error: --solver euler: not a solver (dopri5 or rosenbrock23)",
        ),
        (
            vec!["--tolerance", "2"],
            "error: --tolerance 2: a relative tolerance must be in (0, 1)",
        ),
    ] {
        let mut all = vec![
            "simulate",
            ball.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ];
        all.extend(args);
        let (ok, _, err) = dfc(&all);
        assert!(!ok);
        assert_eq!(err.trim_end(), message);
    }
    // The plant, which provides both, runs as Model Exchange on request
    // and matches its Co-Simulation run.
    let plant = fmu_dir().join("Aircraft.fmu");
    let cs = dir.join("cs.csv");
    let me = dir.join("me.csv");
    for (file, extra) in [
        (&cs, vec![]),
        (&me, vec!["--interface", "me", "--tolerance", "1e-10"]),
    ] {
        let mut all = vec![
            "simulate",
            plant.to_str().unwrap(),
            "--stop",
            "3",
            "--set",
            "eta=0.01",
            "--output",
            file.to_str().unwrap(),
        ];
        all.extend(extra);
        let (ok, _, err) = dfc(&all);
        assert!(ok, "{err}");
    }
    let (a, b) = (
        integration_tests::csv_columns(&cs),
        integration_tests::csv_columns(&me),
    );
    for (name, col) in &a {
        let other = &b[name];
        assert_eq!(col.len(), other.len());
        let range = col.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let worst = col
            .iter()
            .zip(other)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst <= 1e-8 * range.max(1e-12), "{name}: {worst:e}");
    }
}

/// fmpy's CVode run of a fixture: its rows on the 0.01 s grid (time
/// first) and its event times.
fn fmpy_run(fmu: &std::path::Path, stop: f64, sets: &[&str]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let dir = scratch(&format!(
        "me-fmpy-{}",
        fmu.file_stem().unwrap().to_str().unwrap()
    ));
    let (csv, events) = (dir.join("rows.csv"), dir.join("events.txt"));
    let mut args = vec![
        fmu.to_str().unwrap().to_string(),
        stop.to_string(),
        "1e-8".to_string(),
        csv.to_str().unwrap().to_string(),
        events.to_str().unwrap().to_string(),
    ];
    args.extend(sets.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = integration_tests::run_python("fmpy_hybrid.py", &refs);
    assert!(!out.contains("problem"), "fmpy validate: {out}");
    let rows = integration_tests::csv_records(&csv)[1..]
        .iter()
        .map(|r| r.iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let times = std::fs::read_to_string(&events)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    (rows, times)
}

#[test]
fn fmpy_cvode_and_the_runner_agree_on_every_fixture() {
    // Both at relative tolerance 1e-8; the runner never sets a time past
    // the stop time (the fixtures warn when one does; fmpy's CVode gets
    // that warning, the runner none).
    for (name, model, stop, sets, outputs) in [
        (
            "ball",
            "BouncingBall",
            2.0,
            vec![],
            vec!["h", "v", "bounces"],
        ),
        ("timer", "Timer", 2.0, vec![], vec!["x", "u", "ticks"]),
        ("stiff", "Stiff", 5.0, vec![], vec!["x1", "x2"]),
    ] {
        let fmu = me2_fixture(name, model);
        let (theirs, their_events) = fmpy_run(&fmu, stop, &sets);
        let record: Vec<String> = outputs.iter().map(|o| format!("m.{o}")).collect();
        let record: Vec<&str> = record.iter().map(String::as_str).collect();
        let solver = SolverOptions {
            method: Method::Dopri5,
            tolerance: Some(1e-8),
        };
        let (report, ours) = run_alone(&fmu, &[], solver, &options(stop, 0.01, &record)).unwrap();
        assert!(ours.warnings.is_empty(), "{model}: {:?}", ours.warnings);
        assert_eq!(theirs.len(), ours.rows.len(), "{model}: rows");
        for (a, b) in theirs.iter().zip(&ours.rows) {
            assert!(
                (a[0] - b[0]).abs() < 1e-12,
                "{model}: times {} and {}",
                a[0],
                b[0]
            );
            for j in 1..a.len() {
                assert!(
                    (a[j] - b[j]).abs() < 1e-6,
                    "{model} {} at t = {}: fmpy {} dfc {}",
                    outputs[j - 1],
                    a[0],
                    a[j],
                    b[j]
                );
            }
        }
        let ours: Vec<f64> = report.events.iter().map(|(_, e)| e.time).collect();
        assert_eq!(
            their_events.len(),
            ours.len(),
            "{model}: {their_events:?} {ours:?}"
        );
        for (a, b) in their_events.iter().zip(&ours) {
            assert!((a - b).abs() < 1e-6, "{model}: events at {a} and {b}");
        }
    }
}
