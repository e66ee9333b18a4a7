//! The Aircraft FMU as Model Exchange: fmpy integrates it with CVode to
//! the exact discretisation, its explicit Euler converges at first order,
//! and bad ME calls through our importer get fmi2Error with a log line
//! naming the call and the argument.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi2::types::fmi2Status;
use integration_tests::{doublet, fmu_dir, run_python, scratch};
use master::import::{Fmu, Instance};
use sampled_data::c2d::phi_psi;
use sampled_data::DVector;

/// The exact response to the doublet at t = k h, k = 0..=n.
fn exact(h: f64, n: usize) -> Vec<DVector<f64>> {
    let (a, b) = integration_tests::f4e_matrices();
    let (phi, psi) = phi_psi(&a, &b, h).unwrap();
    let mut x = DVector::<f64>::zeros(4);
    let mut out = Vec::with_capacity(n + 1);
    for k in 0..=n {
        out.push(x.clone());
        x = &phi * &x + &psi * DVector::from_vec(vec![doublet(k as f64 * h), 0.0]);
    }
    out
}

/// fmpy's rows at the 10 ms points (it adds rows at the input events, where
/// the state is continuous), as (k, [u, w, q, theta]).
fn fmpy_me(solver: &str, step: f64, stop: f64) -> Vec<(usize, [f64; 4])> {
    let csv = scratch(&format!("me-{solver}-{step}")).join("out.csv");
    run_python(
        "fmpy_me.py",
        &[
            fmu_dir().join("Aircraft.fmu").to_str().unwrap(),
            solver,
            &step.to_string(),
            &stop.to_string(),
            csv.to_str().unwrap(),
        ],
    );
    let mut rows = Vec::new();
    for line in std::fs::read_to_string(&csv).unwrap().lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let k = (v[0] / 0.01).round();
        if (v[0] - k * 0.01).abs() < 1e-9 && rows.last().is_none_or(|(j, _)| *j != k as usize) {
            rows.push((k as usize, [v[1], v[2], v[3], v[4]]));
        }
    }
    rows
}

fn worst_relative(rows: &[(usize, [f64; 4])], reference: &[DVector<f64>]) -> f64 {
    let scale: Vec<f64> = (0..4)
        .map(|i| reference.iter().map(|x| x[i].abs()).fold(0.0, f64::max))
        .collect();
    let mut worst: f64 = 0.0;
    for (k, y) in rows {
        for i in 0..4 {
            worst = worst.max((y[i] - reference[*k][i]).abs() / scale[i]);
        }
    }
    worst
}

#[test]
fn cvode_matches_the_exact_discretisation_over_the_10_s_doublet() {
    let rows = fmpy_me("CVode", 0.01, 10.0);
    assert_eq!(rows.len(), 1001, "one row per 10 ms");
    let reference = exact(0.01, 1000);
    let worst = worst_relative(&rows, &reference);
    assert!(worst < 1e-7, "CVode (rtol 1e-10) vs exact: {worst:e}");
    // The doublet excites the aircraft: w swings by tens of m/s.
    assert!(reference.iter().any(|x| x[1].abs() > 10.0));
}

#[test]
fn explicit_euler_converges_at_first_order() {
    let reference = exact(0.01, 300);
    let errors: Vec<f64> = [0.002, 0.001, 0.0005]
        .iter()
        .map(|&h| worst_relative(&fmpy_me("Euler", h, 3.0), &reference))
        .collect();
    eprintln!("Euler worst relative errors at 2, 1, 0.5 ms: {errors:?}");
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (1.8..2.2).contains(&ratio),
            "error ratio {ratio} when the step halves: {errors:?}"
        );
    }
    assert!(errors[2] < 0.05, "{errors:?}");
}

fn me_instance(fmu: &Fmu) -> Instance {
    let mut i = fmu.instantiate_model_exchange("me", false).unwrap();
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    i
}

