//! Identities that must hold on any stable system, checked on random ones
//! (proptest, 1 to 12 states).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use sampled_data::c2d::{
    discrete_poles, eigenvalues, phi_psi, sort_poles, steady_state_residual, zoh,
    zoh_with_output_delay,
};
use sampled_data::linalg::inverse;
use sampled_data::lyapunov::{
    continuous_residual, discrete_residual, solve_continuous, solve_discrete,
};
use sampled_data::multirate::{
    simulate_law, ClosedLoopProgram, FeedbackGroup, InputGroup, MultirateLaw, ProgramModel,
    Schedule,
};
use sampled_data::noise::van_loan;
use sampled_data::wplane::{to_w, to_w_prime, w_to_z};
use sampled_data::{Complex, Continuous, DMatrix, DVector, Subsystems};

/// A random stable system: entries uniform in [-1, 1], A shifted left by its
/// infinity norm plus a margin, so every eigenvalue has real part < -0.1
/// (Gershgorin), with a spread of time constants.
#[derive(Debug, Clone)]
struct Sys {
    sys: Continuous,
    h: f64,
    extra: Vec<f64>,
}

fn matrix(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(rows, cols, &v[..rows * cols])
}

fn stable_system() -> impl Strategy<Value = Sys> {
    (1usize..=12, 1usize..=3, 1usize..=3, 0.005f64..0.2).prop_flat_map(|(n, m, p, h)| {
        let len = n * n + n * m + p * n + p * m;
        (
            prop::collection::vec(-1.0f64..1.0, len),
            prop::collection::vec(-1.0f64..1.0, 64 + 4 * n * n),
            0.1f64..3.0,
        )
            .prop_map(move |(v, extra, scale)| {
                let mut a = matrix(n, n, &v) * scale;
                let shift = a
                    .row_iter()
                    .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
                    .fold(0.0, f64::max)
                    + 0.1;
                for i in 0..n {
                    a[(i, i)] -= shift;
                }
                let mut k = n * n;
                let b = matrix(n, m, &v[k..]);
                k += n * m;
                let c = matrix(p, n, &v[k..]);
                k += p * n;
                let d = matrix(p, m, &v[k..]);
                Sys {
                    sys: Continuous::new(a, b, c, d).unwrap(),
                    h,
                    extra,
                }
            })
    })
}

