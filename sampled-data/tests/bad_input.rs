//! Bad input gives a typed error with an exact, useful message; nothing
//! panics.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use sampled_data::analysis::{MarginRule, PoleParameters};
use sampled_data::c2d::{check_nyquist, continuous_poles, phi_psi, zoh, zoh_with_output_delay};
use sampled_data::linalg::expm;
use sampled_data::lyapunov::{solve_continuous, solve_discrete};
use sampled_data::multirate::{
    multiple_of, FeedbackGroup, InputGroup, MultirateLaw, ProgramModel, Schedule,
};
use sampled_data::noise::{covariance_exact, van_loan, Resets};
use sampled_data::quantise::{wordlength_for, Overflow, Quantiser, Rounding};
use sampled_data::wplane::to_w;
use sampled_data::{Complex, Continuous, DMatrix, Discrete, Error, Subsystems};

fn msg<T: std::fmt::Debug>(r: Result<T, Error>) -> String {
    r.unwrap_err().to_string()
}

fn z(r: usize, c: usize) -> DMatrix<f64> {
    DMatrix::zeros(r, c)
}

#[test]
fn mismatched_and_empty_matrices_name_the_matrix_and_both_shapes() {
    assert_eq!(
        msg(Continuous::new(z(3, 3), z(2, 1), z(1, 3), z(1, 1))),
        "B must be 3x1 (states x inputs), but is 2x1"
    );
    assert_eq!(
        msg(Continuous::new(z(3, 3), z(3, 1), z(1, 2), z(1, 1))),
        "C must be 1x3 (outputs x states), but is 1x2"
    );
    assert_eq!(
        msg(Continuous::new(z(3, 3), z(3, 2), z(1, 3), z(1, 1))),
        "D must be 1x2 (outputs x inputs), but is 1x1"
    );
    assert_eq!(
        msg(Continuous::new(z(0, 0), z(0, 1), z(1, 0), z(1, 1))),
        "A must be square and non-empty, but is 0x0"
    );
    assert_eq!(
        msg(Continuous::new(z(2, 3), z(2, 1), z(1, 3), z(1, 1))),
        "A must be square and non-empty, but is 2x3"
    );
    assert_eq!(
        msg(expm(&z(2, 3))),
        "argument of expm must be square and non-empty, but is 2x3"
    );
}

#[test]
fn non_finite_entries_are_located() {
    let mut a = z(2, 2);
    a[(1, 0)] = f64::NAN;
    assert_eq!(
        msg(Continuous::new(a, z(2, 1), z(1, 2), z(1, 1))),
        "A[1,0] is not finite (NaN)"
    );
    let mut b = z(2, 1);
    b[(0, 0)] = f64::INFINITY;
    assert_eq!(
        msg(phi_psi(&z(2, 2), &b, 0.1)),
        "B[0,0] is not finite (inf)"
    );
    let mut q = DMatrix::identity(2, 2);
    q[(0, 1)] = f64::NEG_INFINITY;
    assert_eq!(
        msg(solve_continuous(&(-DMatrix::identity(2, 2)), &q)),
        "Q[0,1] is not finite (-inf)"
    );
}

#[test]
fn periods_must_be_positive_and_finite() {
    let sys = Continuous::with_state_output(-DMatrix::identity(2, 2), z(2, 1)).unwrap();
    for h in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        assert_eq!(
            msg(zoh(&sys, h)),
            format!("sampling period h must be a positive finite number of seconds, got {h}")
        );
    }
    assert_eq!(
        msg(zoh_with_output_delay(&sys, 0.1, 0.1)),
        "output delay Delta: must satisfy 0 <= Delta < h = 0.1, got 0.1"
    );
    assert_eq!(
        msg(Discrete::new(z(1, 1), z(1, 1), z(1, 1), z(1, 1), -1.0)),
        "sampling period h must be a positive finite number of seconds, got -1"
    );
}