fn refused<T: std::fmt::Debug>(r: Result<T, master::import::CallError>) -> String {
    let e = r.unwrap_err();
    assert_eq!(e.status, fmi2Status::fmi2Error);
    e.log.last().map(|l| l.message.clone()).unwrap_or_default()
}

#[test]
fn model_exchange_calls_follow_the_state_machine_and_check_every_argument() {
    let fmu = Fmu::open(&fmu_dir().join("Aircraft.fmu")).unwrap();
    let mut i = me_instance(&fmu);
    // After initialisation: event mode; the event iteration ends at once.
    let info = i.new_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed && !info.terminate_simulation);
    assert_eq!(info.next_event_time, None);
    assert_eq!(
        refused(i.set_continuous_states(&[0.0; 4])),
        "fmi2SetContinuousStates is not allowed in state 'event mode' (allowed in: continuous-time mode)"
    );
    assert_eq!(
        refused(i.do_step(0.0, 0.01)),
        "fmi2DoStep is a Co-Simulation function, but the instance was created for Model Exchange"
    );
    i.enter_continuous_time_mode().unwrap();
    // der(x) = A x + B u for a state and an input set by the master.
    let eta = integration_tests::vr(&fmu, "eta");
    i.set_real(&[eta], &[0.1]).unwrap();
    i.set_time(0.25).unwrap();
    let x = [1.0, -2.0, 0.5, 0.1];
    i.set_continuous_states(&x).unwrap();
    let mut dx = [0.0; 4];
    i.get_derivatives(&mut dx).unwrap();
    let (a, b) = integration_tests::f4e_matrices();
    let want = &a * DVector::from_row_slice(&x) + &b * DVector::from_vec(vec![0.1, 0.0]);
    for k in 0..4 {
        assert!((dx[k] - want[k]).abs() < 1e-12, "der(x[{}])", k + 1);
    }
    let mut back = [0.0; 4];
    i.get_continuous_states(&mut back).unwrap();
    assert_eq!(back, x);
    let mut nominal = [0.0; 4];
    i.get_nominals_of_continuous_states(&mut nominal).unwrap();
    assert_eq!(nominal, [1.0; 4]);
    i.get_event_indicators(&mut []).unwrap();
    // The outputs read the states (C = I).
    let q = integration_tests::vr(&fmu, "q");
    let mut y = [0.0];
    i.get_real(&[q], &mut y).unwrap();
    assert_eq!(y[0], 0.5);
    assert_eq!(i.completed_integrator_step().unwrap(), (false, false));
    // Bad arguments: each refused, naming the call and the argument, and
    // nothing changed.
    assert_eq!(
        refused(i.set_continuous_states(&[0.0; 3])),
        "fmi2SetContinuousStates: nx is 3, but the model has 4 continuous states"
    );
    assert_eq!(
        refused(i.set_continuous_states(&[0.0, f64::NAN, 0.0, 0.0])),
        "fmi2SetContinuousStates: the continuous state at index 1 would be set to NaN, which is not finite; nothing was set"
    );
    assert_eq!(
        refused(i.get_derivatives(&mut [0.0; 5])),
        "fmi2GetDerivatives: nx is 5, but the model has 4 continuous states"
    );
    assert_eq!(
        refused(i.get_event_indicators(&mut [0.0; 1])),
        "fmi2GetEventIndicators: ni is 1, but the model has 0 event indicators"
    );
    assert_eq!(
        refused(i.set_time(f64::NAN)),
        "fmi2SetTime: time NaN is not finite"
    );
    i.get_continuous_states(&mut back).unwrap();
    assert_eq!(back, x, "refused calls change nothing");
    assert_eq!(
        refused(i.new_discrete_states()),
        "fmi2NewDiscreteStates is not allowed in state 'continuous-time mode' (allowed in: event mode)"
    );
    // Inside the steps it completed an integrator may revisit earlier
    // times (to locate an event, to interpolate); not before the last
    // event.
    i.set_time(0.3).unwrap();
    i.set_time(0.2).unwrap();
    i.set_time(0.26).unwrap();
    i.enter_event_mode().unwrap();
    i.new_discrete_states().unwrap();
    i.enter_continuous_time_mode().unwrap();
    assert_eq!(
        refused(i.set_time(0.25)),
        "fmi2SetTime: time 0.25 goes back before 0.26, the last event"
    );
    i.terminate().unwrap();
    // A Co-Simulation instance refuses the ME calls.
    let mut cs = fmu.instantiate("cs", false).unwrap();
    cs.setup_experiment(0.0, None).unwrap();
    cs.enter_initialization_mode().unwrap();
    cs.exit_initialization_mode().unwrap();
    assert_eq!(
        refused(cs.set_time(0.0)),
        "fmi2SetTime is a Model Exchange function, but the instance was created for Co-Simulation"
    );
    // A saved ME state restores the states.
    let mut j = me_instance(&fmu);
    j.new_discrete_states().unwrap();
    j.enter_continuous_time_mode().unwrap();
    j.set_continuous_states(&x).unwrap();
    let saved = j.save_state().unwrap();
    j.set_continuous_states(&[0.0; 4]).unwrap();
    j.restore_state(&saved).unwrap();
    j.get_continuous_states(&mut back).unwrap();
    assert_eq!(back, x);
}

