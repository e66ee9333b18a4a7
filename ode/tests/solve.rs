//! Both methods against exact solutions: scalar decay, the harmonic
//! oscillator through the interpolant, random stable linear systems
//! against the matrix exponential, a stiff system, the step limit, and
//! the errors.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{DMatrix, DVector};
use ode::{Error, Method, Solver, ToleranceError, Tolerances};
use proptest::prelude::*;

const METHODS: [Method; 2] = [Method::Dopri5, Method::Rosenbrock23];

/// Integrates `rhs` from `x0` at 0 to `t_end`; the final state and the
/// solver.
fn solve<R: ode::Rhs>(
    method: Method,
    rtol: f64,
    atol: f64,
    x0: &[f64],
    t_end: f64,
    rhs: &mut R,
) -> Solver
where
    R::Error: std::fmt::Debug,
{
    let tol = Tolerances::new(rtol, vec![atol; x0.len()]).unwrap();
    let mut s = Solver::new(method, tol, 0.0, x0, t_end, rhs).unwrap();
    while s.t() < t_end {
        s.step(rhs, t_end).unwrap();
    }
    assert_eq!(s.t(), t_end, "the last step ends on the limit exactly");
    s
}

fn linear(a: DMatrix<f64>) -> impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), ()> {
    move |_t, x, dx| {
        let y = &a * DVector::from_column_slice(x);
        dx.copy_from_slice(y.as_slice());
        Ok(())
    }
}

#[test]
fn scalar_decay_to_the_tolerance() {
    // x' = -2x, x(0) = 1: x(3) = e^-6. The second-order method's global
    // error is the sum of a thousand local ones.
    let exact = (-6.0f64).exp();
    for (method, rtol, bound) in [
        (Method::Dopri5, 1e-10, 1e-11),
        (Method::Rosenbrock23, 1e-8, 5e-8),
    ] {
        let mut rhs = |_t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), ()> {
            dx[0] = -2.0 * x[0];
            Ok(())
        };
        let s = solve(method, rtol, rtol * 1e-2, &[1.0], 3.0, &mut rhs);
        let err = (s.x()[0] - exact).abs();
        assert!(err < bound, "{}: error {err:e}", method.name());
    }
}

#[test]
fn error_and_work_scale_with_the_order() {
    // The harmonic oscillator over five periods at tolerances two decades
    // apart. With the error per step held to the tolerance, a method of
    // order p takes 10^(2/(p+1)) times the steps and its global error
    // falls by 10^(2p/(p+1)): dopri5 (steered at order 4, propagating
    // order 5) 2.5 and 100, rosenbrock23 (order 2) 4.6 and 21.5.
    for (method, steps_ratio, error_ratio) in [
        (Method::Dopri5, 2.5, 100.0),
        (Method::Rosenbrock23, 4.64, 21.5),
    ] {
        let run = |rtol: f64| {
            let mut rhs = |_t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), ()> {
                dx[0] = x[1];
                dx[1] = -x[0];
                Ok(())
            };
            let t_end = 10.0 * std::f64::consts::PI;
            let s = solve(method, rtol, rtol, &[1.0, 0.0], t_end, &mut rhs);
            let err = (s.x()[0] - 1.0).abs().max(s.x()[1].abs());
            (err, s.stats().steps as f64)
        };
        let (e1, n1) = run(1e-6);
        let (e2, n2) = run(1e-8);
        let name = method.name();
        assert!(
            (n2 / n1 / steps_ratio - 1.0).abs() < 0.15,
            "{name}: {n1} then {n2} steps"
        );
        assert!(
            (e1 / e2 / error_ratio).ln().abs() < 2f64.ln(),
            "{name}: error {e1:e} then {e2:e}"
        );
    }
}