fn close(
    what: &str,
    got: &DMatrix<f64>,
    want: &DMatrix<f64>,
    rel: f64,
) -> Result<(), TestCaseError> {
    let scale = want.amax().max(got.amax()).max(1e-300);
    let err = (got - want).amax() / scale;
    prop_assert!(
        err <= rel,
        "{what}: relative error {err:e} > {rel:e}\ngot {got:.6}want {want:.6}"
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    #[test]
    fn c2d_steady_state_and_eigenvalue_maps(s in stable_system()) {
        let (a, b) = (s.sys.a(), s.sys.b());
        let (phi, psi) = phi_psi(a, b, s.h).unwrap();
        prop_assert!(steady_state_residual(a, b, &phi, &psi).unwrap() < 1e-13);
        let n = a.nrows();
        let id = DMatrix::<f64>::identity(n, n);
        let dc_cont = -inverse(a, "A", "").unwrap() * b;
        let dc_disc = inverse(&(&id - &phi), "I - Phi", "").unwrap() * &psi;
        close("steady-state gain", &dc_disc, &dc_cont, 1e-8)?;
        let mut zs = eigenvalues(&phi, "Phi").unwrap();
        let mut mapped = discrete_poles(&eigenvalues(a, "A").unwrap(), s.h).unwrap();
        sort_poles(&mut zs);
        sort_poles(&mut mapped);
        for (z, w) in zs.iter().zip(&mapped) {
            prop_assert!((z - w).norm() < 1e-9, "{} vs {}", z, w);
        }
    }

    #[test]
    fn non_synchronous_output_is_the_output_delta_later(s in stable_system(), frac in 0.0f64..0.99) {
        let delta = frac * s.h;
        let d = zoh_with_output_delay(&s.sys, s.h, delta).unwrap();
        let x0 = matrix(s.sys.states(), 1, &s.extra);
        let u = matrix(s.sys.inputs(), 1, &s.extra[20..]);
        let y = d.c() * &x0 + d.d() * &u;
        // Direct: advance by delta with the input held, then read y = C x + D u.
        let xd = if delta > 0.0 {
            let (pd, qd) = phi_psi(s.sys.a(), s.sys.b(), delta).unwrap();
            pd * &x0 + qd * &u
        } else {
            x0.clone()
        };
        let want = s.sys.c() * &xd + s.sys.d() * &u;
        // The output is a sum whose terms may cancel: rounding is relative
        // to the terms' magnitudes, not to the (possibly tiny) result.
        let terms = s.sys.c().abs() * xd.abs() + s.sys.d().abs() * u.abs();
        let err = (&y - &want).amax();
        prop_assert!(
            err <= 1e-12 * terms.amax().max(1e-300),
            "y(t + Delta): error {err:e} against terms of size {:e}\ngot {y:.6}want {want:.6}",
            terms.amax()
        );
    }

    #[test]
    fn subsystem_assembly_recovers_the_quadruple(s in stable_system()) {
        let (a, b, c, d) = (s.sys.a(), s.sys.b(), s.sys.c(), s.sys.d());
        let (n, p) = (a.nrows(), c.nrows());
        let e = &s.extra;
        // Small couplings keep the implicit system well posed.
        let fxd = matrix(n, n, e) * 0.2;
        let fy = matrix(n, p, &e[3..]) * 0.2;
        let gxd = matrix(p, n, &e[7..]) * 0.2;
        let gy = matrix(p, p, &e[11..]) * 0.2;
        let idn = DMatrix::<f64>::identity(n, n);
        let idp = DMatrix::<f64>::identity(p, p);
        let sub = Subsystems {
            fx: (&idn - &fxd) * a - &fy * c,
            fu: (&idn - &fxd) * b - &fy * d,
            gx: (&idp - &gy) * c - &gxd * a,
            gu: (&idp - &gy) * d - &gxd * b,
            fxd, fy, gxd, gy,
        };
        let got = sub.assemble().unwrap();
        close("A", got.a(), a, 1e-11)?;
        close("B", got.b(), b, 1e-11)?;
        close("C", got.c(), c, 1e-11)?;
        close("D", got.d(), d, 1e-11)?;
    }

    #[test]
    fn program_model_equals_stepping_the_base_model(s in stable_system(), mults in prop::collection::vec(1usize..=4, 3)) {
        let sys = &s.sys;
        let m = sys.inputs();
        // Input i goes to its own group with multiple mults[i].
        let groups = (0..m).map(|i| InputGroup { multiple: mults[i], inputs: vec![i] }).collect();
        let schedule = Schedule::new(s.h / 4.0, groups, m).unwrap();
        let model = ProgramModel::new(sys, &schedule).unwrap();
        let stacked = model.stacked();
        let u_rho: Vec<f64> = (0..stacked.len()).map(|i| s.extra[(i * 7) % s.extra.len()]).collect();
        let x0 = matrix(sys.states(), 1, &s.extra[5..]);
        let base = zoh(sys, schedule.base_period()).unwrap();
        let rho = schedule.frames();
        let mut x = x0.clone();
        let mut y_last = DMatrix::zeros(sys.outputs(), 1);
        for k in 0..rho {
            // The held input at frame k: each input's latest sample.
            let mut u = DMatrix::zeros(m, 1);
            for (col, e) in stacked.iter().enumerate() {
                let n_l = schedule.groups()[e.group].multiple;
                if e.first_frame <= k && k < e.first_frame + n_l {
                    u[(e.input, 0)] = u_rho[col];
                }
            }
            if k == rho - 1 {
                y_last = base.c() * &x + base.d() * &u;
            }
            x = base.phi() * &x + base.psi() * &u;
        }
        let u_rho = DMatrix::from_column_slice(u_rho.len(), 1, &u_rho);
        close("x(rho)", &(&model.phi_p * &x0 + &model.lambda_p * &u_rho), &x, 1e-11)?;
        close("y(rho - 1)", &(&model.x_p * &x0 + &model.theta_p * &u_rho), &y_last, 1e-11)?;
    }

    #[test]
    fn closed_loop_program_equals_stepping_the_base_rate_loop(
        s in stable_system(),
        mults in prop::collection::vec(1usize..=4, 1..=3),
        delay in 0usize..=2,
        commands in 1usize..=2,
    ) {
        let sys = &s.sys;
        let (n, m) = (sys.states(), sys.inputs());
        let e = &s.extra;
        let groups: Vec<FeedbackGroup> = mults.iter().enumerate().map(|(g, &multiple)| FeedbackGroup {
            multiple,
            gain: matrix(m, n, &e[g * 3..]) * 0.3,
            mixing: matrix(m, commands, &e[40 + g..]),
        }).collect();
        let hold: Vec<usize> = (0..m).map(|i| 1 + (i + delay) % 3).collect();
        let law = MultirateLaw::new(s.h / 2.0, groups, delay).unwrap().with_input_hold(hold).unwrap();
        let cl = ClosedLoopProgram::new(sys, &law).unwrap();
        let rho = law.frames();
        let x0 = DVector::from_column_slice(&e[9..9 + n]);
        // Two program periods, so pending (delayed) inputs cross a boundary.
        let v: Vec<DVector<f64>> = (0..2 * rho)
            .map(|k| DVector::from_fn(commands, |i, _| e[(k * 5 + i * 3) % e.len()]))
            .collect();
        let states = simulate_law(sys, &law, &x0, &v).unwrap();
        let mut z = DVector::zeros(n + delay * m);
        z.rows_mut(0, n).copy_from(&x0);
        for period in 0..2 {
            let mut stacked = DVector::zeros(rho * commands);
            for k in 0..rho {
                stacked.rows_mut(k * commands, commands).copy_from(&v[period * rho + k]);
            }
            z = &cl.phi_cl * &z + &cl.gamma_cl * stacked;
            let want = &states[(period + 1) * rho];
            let got = z.rows(0, n).into_owned();
            let err = (&got - want).amax() / want.amax().max(1e-300);
            prop_assert!(err < 1e-10, "period {}: relative error {:e}", period, err);
        }
    }

    #[test]
    fn w_and_w_prime_round_trips(s in stable_system()) {
        let d = zoh(&s.sys, s.h).unwrap();
        for model in [to_w(&d).unwrap(), to_w_prime(&d).unwrap()] {
            let back = model.to_discrete().unwrap();
            close("Phi", back.phi(), d.phi(), 1e-12)?;
            close("Psi", back.psi(), d.psi(), 1e-11)?;
            close("C_D", back.c(), d.c(), 1e-15)?;
            close("D_D", back.d(), d.d(), 1e-11)?;
        }
    }

    #[test]
    fn w_transfer_equals_z_transfer_at_the_mapped_point(s in stable_system(), re in -2.0f64..2.0, im in -2.0f64..2.0) {
        let d = zoh(&s.sys, s.h).unwrap();
        let w = Complex::new(re, im);
        prop_assume!((w - 1.0).norm() > 1e-3);
        let gw = to_w(&d).unwrap().transfer_at(w).unwrap();
        let gz = d.transfer_at(w_to_z(w)).unwrap();
        let err = (&gw - &gz).iter().map(|c| c.norm()).fold(0.0, f64::max);
        let scale = gz.iter().map(|c| c.norm()).fold(1e-300, f64::max);
        prop_assert!(err / scale < 1e-9, "relative error {:e}", err / scale);
    }

    #[test]
    fn van_loan_covariance_satisfies_its_lyapunov_identity(s in stable_system()) {
        let (a, b) = (s.sys.a(), s.sys.b());
        let m = b.ncols();
        let l = matrix(m, m, &s.extra);
        let qc = &l * l.transpose();
        let (phi, qd) = van_loan(a, b, &qc, s.h).unwrap();
        let q = b * &qc * b.transpose();
        let lhs = a * &qd + &qd * a.transpose();
        let rhs = &phi * &q * phi.transpose() - &q;
        let scale = q.amax().max(a.amax() * qd.amax());
        prop_assert!((lhs - rhs).amax() / scale < 1e-11);
        let (phi2, _) = phi_psi(a, b, s.h).unwrap();
        close("Phi from Van Loan", &phi, &phi2, 1e-13)?;
    }

    #[test]
    fn lyapunov_residuals_are_tiny(s in stable_system()) {
        let a = s.sys.a();
        let n = a.nrows();
        let l = matrix(n, n, &s.extra);
        let q = &l * l.transpose() + DMatrix::identity(n, n) * 0.1;
        let x = solve_continuous(a, &q).unwrap();
        prop_assert!(continuous_residual(a, &q, &x) < 1e-10);
        let phi = zoh(&s.sys, s.h).unwrap().phi().clone();
        let xd = solve_discrete(&phi, &q).unwrap();
        prop_assert!(discrete_residual(&phi, &q, &xd) < 1e-10);
    }

    #[test]
    fn input_delay_augmentation_applies_the_previous_input(s in stable_system()) {
        let d = zoh(&s.sys, s.h).unwrap();
        let aug = d.with_input_delay();
        let (n, m) = (d.states(), d.inputs());
        let mut x = DVector::from_column_slice(&s.extra[..n]);
        let mut xa = DVector::zeros(n + m);
        xa.rows_mut(0, n).copy_from(&x);
        let mut prev = DVector::zeros(m);
        for k in 0..5 {
            let u = DVector::from_fn(m, |i, _| s.extra[(k * 3 + i + 30) % s.extra.len()]);
            let y = d.output(&x, &prev).unwrap();
            let ya = aug.output(&xa, &u).unwrap();
            prop_assert!((&y - &ya).amax() <= 1e-12 * y.amax().max(1.0));
            x = d.step(&x, &prev).unwrap();
            xa = aug.step(&xa, &u).unwrap();
            prev = u;
        }
    }
}

#[test]
fn lyapunov_handles_two_hundred_states() {
    // Deterministic pseudo-random entries (a simple LCG), stable by shift.
    let n = 200;
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut a = DMatrix::from_fn(n, n, |_, _| next()) / (n as f64).sqrt();
    for i in 0..n {
        a[(i, i)] -= 1.5;
    }
    let l = DMatrix::from_fn(n, n, |_, _| next());
    let q = &l * l.transpose();
    let x = solve_continuous(&a, &q).unwrap();
    assert!(continuous_residual(&a, &q, &x) < 1e-10);
    let (phi, _) = phi_psi(&a, &DMatrix::zeros(n, 1), 0.05).unwrap();
    let xd = solve_discrete(&phi, &q).unwrap();
    assert!(discrete_residual(&phi, &q, &xd) < 1e-10);
}
