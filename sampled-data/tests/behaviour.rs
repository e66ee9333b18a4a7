//! Behaviour of the quantiser, the covariance histories, the wordlength
//! relation and the discrete pole parameters against independent
//! computations.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::f64::consts::PI;

use sampled_data::analysis::PoleParameters;
use sampled_data::c2d::phi_psi;
use sampled_data::lyapunov::{solve_continuous, solve_discrete};
use sampled_data::noise::{
    covariance_euler, covariance_exact, study_euler_step, van_loan_q, Resets,
};
use sampled_data::quantise::{wordlength_for, Overflow, Quantiser, Rounding};
use sampled_data::{Complex, DMatrix};

fn ramp(q: &Quantiser, n: usize) -> impl Iterator<Item = f64> + '_ {
    // A slow ramp across the whole range, its increment incommensurate with
    // the step so the errors spread uniformly.
    let span = q.max() - q.min();
    (0..n).map(move |k| q.min() + span * (k as f64 + 0.3137) / n as f64)
}

#[test]
fn nearest_rounding_error_is_uniform_within_half_a_step() {
    for (bits, min, max) in [(8, -1.0, 1.0), (12, -0.5, 2.0), (4, 0.0, 10.0)] {
        let q = Quantiser::new(bits, min, max, Rounding::Nearest, Overflow::Saturate).unwrap();
        assert_eq!(q.step(), (max - min) / 2f64.powi(bits as i32));
        let n = 100_000;
        let (mut sum2, mut count, mut last_code) = (0.0, 0usize, 0u64);
        for x in ramp(&q, n) {
            let s = q.quantise(x).unwrap();
            assert!(s.code >= last_code, "codes must be monotone");
            last_code = s.code;
            if s.overflowed {
                // Only the last half step of the range can round past the top.
                assert!(x >= q.max() - q.step() / 2.0);
                continue;
            }
            let e = s.value - x;
            assert!(
                e.abs() <= q.step() / 2.0 * (1.0 + 1e-12),
                "error {e} at {x}"
            );
            sum2 += e * e;
            count += 1;
        }
        let var = sum2 / count as f64;
        let rel = (var / q.error_variance() - 1.0).abs();
        assert!(rel < 0.02, "W = {bits}: variance off by {rel}");
    }
}

#[test]
fn floor_and_toward_zero_bound_the_error_on_their_side() {
    let f = Quantiser::new(6, -1.0, 1.0, Rounding::Floor, Overflow::Saturate).unwrap();
    let t = Quantiser::new(6, -1.0, 1.0, Rounding::TowardZero, Overflow::Saturate).unwrap();
    for x in ramp(&f, 10_000) {
        let e = f.quantise(x).unwrap().value - x;
        assert!(e <= 0.0 && e > -f.step(), "floor error {e} at {x}");
        let v = t.quantise(x).unwrap().value;
        assert!(
            v.abs() <= x.abs() + 1e-15 && (v - x).abs() < t.step(),
            "toward zero {v} at {x}"
        );
    }
}

#[test]
fn saturation_and_wrap_behave_as_two_s_complement_registers_do() {
    let s = Quantiser::new(3, -1.0, 1.0, Rounding::Nearest, Overflow::Saturate).unwrap();
    let w = Quantiser::new(3, -1.0, 1.0, Rounding::Nearest, Overflow::Wrap).unwrap();
    // q = 0.25; levels -1, -0.75, ..., 0.75 with codes 0..7.
    assert_eq!(s.quantise(5.0).unwrap().code, 7);
    assert!(s.quantise(5.0).unwrap().overflowed);
    assert_eq!(s.quantise(-5.0).unwrap().value, -1.0);
    assert_eq!(s.quantise(0.75).unwrap().code, 7);
    assert!(!s.quantise(0.75).unwrap().overflowed);
    // 1.0 is code 8, which wraps to code 0, i.e. -1.0.
    let x = w.quantise(1.0).unwrap();
    assert_eq!((x.code, x.value, x.overflowed), (0, -1.0, true));
    // -1.25 is code -1, which wraps to code 7, i.e. 0.75.
    let y = w.quantise(-1.25).unwrap();
    assert_eq!((y.code, y.value, y.overflowed), (7, 0.75, true));
    assert_eq!(w.quantise(0.0).unwrap().code, 4);
}