#[test]
fn multirate_ratios_must_be_integers() {
    assert_eq!(multiple_of("h2", 0.05, 0.0125).unwrap(), 4);
    assert_eq!(
        msg(multiple_of("h2", 0.03, 0.0125)),
        "h2 = 0.03 s is not a positive integer multiple of the base period 0.0125 s (ratio 2.4)"
    );
    assert_eq!(
        msg(Schedule::from_periods(0.0125, &[(0.0125, vec![0]), (0.02, vec![1])], 2)),
        "period of group 1 = 0.02 s is not a positive integer multiple of the base period 0.0125 s (ratio 1.6)"
    );
    assert_eq!(
        msg(Schedule::new(
            0.01,
            vec![InputGroup {
                multiple: 1,
                inputs: vec![0]
            }],
            2
        )),
        "multirate schedule: input 1 belongs to no group"
    );
    assert_eq!(
        msg(Schedule::new(
            0.01,
            vec![
                InputGroup {
                    multiple: 1,
                    inputs: vec![0]
                },
                InputGroup {
                    multiple: 2,
                    inputs: vec![0, 1]
                }
            ],
            2
        )),
        "group 1 of the multirate schedule: input 0 is already in group 0"
    );
    assert_eq!(
        msg(Schedule::new(
            0.01,
            vec![InputGroup {
                multiple: 0,
                inputs: vec![0]
            }],
            1
        )),
        "group 0 of the multirate schedule: its multiple of the base period must be at least 1"
    );
    let schedule = Schedule::new(
        0.01,
        vec![InputGroup {
            multiple: 1,
            inputs: vec![0],
        }],
        1,
    )
    .unwrap();
    let sys = Continuous::with_state_output(-DMatrix::identity(2, 2), z(2, 2)).unwrap();
    assert_eq!(
        msg(ProgramModel::new(&sys, &schedule)),
        "multirate schedule: covers 1 inputs but the plant has 2"
    );
}

#[test]
fn multirate_laws_check_their_gains() {
    let g = |m: usize, n: usize| FeedbackGroup {
        multiple: 1,
        gain: z(m, n),
        mixing: z(m, 1),
    };
    assert_eq!(
        msg(MultirateLaw::new(0.01, vec![], 0)),
        "multirate law: has no groups"
    );
    assert_eq!(
        msg(MultirateLaw::new(0.01, vec![g(2, 4), g(2, 3)], 0)),
        "H of group 1 must be 2x4 (inputs x states), but is 2x3"
    );
    let law = MultirateLaw::new(0.01, vec![g(2, 3)], 0).unwrap();
    let sys = Continuous::with_state_output(-DMatrix::identity(4, 4), z(4, 2)).unwrap();
    assert_eq!(
        msg(sampled_data::multirate::ClosedLoopProgram::new(&sys, &law)),
        "gains of the multirate law must be 2x4 (plant inputs x plant states), but is 2x3"
    );
}

#[test]
fn singular_matrices_are_named_with_their_meaning() {
    // An algebraic loop: y = y + u has no solution.
    let sub = Subsystems {
        fxd: z(1, 1),
        fx: -DMatrix::identity(1, 1),
        fy: z(1, 1),
        fu: z(1, 1),
        gxd: z(1, 1),
        gx: z(1, 1),
        gy: DMatrix::identity(1, 1),
        gu: DMatrix::identity(1, 1),
    };
    assert_eq!(
        msg(sub.assemble()),
        "[[I - Fxd, -Fy], [-Gxd, I - Gy]] is singular to working precision: the subsystems form an algebraic loop with no unique solution"
    );
    // A discrete pole at z = -1.
    let d = Discrete::new(-DMatrix::identity(1, 1), z(1, 1), z(1, 1), z(1, 1), 0.1).unwrap();
    assert_eq!(
        msg(to_w(&d)),
        "I + Phi is singular to working precision: Phi has an eigenvalue at z = -1, which the bilinear map sends to infinity"
    );
    // An integrator: A X + X A^T + Q = 0 has no solution for A = 0.
    assert!(msg(solve_continuous(&z(2, 2), &DMatrix::identity(2, 2)))
        .starts_with("the Lyapunov operator is singular to working precision: A has two eigenvalues that sum to zero"));
    assert!(msg(solve_discrete(&DMatrix::identity(2, 2), &DMatrix::identity(2, 2)))
        .starts_with("the Lyapunov operator is singular to working precision: A has two eigenvalues whose product is one"));
}

