//! The design tools on the F-4E and on the study's root-locus example:
//! the proposed sampling policy is the study's, the exact and Euler
//! covariance histories agree to the Euler rule's order and the exact one
//! equals scipy's, the root locus starts at the open-loop poles and equals
//! the closed-loop eigenvalues, the w' poles tend to the s poles as h -> 0,
//! and the transfer-function factors equal scipy's at h = 0.2, 0.3, 0.4.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use std::process::Command;

use sampled_data::c2d::{eigenvalues, zoh};
use sampled_data::design::*;
use sampled_data::noise::{covariance_euler, Resets};
use sampled_data::{Complex, Continuous, DMatrix};

fn f4e() -> (DMatrix<f64>, DMatrix<f64>) {
    (
        DMatrix::from_row_slice(
            4,
            4,
            &[
                -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0,
                0.0, 1.0, 0.0,
            ],
        ),
        DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]),
    )
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// The thresholds `dfc design policy` documents for the F-4E with
/// Qc = 0.1 I: variances of u (m/s)^2, w (m/s)^2, q (rad/s)^2, theta rad^2.
const THRESHOLDS: [f64; 4] = [0.01, 200.0, 7.0, 0.04];

fn python(args: &[&str]) -> String {
    let py = common::python();
    let script =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/design_peer.py");
    let out = Command::new(py).arg(script).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn the_f4e_policy_is_the_studys() {
    let (a, b) = f4e();
    let qc = DMatrix::identity(2, 2) * 0.1;
    let (states, inputs) = (names(&["u", "w", "q", "theta"]), names(&["eta", "thrust"]));
    let problem = PolicyProblem {
        states: &states,
        inputs: &inputs,
        a: &a,
        b: &b,
        qc: &qc,
        thresholds: &THRESHOLDS,
        resolution: 0.0005,
        horizon: 1.0,
        base: None,
    };
    let p = problem.propose().unwrap();
    // w, q and the elevator fast (12.5 ms); u, theta and thrust slow (50 ms).
    assert_eq!(p.base, 0.0125);
    assert_eq!(p.state_multiples, [4, 1, 1, 4]);
    assert_eq!(p.input_multiples, [1, 4]);
    for (t, lo, hi) in [
        (p.state_times[1], 0.0125, 0.025),
        (p.state_times[2], 0.0125, 0.025),
        (p.state_times[0], 0.05, 0.1),
        (p.state_times[3], 0.05, 0.1),
    ] {
        assert!(t > lo && t < hi, "{:?}", p.state_times);
    }
    // Under the policy (rows and columns reset when sampled) no state's
    // variance exceeds what the designer accepts.
    let h = policy_history(&problem, &p).unwrap();
    for i in 0..4 {
        let peak = h.variances.iter().map(|v| v[i]).fold(0.0, f64::max);
        assert!(
            peak <= THRESHOLDS[i],
            "state {i}: {peak} > {}",
            THRESHOLDS[i]
        );
        assert!(peak > 0.0, "state {i}: the noise must show");
    }
    // The exact open-loop variances equal scipy's Van Loan propagation.
    let theirs: Vec<Vec<f64>> = python(&["covariance"])
        .lines()
        .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
        .collect();
    for (t, want) in [0.0125, 0.05].iter().zip(&theirs) {
        let ours = variance_at(&p.history, *t).unwrap();
        for i in 0..4 {
            let rel = (ours[i] - want[i]).abs() / want[i];
            assert!(
                rel < 1e-10,
                "t = {t}, state {i}: {} vs {}",
                ours[i],
                want[i]
            );
        }
    }
    // The variance of w at 12.5 ms with Qc = 0.1 I (the check).
    let w = variance_at(&p.history, 0.0125).unwrap()[1];
    assert!((w - 66.3432).abs() < 1e-3, "{w}");
}

#[test]
fn exact_and_euler_histories_agree_to_the_euler_rules_order() {
    let (a, b) = f4e();
    let q = &b * DMatrix::identity(2, 2) * 0.1 * b.transpose();
    let g0 = DMatrix::zeros(4, 4);
    let (rec, n) = (0.0025, 20);
    let exact =
        sampled_data::noise::covariance_exact(&a, &q, &g0, rec, n, &Resets::none(4)).unwrap();
    let euler = covariance_euler(&a, &q, &g0, rec, n, &Resets::none(4)).unwrap();
    // The study's step dt = 1 / (2 |A|_F 10^4): first order, so relative
    // errors of a few times dt |A|_F = 5e-5 (bound: ten times).
    let mut worst: f64 = 0.0;
    for (x, y) in exact.variances.iter().zip(&euler.variances).skip(1) {
        for i in 0..4 {
            worst = worst.max((x[i] - y[i]).abs() / x[i]);
        }
    }
    assert!(
        worst < 5e-4 && worst > 1e-8,
        "worst relative difference {worst:e}"
    );
}

#[test]
fn a_threshold_never_reached_is_refused_with_the_state_named() {
    let (a, b) = f4e();
    let qc = DMatrix::identity(2, 2) * 0.1;
    let (states, inputs) = (names(&["u", "w", "q", "theta"]), names(&["eta", "thrust"]));
    let thresholds = [0.01, 200.0, 7.0, 1e6];
    let problem = PolicyProblem {
        states: &states,
        inputs: &inputs,
        a: &a,
        b: &b,
        qc: &qc,
        thresholds: &thresholds,
        resolution: 0.0005,
        horizon: 0.5,
        base: None,
    };
    let e = problem.propose().unwrap_err().to_string();
    assert!(
        e.starts_with("threshold of state 'theta': is never reached within the horizon of 0.5 s (the variance ends at "),
        "{e}"
    );
    assert!(
        e.ends_with("< 1.0000e6): raise the horizon or lower the threshold"),
        "{e}"
    );
}

#[test]
fn boundaries_of_the_f4e_short_period_match_the_study() {
    let (a, _) = f4e();
    let b = boundaries(&a, &sampled_data::analysis::MarginRule::default()).unwrap();
    // The short period first (the fastest mode): h <= 0.1014 s by the
    // angle part of the rule.
    let sp = b[0];
    assert!((sp.s.im - 7.745).abs() < 1e-3, "{:?}", sp.s);
    assert!((sp.by_angle.unwrap() - 0.1014).abs() < 1e-4);
    assert!((sp.nyquist.unwrap() - std::f64::consts::PI / sp.s.im).abs() < 1e-15);
}

/// (s + 10) / (s (s^2 + 4 s + 25)) in controllable form, output y = x1 + ...
fn example() -> Continuous {
    Continuous::new(
        DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -25.0, -4.0]),
        DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]),
        DMatrix::from_row_slice(1, 3, &[10.0, 1.0, 0.0]),
        DMatrix::zeros(1, 1),
    )
    .unwrap()
}