#[test]
fn wordlength_needs_more_bits_at_faster_sampling() {
    let (lambda, sigma) = (-2.149, 1e-3);
    let mut last = f64::INFINITY;
    for h in [0.00125, 0.0125, 0.05, 0.2] {
        let w = wordlength_for(lambda, h, sigma).unwrap();
        assert!(w < last, "bits must fall as h grows");
        last = w;
        // Check against the first-order noise gain it approximates:
        // sigma_x^2 = sigma_W^2 / (1 - a^2) with a = 1 + lambda h.
        let a = 1.0 + lambda * h;
        let sigma_w = 2f64.powf(-w) / 12f64.sqrt();
        let sigma_x = sigma_w / (1.0 - a * a).sqrt();
        assert!((sigma_x / sigma - 1.0).abs() < 1e-12, "h {h}: {sigma_x}");
    }
}

#[test]
fn resonance_parameters_locate_the_peak_of_the_pole_pair() {
    for (r0, phi0) in [(0.9, 0.4), (0.7, 1.2), (0.95, 0.1)] {
        let z0 = Complex::from_polar(r0, phi0);
        let p = PoleParameters::of(z0).unwrap();
        // |H(e^{j phi})| = 1 / |(e^{j phi} - z0)(e^{j phi} - conj z0)|.
        let gain = |phi: f64| {
            let e = Complex::from_polar(1.0, phi);
            1.0 / ((e - z0) * (e - z0.conj())).norm()
        };
        let (mut best, mut arg) = (0.0, 0.0);
        for k in 0..=200_000 {
            let phi = PI * k as f64 / 200_000.0;
            if gain(phi) > best {
                best = gain(phi);
                arg = phi;
            }
        }
        assert!((p.resonance_frequency.unwrap() - arg).abs() < 1e-4, "phi_m");
        assert!(
            (p.resonance_magnification.unwrap() - best / gain(0.0)).abs() < 1e-6,
            "m_z"
        );
        assert!((p.samples_per_cycle.unwrap() - 2.0 * PI / phi0).abs() < 1e-12);
    }
    // On the unit circle the natural frequency is the envelope frequency.
    let p = PoleParameters::of(Complex::from_polar(1.0, 0.3)).unwrap();
    assert!((p.natural_frequency - 0.3).abs() < 1e-7);
    assert_eq!(p.resonance_magnification, None);
}

fn f4e_a() -> DMatrix<f64> {
    DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0, 0.0,
            1.0, 0.0,
        ],
    )
}

fn f4e_q() -> DMatrix<f64> {
    // White noise of intensity 0.1 I through B.
    let b = DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]);
    &b * DMatrix::identity(2, 2) * 0.1 * b.transpose()
}

#[test]
fn euler_history_agrees_with_the_exact_one_to_first_order() {
    let (a, q) = (f4e_a(), f4e_q());
    let dt = study_euler_step(&a).unwrap();
    // 1 / (2 |A|_F 10^4) for the F-4E.
    assert!((dt - 1.0 / (2.0 * a.norm() * 1e4)).abs() < 1e-20);
    let g0 = DMatrix::zeros(4, 4);
    let h = 0.0125;
    let exact = covariance_exact(&a, &q, &g0, h, 4, &Resets::none(4)).unwrap();
    let euler = covariance_euler(&a, &q, &g0, h, 4, &Resets::none(4)).unwrap();
    for (e, x) in euler.variances.iter().zip(&exact.variances).skip(1) {
        for i in 0..4 {
            // Euler's global error is O(dt |A|) relative, about 5e-5 here.
            let rel = (e[i] - x[i]).abs() / x[i];
            assert!(rel < 5e-4, "state {i}: {rel}");
        }
    }
    // The exact history at one step is Qd(h) itself.
    let (_, qd) = van_loan_q(&a, &q, h).unwrap();
    assert!((exact.variances[1][1] - qd[(1, 1)]).abs() < 1e-15 * qd[(1, 1)].max(1.0));
}