#[test]
fn the_interpolant_is_as_accurate_as_the_steps() {
    // Inside every step of the oscillator, the interpolated state is no
    // further from the exact one than the states at the steps' ends are
    // (plus a local error's worth).
    for (method, rtol) in [(Method::Dopri5, 1e-9), (Method::Rosenbrock23, 1e-7)] {
        let mut rhs = |_t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), ()> {
            dx[0] = x[1];
            dx[1] = -x[0];
            Ok(())
        };
        let tol = Tolerances::new(rtol, vec![rtol; 2]).unwrap();
        let mut s = Solver::new(method, tol, 0.0, &[1.0, 0.0], 6.0, &mut rhs).unwrap();
        assert_eq!(s.last_step(), None);
        let off = |t: f64, x: &[f64]| (x[0] - t.cos()).abs().max((x[1] + t.sin()).abs());
        let (mut inside, mut ends): (f64, f64) = (0.0, 0.0);
        let mut out = [0.0; 2];
        while s.t() < 6.0 {
            let step = s.step(&mut rhs, 6.0).unwrap();
            assert_eq!(s.last_step(), Some((step.t0, step.t1)));
            for k in 1..4 {
                let t = step.t0 + (step.t1 - step.t0) * k as f64 / 4.0;
                s.interpolate(t, &mut out);
                inside = inside.max(off(t, &out));
            }
            ends = ends.max(off(step.t1, s.x()));
            // The step's end is the step's own value.
            s.interpolate(step.t1, &mut out);
            assert_eq!(out, [s.x()[0], s.x()[1]]);
        }
        assert!(
            inside <= ends + 10.0 * rtol,
            "{}: {inside:e} inside the steps, {ends:e} at their ends",
            method.name()
        );
    }
}

#[test]
fn a_stiff_system_takes_few_rosenbrock_steps() {
    // Eigenvalues -1 and -10 000 (a fast mode decaying in 0.1 ms beside a
    // slow one): x(t) = V diag(e^(lambda t)) V^-1 x0.
    let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 9999.0, -10000.0]);
    let x0 = [1.0, 0.0];
    let t_end = 5.0;
    let exact =
        sampled_data::linalg::expm(&(&a * t_end)).unwrap() * DVector::from_column_slice(&x0);
    let mut steps = Vec::new();
    for method in METHODS {
        let mut rhs = linear(a.clone());
        let s = solve(method, 1e-6, 1e-9, &x0, t_end, &mut rhs);
        for i in 0..2 {
            let err = (s.x()[i] - exact[i]).abs();
            assert!(err < 1e-6, "{} state {i}: error {err:e}", method.name());
        }
        steps.push(s.stats().steps);
    }
    // The explicit pair is held to |h lambda| < 3.3 (thousands of steps);
    // the L-stable method follows the slow mode.
    assert!(steps[0] > 5000, "dopri5 took {} steps", steps[0]);
    assert!(
        steps[1] * 10 < steps[0],
        "rosenbrock23 took {} steps",
        steps[1]
    );
}

#[test]
fn no_evaluation_past_the_limit() {
    for method in METHODS {
        let latest = std::cell::Cell::new(f64::NEG_INFINITY);
        let mut rhs = |t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), ()> {
            latest.set(latest.get().max(t));
            dx[0] = -x[0] + t.sin();
            Ok(())
        };
        let tol = Tolerances::new(1e-6, vec![1e-8]).unwrap();
        let mut s = Solver::new(method, tol, 0.0, &[1.0], 0.37, &mut rhs).unwrap();
        // The last limit is one unit in the last place on: a sliver, taken
        // without evaluating past it.
        for limit in [0.37, 0.5, 2.0, 2.000001, 2.000001f64.next_up()] {
            while s.t() < limit {
                let step = s.step(&mut rhs, limit).unwrap();
                assert!(step.t1 <= limit);
            }
            assert_eq!(s.t(), limit);
            let latest = latest.get();
            assert!(
                latest <= limit,
                "{}: evaluated at {latest} with limit {limit}",
                method.name()
            );
        }
    }
}

#[test]
fn restart_continues_from_new_states() {
    // Halfway the state jumps, as after an event: the solution is then that
    // of the new initial value.
    for method in METHODS {
        let mut rhs = |_t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), ()> {
            dx[0] = -x[0];
            Ok(())
        };
        let tol = Tolerances::new(1e-10, vec![1e-12]).unwrap();
        let mut s = Solver::new(method, tol, 0.0, &[1.0], 1.0, &mut rhs).unwrap();
        while s.t() < 1.0 {
            s.step(&mut rhs, 1.0).unwrap();
        }
        s.restart(&mut rhs, 1.0, &[5.0], 2.0).unwrap();
        assert_eq!(s.last_step(), None);
        while s.t() < 2.0 {
            s.step(&mut rhs, 2.0).unwrap();
        }
        let err = (s.x()[0] - 5.0 * (-1.0f64).exp()).abs();
        assert!(err < 1e-6, "{}: error {err:e}", method.name());
    }
}