#[test]
fn the_me_slave_follows_the_state_tables() {
    let fmu = Fmu::open(&fmu_dir().join("Aircraft.fmu")).unwrap();
    let mut i = fmu.instantiate_model_exchange("me", false).unwrap();
    // The nominals may be read from instantiation on.
    let mut n = [0.0; 4];
    i.get_nominals_of_continuous_states(&mut n).unwrap();
    assert_eq!(n, [1.0; 4]);
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    // Not the derivatives nor the nominals in Initialization Mode; the
    // states may be read there.
    let mut dx = [0.0; 4];
    assert_eq!(
        refused(i.get_derivatives(&mut dx)),
        "fmi2GetDerivatives is not allowed in state 'initialization mode' (allowed in: event mode, continuous-time mode, terminated, error)"
    );
    assert_eq!(
        refused(i.get_nominals_of_continuous_states(&mut n)),
        "fmi2GetNominalsOfContinuousStates is not allowed in state 'initialization mode' (allowed in: instantiated, event mode, continuous-time mode, terminated, error)"
    );
    i.get_continuous_states(&mut dx).unwrap();
    i.exit_initialization_mode().unwrap();
    // Continuous-Time Mode only after the event iteration, after
    // initialisation and after every event.
    let incomplete = "fmi2EnterContinuousTimeMode: the event iteration is not complete: call fmi2NewDiscreteStates until it needs no more";
    assert_eq!(refused(i.enter_continuous_time_mode()), incomplete);
    i.new_discrete_states().unwrap();
    i.enter_continuous_time_mode().unwrap();
    i.enter_event_mode().unwrap();
    assert_eq!(refused(i.enter_continuous_time_mode()), incomplete);
    i.new_discrete_states().unwrap();
    i.enter_continuous_time_mode().unwrap();
    // A Co-Simulation instance's state does not restore into a Model
    // Exchange one (it would leave it in a Co-Simulation phase).
    let cs = integration_tests::started(&fmu, "cs");
    let api = fmu.api();
    let mut state: fmi2::types::fmi2FMUstate = std::ptr::null_mut();
    // SAFETY: live instances of this binary; `state` is written by the
    // FMU and freed below by the instance that made it.
    unsafe {
        assert_eq!(
            (api.get_fmu_state.unwrap())(cs.raw(), &mut state),
            fmi2Status::fmi2OK
        );
        assert_eq!(
            (api.set_fmu_state.unwrap())(i.raw(), state),
            fmi2Status::fmi2Error
        );
    }
    assert_eq!(
        i.take_log().last().unwrap().message,
        "fmi2SetFMUstate: the state is in the step complete phase, which a Model Exchange instance cannot be restored to"
    );
    // SAFETY: the state was made by `cs`.
    unsafe {
        (api.free_fmu_state.unwrap())(cs.raw(), &mut state);
    }
}