#[test]
fn resets_zero_the_sampled_states_and_keep_the_peak_in_the_record() {
    let (a, q) = (f4e_a(), f4e_q());
    let g0 = DMatrix::zeros(4, 4);
    // w and q sampled every record, u and theta every 4 records.
    let resets = Resets {
        period_of: vec![Some(4), Some(1), Some(1), Some(4)],
    };
    let free = covariance_exact(&a, &q, &g0, 0.0125, 8, &Resets::none(4)).unwrap();
    let dual = covariance_exact(&a, &q, &g0, 0.0125, 8, &resets).unwrap();
    let (_, qd) = van_loan_q(&a, &q, 0.0125).unwrap();
    for k in 1..=8 {
        // A state reset at every record restarts each period from what the
        // unreset states feed it (a positive semidefinite term) plus Qd.
        assert!(dual.variances[k][2] >= qd[(2, 2)] * (1.0 - 1e-12));
    }
    // With every state reset at every record, each record is Qd exactly.
    let all = Resets {
        period_of: vec![Some(1); 4],
    };
    let each = covariance_exact(&a, &q, &g0, 0.0125, 5, &all).unwrap();
    for v in &each.variances[1..] {
        assert!((v - qd.diagonal()).amax() < 1e-12 * qd.amax());
    }
    // Until the first reset has had an effect the two histories coincide.
    assert_eq!(dual.variances[1], free.variances[1]);
    assert_ne!(
        dual.variances[2][0], free.variances[2][0],
        "resetting w and q changes u through the coupling"
    );
    assert!(
        dual.variances[5][0] < dual.variances[4][0],
        "u was reset at record 4"
    );
    assert!(
        dual.last.row(1).iter().all(|v| *v == 0.0),
        "w was just reset"
    );
    let t = dual.time_to_reach(0, dual.variances[3][0]).unwrap();
    assert!((t - 3.0 * 0.0125).abs() < 1e-12);
    assert_eq!(dual.time_to_reach(2, 1e9), None);
}

#[test]
fn sampling_does_not_change_the_steady_covariance() {
    // A stable variant of the F-4E (theta leaks) so a steady state exists.
    let mut a = f4e_a();
    a[(3, 3)] = -0.5;
    let q = f4e_q();
    let g = solve_continuous(&a, &q).unwrap();
    for h in [0.0125, 0.05, 0.3] {
        let (phi, qd) = van_loan_q(&a, &q, h).unwrap();
        let gd = solve_discrete(&phi, &qd).unwrap();
        assert!((&gd - &g).amax() < 1e-9 * g.amax(), "h {h}");
    }
    // And the exact history converges to it.
    let hist = covariance_exact(&a, &q, &DMatrix::zeros(4, 4), 0.5, 400, &Resets::none(4)).unwrap();
    assert!((&hist.last - &g).amax() < 1e-9 * g.amax());
    let (phi, _) = phi_psi(&a, &DMatrix::zeros(4, 1), 1.0).unwrap();
    assert!(phi.amax().is_finite());
}

#[test]
fn gaussian_generator_is_reproducible_and_standard() {
    use sampled_data::noise::Gaussian;
    let mut g = Gaussian::new(42);
    let mut h = Gaussian::new(42);
    let n = 200_000;
    let (mut sum, mut sum2) = (0.0, 0.0);
    for k in 0..n {
        let x = g.sample();
        assert_eq!(x.to_bits(), h.sample().to_bits());
        if k == 1000 {
            // Saving and restoring the state resumes the same sequence.
            let (s, spare) = g.state();
            let mut r = Gaussian::from_state(s, spare);
            let mut g2 = g.clone();
            assert_eq!(r.sample().to_bits(), g2.sample().to_bits());
        }
        sum += x;
        sum2 += x * x;
    }
    let mean = sum / n as f64;
    let var = sum2 / n as f64 - mean * mean;
    assert!(mean.abs() < 0.01, "mean {mean}");
    assert!((var - 1.0).abs() < 0.01, "variance {var}");
    assert_ne!(Gaussian::new(1).sample(), Gaussian::new(2).sample());
}

#[test]
fn psd_factor_reproduces_singular_covariances_and_rejects_indefinite_ones() {
    use sampled_data::noise::psd_factor;
    let b = DMatrix::from_row_slice(3, 1, &[1.0, -2.0, 0.5]);
    let q = &b * b.transpose();
    let l = psd_factor("Qd", &q).unwrap();
    assert!((&l * l.transpose() - &q).amax() < 1e-12);
    let bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
    assert_eq!(
        psd_factor("Qc", &bad).unwrap_err().to_string(),
        "Qc: must be positive semidefinite, but has the eigenvalue -1e0"
    );
    let asym = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
    assert_eq!(
        psd_factor("Qc", &asym).unwrap_err().to_string(),
        "Qc: must be symmetric"
    );
}