#[test]
fn nyquist_ambiguity_is_detected_both_ways() {
    assert_eq!(
        msg(continuous_poles(&[Complex::new(-0.5, 0.0)], 0.1)),
        "discrete pole z = -0.5+0i: it lies on the negative real axis, the image of a mode at exactly the Nyquist frequency pi/h = 31.415927 rad/s; ln(z)/h is ambiguous (+-j pi/h)"
    );
    assert_eq!(
        msg(continuous_poles(&[Complex::new(0.0, 0.0)], 0.1)),
        "discrete pole z = 0: no continuous pole maps to it (exp(s h) is never 0)"
    );
    // The F-4E short period (omega 7.745 rad/s) folds for h >= pi / 7.745.
    let a = DMatrix::from_row_slice(2, 2, &[-2.149, 7.745, -7.745, -2.149]);
    check_nyquist(&a, 0.4).unwrap();
    assert_eq!(
        msg(check_nyquist(&a, 0.5)),
        "pole s = -2.149000+7.745000j: |Im(s)| h = 3.872500 >= pi at h = 0.5 s: the sampling rate is below the mode's Nyquist rate, so ln(z)/h returns a different (aliased) pole"
    );
    let s = continuous_poles(&[(Complex::new(-2.149, 7.745) * 0.4).exp()], 0.4).unwrap();
    assert!((s[0] - Complex::new(-2.149, 7.745)).norm() < 1e-12);
}

#[test]
fn quantiser_and_wordlength_arguments() {
    assert_eq!(
        msg(Quantiser::new(
            0,
            -1.0,
            1.0,
            Rounding::Nearest,
            Overflow::Saturate
        )),
        "wordlength W: must be between 1 and 32 bits, got 0"
    );
    assert_eq!(
        msg(Quantiser::new(
            33,
            -1.0,
            1.0,
            Rounding::Nearest,
            Overflow::Saturate
        )),
        "wordlength W: must be between 1 and 32 bits, got 33"
    );
    assert_eq!(
        msg(Quantiser::new(
            8,
            1.0,
            1.0,
            Rounding::Nearest,
            Overflow::Saturate
        )),
        "quantiser range: needs finite min < max, got [1, 1]"
    );
    assert_eq!(
        msg(Quantiser::new(
            8,
            -1e308,
            1e308,
            Rounding::Nearest,
            Overflow::Saturate
        )),
        "quantiser range: its width max - min overflows, got [-1e308, 1e308]"
    );
    assert_eq!(
        msg(Quantiser::new(
            32,
            0.0,
            1e-300,
            Rounding::Nearest,
            Overflow::Saturate
        )),
        "quantiser range: its step (max - min) / 2^32 = 2.3283064365387e-310 is too small to represent, got [0.0, 1e-300]"
    );
    let q = Quantiser::new(8, -1.0, 1.0, Rounding::Nearest, Overflow::Saturate).unwrap();
    assert_eq!(
        msg(q.quantise(f64::NAN)),
        "quantiser input[0,0] is not finite (NaN)"
    );
    // An infinity saturates (it has no residue to wrap) and counts as an
    // overflow.
    let top = q.quantise(f64::INFINITY).unwrap();
    let bottom = q.quantise(f64::NEG_INFINITY).unwrap();
    assert!(top.overflowed && bottom.overflowed);
    assert_eq!((bottom.code, top.code), (0, q.levels() - 1));
    assert_eq!(top.value, q.level(q.levels() - 1));
    assert_eq!(
        msg(wordlength_for(-2.0, 1.5, 1e-3)),
        "mode lambda and period h: -lambda h = 3 must be below 2 for the relation to hold"
    );
    assert_eq!(
        msg(wordlength_for(0.5, 0.1, 1e-3)),
        "mode lambda: must be a finite negative real part, got 0.5"
    );
}

#[test]
fn analysis_and_noise_arguments() {
    assert_eq!(
        msg(PoleParameters::of(Complex::new(0.0, 0.0))),
        "discrete pole: 0+0i must be finite and non-zero"
    );
    let rule = MarginRule {
        min_radius: 1.5,
        ..MarginRule::default()
    };
    assert_eq!(
        msg(rule.apply(&[])),
        "margin rule min_radius: must be in (0, 1), got 1.5"
    );
    assert_eq!(
        msg(van_loan(
            &(-DMatrix::identity(2, 2)),
            &z(2, 1),
            &z(2, 2),
            0.1
        )),
        "Qc must be 1x1 (noise inputs x noise inputs), but is 2x2"
    );
    assert_eq!(
        msg(covariance_exact(
            &(-DMatrix::identity(2, 2)),
            &z(2, 2),
            &z(2, 2),
            0.1,
            3,
            &Resets::none(3)
        )),
        "covariance resets: list 3 states but the system has 2"
    );
}