fn sorted(mut v: Vec<Complex<f64>>) -> Vec<Complex<f64>> {
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    v
}

/// Same multiset of roots to `tol`: each root of `a` matched to the
/// nearest unmatched root of `b`.
fn close(a: &[Complex<f64>], b: &[Complex<f64>], tol: f64) -> bool {
    let mut left: Vec<Complex<f64>> = b.to_vec();
    a.len() == b.len()
        && a.iter().all(|x| {
            let k = (0..left.len())
                .min_by(|&i, &j| (left[i] - x).norm().total_cmp(&(left[j] - x).norm()));
            match k {
                Some(k) if (left[k] - x).norm() < tol => {
                    left.swap_remove(k);
                    true
                }
                _ => false,
            }
        })
}

#[test]
fn transfer_function_factors_equal_scipys_for_the_studys_example() {
    let sys = example();
    for h in [0.2, 0.3, 0.4] {
        let ch = channel(&sys, 0, 0, h).unwrap();
        let text = python(&["factors", &h.to_string()]);
        let mut lines = text.lines();
        let gain: f64 = lines.next().unwrap().parse().unwrap();
        let parse = |l: &str| -> Vec<Complex<f64>> {
            let v: Vec<f64> = l.split(' ').skip(1).map(|x| x.parse().unwrap()).collect();
            v.chunks(2).map(|c| Complex::new(c[0], c[1])).collect()
        };
        let (zeros, poles) = (parse(lines.next().unwrap()), parse(lines.next().unwrap()));
        assert!(
            (ch.z.gain - gain).abs() < 1e-10 * gain.abs(),
            "h = {h}: {} vs {gain}",
            ch.z.gain
        );
        assert!(
            close(&ch.z.zeros, &zeros, 1e-8),
            "h = {h}: {:?} vs {zeros:?}",
            ch.z.zeros
        );
        assert!(
            close(&ch.z.poles, &poles, 1e-10),
            "h = {h}: {:?} vs {poles:?}",
            ch.z.poles
        );
        // The w and w' factors reproduce G_z((1 + w) / (1 - w)).
        for scale in [1.0, 2.0 / h] {
            let f = map_factors(&ch, scale);
            assert_eq!(f.zeros.len(), 3, "two finite zeros and one at w = 1");
            let w = Complex::new(0.2, 0.7) * scale;
            let z = (Complex::new(1.0, 0.0) + w / scale) / (Complex::new(1.0, 0.0) - w / scale);
            let gz = zoh(&sys, h).unwrap().transfer_at(z).unwrap()[(0, 0)];
            let gw = f
                .zeros
                .iter()
                .fold(Complex::new(f.gain, 0.0), |acc, q| acc * (w - q))
                / f.poles
                    .iter()
                    .fold(Complex::new(1.0, 0.0), |acc, p| acc * (w - p));
            assert!(
                (gz - gw).norm() < 1e-9 * gz.norm(),
                "h = {h}, scale {scale}: {gz} vs {gw}"
            );
        }
    }
}