#[test]
fn sample_instants_are_counted_exactly_in_ticks() {
    use sampled_data::multirate::{instants_in, is_instant, to_ticks};
    // Period 25, offset 5: instants 5, 30, 55, 80, ...
    assert_eq!(instants_in(0, 5, 5, 25), 0);
    assert_eq!(instants_in(0, 6, 5, 25), 1);
    assert_eq!(instants_in(5, 30, 5, 25), 1);
    assert_eq!(instants_in(6, 80, 5, 25), 2);
    assert_eq!(instants_in(6, 81, 5, 25), 3);
    assert_eq!(instants_in(10, 10, 5, 25), 0);
    assert_eq!(instants_in(3, 4, 0, 0), 1);
    assert!(is_instant(55, 5, 25) && !is_instant(54, 5, 25) && !is_instant(0, 5, 25));
    // Brute force over a range.
    for a in 0..60u64 {
        for b in a..90 {
            let brute = (a..b).filter(|&t| is_instant(t, 7, 11)).count() as u64;
            assert_eq!(instants_in(a, b, 7, 11), brute, "[{a}, {b})");
        }
    }
    assert_eq!(to_ticks("h", 0.0125, 1e-6).unwrap(), 12_500);
    assert_eq!(to_ticks("h", 0.05, 1e-6).unwrap(), 50_000);
    assert_eq!(
        to_ticks("step", 0.0000015, 1e-6).unwrap_err().to_string(),
        "step: 0.0000015 s is not a whole number of ticks of 0.000001 s"
    );
}

#[test]
fn step_ticks_take_what_masters_produce() {
    use sampled_data::multirate::StepTicks;
    let tick = 1e-6;
    // OMSimulator's closing sliver of a 10 s run: zero ticks, a no-op.
    let mut s = StepTicks::default();
    let t = 9.999999999999966;
    let h = 0.00000000000003375077994860476;
    assert_eq!(s.ticks(h, t, 0.0, 10_000_000, tick).unwrap(), 0);
    // Slivers down to 1e-15 s and below.
    for h in [1e-15, 1e-18, 4e-10] {
        assert_eq!(
            StepTicks::default()
                .ticks(h, 5.0, 0.0, 5_000_000, tick)
                .unwrap(),
            0
        );
    }
    // A step size drifted by float arithmetic still counts its ticks.
    assert_eq!(
        s.ticks(0.0125 * (1.0 + 1e-12), 0.0, 0.0, 0, tick).unwrap(),
        12_500
    );
    // Integer nanoseconds converted to seconds.
    assert_eq!(
        StepTicks::default()
            .ticks(12_500_000.0 * 1e-9, 0.0, 0.0, 0, tick)
            .unwrap(),
        12_500
    );
    // A step that closes a drifted run at the exact stop time: the end is a
    // tick although the size is not a whole number of ticks.
    let now = 50_000_000_000 - 12_500; // a tick before 50 000 s
    let t = 49_999.987_500_666; // the master's drifted time (0.67 tick late)
    let h = 50_000.0 - t;
    assert_eq!(
        StepTicks::default().ticks(h, t, 0.0, now, tick).unwrap(),
        12_500
    );
    // Really wrong: half a tick, a step ending before the clock, NaN, < 0.
    assert_eq!(
        StepTicks::default().ticks(1.5e-6, 0.1, 0.0, 100_000, tick).unwrap_err().to_string(),
        "communicationStepSize: 0.0000015 s is not a whole number of ticks of 0.000001 s, and the step \
         would end at 0.10000150000000001 s after the start, which is not a tick either (tolerance 0.001 of a tick)"
    );
    assert!(StepTicks::default()
        .ticks(0.5e-6, 0.1 - 0.5e-6, 0.0, 100_001, tick)
        .is_err());
    assert!(StepTicks::default()
        .ticks(f64::NAN, 0.1, 0.0, 0, tick)
        .is_err());
    assert!(StepTicks::default()
        .ticks(-1e-3, 0.1, 0.0, 0, tick)
        .is_err());
}