#[test]
fn errors_name_what_is_wrong() {
    assert_eq!(
        Tolerances::new(0.0, vec![1.0]).unwrap_err(),
        ToleranceError("the relative tolerance 0 must be in (0, 1)".into())
    );
    assert_eq!(
        Tolerances::new(1e-6, vec![1.0, -1.0]).unwrap_err(),
        ToleranceError(
            "the absolute tolerance of state 1 is -1; it must be finite and positive".into()
        )
    );
    let mut rhs = |_t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), &'static str> {
        dx[0] = x[0] * x[0];
        if x[0] > 1e3 {
            return Err("too big");
        }
        Ok(())
    };
    let tol = Tolerances::new(1e-6, vec![1e-6, 1e-6]).unwrap();
    assert_eq!(
        Solver::new(Method::Dopri5, tol, 0.0, &[1.0], 1.0, &mut rhs).err(),
        Some(Error::Input("2 absolute tolerances for 1 states".into()))
    );
    let tol = Tolerances::new(1e-6, vec![1e-6]).unwrap();
    assert_eq!(
        Solver::new(Method::Dopri5, tol.clone(), 0.0, &[f64::NAN], 1.0, &mut rhs).err(),
        Some(Error::Input("state 0 is NaN at t = 0 s".into()))
    );
    // x' = x^2 from 1 blows up at t = 1: the right-hand side's own error
    // comes back unchanged.
    let mut s = Solver::new(Method::Dopri5, tol, 0.0, &[1.0], 2.0, &mut rhs).unwrap();
    let err = loop {
        match s.step(&mut rhs, 2.0) {
            Ok(_) => continue,
            Err(e) => break e,
        }
    };
    assert_eq!(err, Error::Rhs("too big"));
    assert!(s.t() < 1.0);
    assert_eq!(
        s.step(&mut rhs, s.t()).unwrap_err(),
        Error::Input(format!(
            "the step limit {} s is not after the solver's time {} s",
            s.t(),
            s.t()
        ))
    );
}

#[test]
fn a_singularity_is_step_too_small() {
    // x' = 1 / (1 - t) with no error of its own: NaN and infinity past
    // t = 1 reject every attempt until the step is below what time
    // resolves.
    for method in METHODS {
        let mut rhs = |t: f64, _x: &[f64], dx: &mut [f64]| -> Result<(), ()> {
            dx[0] = if t < 1.0 { 1.0 / (1.0 - t) } else { f64::NAN };
            Ok(())
        };
        let tol = Tolerances::new(1e-6, vec![1e-6]).unwrap();
        let mut s = Solver::new(method, tol, 0.0, &[0.0], 2.0, &mut rhs).unwrap();
        let err = loop {
            match s.step(&mut rhs, 2.0) {
                Ok(_) => continue,
                Err(e) => break e,
            }
        };
        match err {
            Error::StepTooSmall { t, .. } => {
                assert!(
                    (0.99..1.0).contains(&t),
                    "{}: stopped at {t}",
                    method.name()
                )
            }
            other => panic!("{}: {other:?}", method.name()),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random stable systems of up to five states, against the matrix
    /// exponential.
    #[test]
    fn random_stable_linear_systems(
        n in 1usize..6,
        entries in proptest::collection::vec(-1.0f64..1.0, 25),
        x0 in proptest::collection::vec(-1.0f64..1.0, 5),
        method in 0usize..2,
    ) {
        let mut a = DMatrix::from_fn(n, n, |i, j| entries[i * 5 + j]);
        // Shifted left of the spectral radius bound: stable.
        let shift = a.norm() + 0.1;
        for i in 0..n {
            a[(i, i)] -= shift;
        }
        let x0 = &x0[..n];
        let t_end = 2.0;
        let exact = sampled_data::linalg::expm(&(&a * t_end)).unwrap()
            * DVector::from_column_slice(x0);
        let (method, rtol, bound) = [(Method::Dopri5, 1e-10, 1e-8), (Method::Rosenbrock23, 1e-7, 1e-5)][method];
        let mut rhs = linear(a);
        let s = solve(method, rtol, rtol, x0, t_end, &mut rhs);
        for i in 0..n {
            prop_assert!((s.x()[i] - exact[i]).abs() < bound,
                "{} state {i}: {} against {}", method.name(), s.x()[i], exact[i]);
        }
    }
}