#[test]
fn the_root_locus_starts_at_the_open_loop_poles_and_equals_the_closed_loop_eigenvalues() {
    let (a, b) = f4e();
    let sys = Continuous::with_state_output(a, b).unwrap();
    let periods = [0.0125, 0.05];
    let gains: Vec<f64> = (0..50).map(|k| -0.5 + 0.04 * k as f64).collect();
    let mut with_zero = vec![0.0];
    with_zero.extend(&gains);
    let locus = root_locus(&sys, 0, 2, &periods, &with_zero).unwrap();
    for (ip, &h) in periods.iter().enumerate() {
        let d = zoh(&sys, h).unwrap();
        assert!(close(
            &locus[ip][0],
            &eigenvalues(d.phi(), "Phi").unwrap(),
            1e-12
        ));
        for (ik, &k) in with_zero.iter().enumerate() {
            // u_eta = v - K q: Phi - psi_eta K c_q.
            let mut kk = DMatrix::zeros(2, 4);
            kk[(0, 2)] = k;
            let cl = eigenvalues(&(d.phi() - d.psi() * kk), "cl").unwrap();
            assert!(
                close(&locus[ip][ik], &cl, 1e-11),
                "h = {h}, K = {k}: {:?} vs {cl:?}",
                locus[ip][ik]
            );
        }
    }
}

#[test]
fn w_prime_poles_tend_to_the_s_poles_as_the_period_shrinks() {
    let sys = example();
    let s = sorted(eigenvalues(sys.a(), "A").unwrap());
    let mut last = f64::INFINITY;
    for h in [0.1, 0.01, 0.001] {
        let f = map_factors(&channel(&sys, 0, 0, h).unwrap(), 2.0 / h);
        let err = sorted(f.poles)
            .iter()
            .zip(&s)
            .map(|(p, q)| (p - q).norm())
            .fold(0.0, f64::max);
        // Tustin's map is second order: the error falls as h^2.
        assert!(err < last / 50.0, "h = {h}: {err} after {last}");
        last = err;
    }
    assert!(last < 1e-4, "{last}");
}

#[test]
fn bad_channel_and_gain_arguments_are_refused() {
    let sys = example();
    assert_eq!(
        channel(&sys, 1, 0, 0.1).unwrap_err().to_string(),
        "channel: input 1 / output 0 out of range (1 inputs, 1 outputs)"
    );
    let e = channel(&sys, 0, 0, -0.1).unwrap_err().to_string();
    assert!(e.contains("-0.1"), "{e}");
    assert_eq!(
        root_locus(&sys, 0, 0, &[0.1], &[1.0, f64::NAN])
            .unwrap_err()
            .to_string(),
        "gains: gain 1 is NaN, not a finite number"
    );
}

#[test]
fn pole_placement_puts_the_poles_where_asked_and_agrees_with_scipy() {
    let (a, b) = f4e();
    let text = python(&["place"]);
    let mut lines = text.lines();
    let theirs: Vec<f64> = lines
        .next()
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    // Single input: the placement is unique, so the gains must agree.
    let b1 = b.columns(0, 1).into_owned();
    let want = [
        Complex::new(-3.0, 2.0),
        Complex::new(-3.0, -2.0),
        Complex::new(-0.5, 0.0),
        Complex::new(-0.6, 0.0),
    ];
    let h = place_poles(&a, &b1, &want).unwrap();
    for (k, t) in theirs.iter().enumerate() {
        assert!(
            (h[(0, k)] - t).abs() < 1e-8 * t.abs().max(1.0),
            "gain {k}: {} vs {t}",
            h[(0, k)]
        );
    }
    let got = eigenvalues(&(&a - &b1 * &h), "cl").unwrap();
    assert!(close(&got, &want, 1e-8), "{got:?}");
    // Two inputs: the poles where asked; scipy (Tits-Yang) places the same
    // (the gains differ: with several inputs the placement is not unique).
    let want = [
        Complex::new(-4.0, 3.0),
        Complex::new(-4.0, -3.0),
        Complex::new(-0.8, 0.0),
        Complex::new(-1.1, 0.0),
    ];
    let h = place_poles(&a, &b, &want).unwrap();
    let got = eigenvalues(&(&a - &b * &h), "cl").unwrap();
    assert!(close(&got, &want, 1e-8), "{got:?}");
    let v: Vec<f64> = lines
        .next()
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    let scipy: Vec<Complex<f64>> = v.chunks(2).map(|c| Complex::new(c[0], c[1])).collect();
    assert!(close(&scipy, &want, 1e-8));
    // Both robust methods end at nearly the same well-conditioned
    // eigenvector set, hence nearly the same gain.
    let g: Vec<f64> = lines
        .next()
        .unwrap()
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    let theirs = DMatrix::from_row_slice(2, 4, &g);
    let rel = (&h - &theirs).norm() / theirs.norm();
    assert!(rel < 1e-3, "relative difference {rel:e}: {h} vs {theirs}");
    // Bad requests.
    assert_eq!(
        place_poles(&a, &b, &want[..3]).unwrap_err().to_string(),
        "poles: 3 poles for 4 states"
    );
    let unpaired = [
        Complex::new(-4.0, 3.0),
        Complex::new(-1.0, 0.0),
        Complex::new(-0.8, 0.0),
        Complex::new(-1.1, 0.0),
    ];
    assert_eq!(
        place_poles(&a, &b, &unpaired).unwrap_err().to_string(),
        "poles: -4+3i has no conjugate in the list: the gain would not be real"
    );
    let triple = [Complex::new(-1.0, 0.0); 4];
    assert_eq!(
        place_poles(&a, &b, &triple).unwrap_err().to_string(),
        "poles: -1+0i is asked 4 times but B has 2 columns: at most 2"
    );
}

#[test]
fn falb_wolovich_decoupling_gives_a_diagonal_closed_loop() {
    let (a, b) = f4e();
    // Outputs theta (relative degree 2) and u (relative degree 1).
    let c = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    let d = DMatrix::zeros(2, 2);
    let dec = decouple(&a, &b, &c, &d, &[vec![-2.0, -3.0], vec![-1.0]]).unwrap();
    assert_eq!(dec.degrees, [2, 1]);
    let ac = &a - &b * &dec.f;
    let bc = &b * &dec.g;
    for s in [
        Complex::new(0.0, 0.0),
        Complex::new(0.0, 0.5),
        Complex::new(-0.3, 2.0),
        Complex::new(0.1, 7.0),
    ] {
        let m = ac.map(|v| Complex::new(-v, 0.0)) + DMatrix::identity(4, 4) * s;
        let inv = m.try_inverse().unwrap();
        let t = c.map(|v| Complex::new(v, 0.0)) * inv * bc.map(|v| Complex::new(v, 0.0));
        let scale = t[(0, 0)].norm().max(t[(1, 1)].norm());
        assert!(
            t[(0, 1)].norm() < 1e-10 * scale && t[(1, 0)].norm() < 1e-10 * scale,
            "s = {s}: {t}"
        );
        // Each channel is the chosen one: 6/((s+2)(s+3)) and 1/(s+1).
        let t11 = Complex::new(6.0, 0.0) / ((s + 2.0) * (s + 3.0));
        let t22 = Complex::new(1.0, 0.0) / (s + 1.0);
        assert!(
            (t[(0, 0)] - t11).norm() < 1e-10 * t11.norm(),
            "s = {s}: {} vs {t11}",
            t[(0, 0)]
        );
        assert!((t[(1, 1)] - t22).norm() < 1e-10 * t22.norm(), "s = {s}");
    }
    assert_eq!(
        decouple(&a, &b, &c, &d, &[vec![-2.0], vec![-1.0]])
            .unwrap_err()
            .to_string(),
        "poles: output 0 has relative degree 2: give it 2 pole(s), got 1"
    );
    // Two outputs steered by the same combination of inputs: B* singular.
    let same = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0]);
    let e = decouple(&a, &b, &same, &d, &[vec![-2.0, -3.0], vec![-1.0, -2.0]])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("B* is singular") || e.contains("cannot be steered independently"),
        "{e}"
    );
}

#[test]
fn discrete_decoupling_is_diagonal_with_unit_dc_gain_and_its_cancelled_zeros_are_the_plants() {
    // The F-4E sampled at 12.5 ms, outputs theta and u: each relative
    // degree 1 in shifts, so the law cancels the two transmission zeros.
    let (a, b) = f4e();
    let plant = Continuous::with_state_output(a, b).unwrap();
    let h = 0.0125;
    let d = zoh(&plant, h).unwrap();
    let c = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
    let poles = [vec![(-2.0f64 * h).exp()], vec![(-h).exp()]];
    let dec = decouple_in(
        Plane::Discrete,
        d.phi(),
        d.psi(),
        &c,
        &DMatrix::zeros(2, 2),
        &poles,
    )
    .unwrap();
    assert_eq!(dec.degrees, [1, 1]);
    let ac = d.phi() - d.psi() * &dec.f;
    let bc = d.psi() * &dec.g;
    for z in [
        Complex::new(1.0, 0.0),
        Complex::from_polar(1.0, 0.3),
        Complex::new(-0.2, 0.9),
    ] {
        let m = ac.map(|v| Complex::new(-v, 0.0)) + DMatrix::identity(4, 4) * z;
        let t = c.map(|v| Complex::new(v, 0.0))
            * m.try_inverse().unwrap()
            * bc.map(|v| Complex::new(v, 0.0));
        // Each channel is (1 - p) / (z - p): unit gain at z = 1.
        for (i, p) in [poles[0][0], poles[1][0]].iter().enumerate() {
            let want = Complex::new(1.0 - p, 0.0) / (z - *p);
            assert!(
                (t[(i, i)] - want).norm() < 1e-9 * want.norm(),
                "z = {z}: {t}"
            );
        }
        assert!(
            t[(0, 1)].norm() < 1e-9 && t[(1, 0)].norm() < 1e-9,
            "z = {z}: {t}"
        );
    }
    // The cancelled zeros make the Rosenbrock matrix of (Phi, Psi, C) lose
    // rank: its determinant vanishes there and not beside them.
    let zeros = cancelled_zeros(d.phi(), d.psi(), &dec, &poles).unwrap();
    assert_eq!(zeros.len(), 2);
    let rosenbrock = |z: Complex<f64>| {
        let mut r = DMatrix::<Complex<f64>>::zeros(6, 6);
        for i in 0..4 {
            for j in 0..4 {
                r[(i, j)] = Complex::new(-d.phi()[(i, j)], 0.0);
            }
            r[(i, i)] += z;
            for j in 0..2 {
                r[(i, 4 + j)] = Complex::new(-d.psi()[(i, j)], 0.0);
                r[(4 + j, i)] = Complex::new(c[(j, i)], 0.0);
            }
        }
        r.determinant().norm()
    };
    for z in &zeros {
        let beside = rosenbrock(z * 1.01 + 0.01);
        assert!(
            rosenbrock(*z) < 1e-7 * beside,
            "{z}: {} vs {beside}",
            rosenbrock(*z)
        );
        assert!(Plane::Discrete.is_stable(*z), "{z}");
    }
    // In continuous time (the w' model's plane) a zero at +160 is not.
    assert!(!Plane::Continuous.is_stable(Complex::new(160.0, 0.0)));
    assert!(Plane::Continuous.is_stable(Complex::new(-1.0, 5.0)));
}
