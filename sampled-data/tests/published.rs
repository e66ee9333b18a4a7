//! The published values of the source study (F-4E at Mach 1.1, sea level,
//! and the second-order example), to the four decimals printed.
//!
//! The numbers are copied into this file on purpose: the tests must not
//! depend on anything outside the repository.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use sampled_data::analysis::{damping_and_frequency, MarginRule, PoleParameters};
use sampled_data::c2d::{eigenvalues, sort_poles, zoh};
use sampled_data::multirate::{InputGroup, ProgramModel, Schedule};
use sampled_data::wplane::{to_w, to_w_prime};
use sampled_data::{Complex, Continuous, DMatrix};

fn f4e() -> Continuous {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, //
            0.023, -2.1, 375.0, 0.0, //
            0.011, -0.16, -2.2, 0.0, //
            0.0, 0.0, 1.0, 0.0,
        ],
    );
    let b = DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]);
    Continuous::with_state_output(a, b).unwrap()
}

/// Asserts agreement to the printed precision: half a unit in the last
/// printed place, plus a hair for the printed value's own rounding.
#[track_caller]
fn assert_printed(what: &str, got: &DMatrix<f64>, printed: &[f64], cols: usize) {
    let want = DMatrix::from_row_slice(printed.len() / cols, cols, printed);
    assert_eq!(got.shape(), want.shape(), "{what}: shape");
    for i in 0..want.nrows() {
        for j in 0..cols {
            let (g, w) = (got[(i, j)], want[(i, j)]);
            assert!(
                (g - w).abs() <= 0.5e-4 + 1e-12,
                "{what}[{i},{j}] = {g:.6}, published {w:.4}\n{got:.5}"
            );
        }
    }
}

#[test]
fn open_loop_poles_are_the_published_short_period_and_phugoid() {
    let mut p = eigenvalues(f4e().a(), "A").unwrap();
    sort_poles(&mut p);
    let want = [
        Complex::new(-2.149, 7.745),
        Complex::new(-2.149, -7.745),
        Complex::new(-0.0351, 0.0414),
        Complex::new(-0.0351, -0.0414),
    ];
    for (g, w) in p.iter().zip(want) {
        assert!((g - w).norm() < 1e-3, "{g} vs {w}");
    }
    let (zeta, wn) = damping_and_frequency(p[0]);
    assert!((zeta - 0.27).abs() < 0.005, "zeta {zeta}");
    assert!((wn - 8.0).abs() < 0.05, "omega {wn}");
    assert!(zeta < 0.35, "the open loop fails the 0.35 minimum damping");
}

#[test]
fn phi_at_h1_and_its_fourth_power_match_the_study() {
    let d1 = zoh(&f4e(), 0.0125).unwrap();
    assert_printed(
        "Phi(h1)",
        d1.phi(),
        &[
            0.9992, -0.0001, -0.0011, -0.1226, //
            0.0006, 0.9695, 4.5561, -0.0000, //
            0.0001, -0.0019, 0.9683, -0.0000, //
            0.0000, -0.0000, 0.0123, 1.0000,
        ],
        4,
    );
    let phi2 = [
        0.9966, -0.0005, -0.0164, -0.4897, //
        0.0058, 0.8337, 16.4211, -0.0011, //
        0.0005, -0.0070, 0.8294, -0.0001, //
        0.0000, -0.0002, 0.0462, 1.0000,
    ];
    let p4 = d1.phi() * d1.phi() * d1.phi() * d1.phi();
    assert_printed("Phi(h1)^4", &p4, &phi2, 4);
    let d2 = zoh(&f4e(), 0.05).unwrap();
    assert_printed("Phi(h2)", d2.phi(), &phi2, 4);
}

#[test]
fn multirate_w_plane_matrices_match_the_study() {
    // Elevator (input 0) every h1 = 0.0125 s, thrust (input 1) every 0.05 s.
    let schedule = Schedule::new(
        0.0125,
        vec![
            InputGroup {
                multiple: 1,
                inputs: vec![0],
            },
            InputGroup {
                multiple: 4,
                inputs: vec![1],
            },
        ],
        2,
    )
    .unwrap();
    assert_eq!(schedule.frames(), 4);
    assert!((schedule.program_period() - 0.05).abs() < 1e-15);
    let order: Vec<(usize, usize)> = schedule
        .stacked()
        .iter()
        .map(|e| (e.input, e.sample))
        .collect();
    assert_eq!(order, vec![(0, 0), (0, 1), (0, 2), (0, 3), (1, 0)]);
    let model = ProgramModel::new(&f4e(), &schedule).unwrap();
    let w = to_w(&model.at_program_instants().unwrap()).unwrap();
    assert_printed(
        "A_w",
        &w.a,
        &[
            -0.0017, -0.0003, -0.0002, -0.2452, //
            0.0007, -0.0545, 9.4655, 0.0002, //
            0.0003, -0.0040, -0.0570, -0.0000, //
            0.0000, -0.0000, 0.0253, 0.0000,
        ],
        4,
    );
    assert_printed(
        "B_w",
        &w.b,
        &[
            -0.0059, -0.0052, -0.0037, -0.0012, 0.0250, //
            0.0292, 1.9535, 3.9638, 6.0441, 0.0229, //
            -0.4001, -0.4093, -0.4147, -0.4162, -0.0030, //
            0.0019, 0.0069, 0.0121, 0.0173, 0.0001,
        ],
        5,
    );
    assert_printed(
        "D_w",
        &w.d,
        &[
            0.0031, 0.0040, 0.0042, 0.0034, -0.0250, //
            3.2585, 1.5695, -0.2291, -2.1247, 0.0032, //
            0.3661, 0.3812, 0.3932, 0.4018, 0.0028, //
            0.0074, 0.0027, -0.0021, -0.0071, 0.0000,
        ],
        5,
    );
}

fn h1_gain() -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0])
}

#[test]
fn unirate_w_plane_closed_loop_ignoring_dw_has_the_published_poles() {
    let w = to_w(&zoh(&f4e(), 0.0125).unwrap()).unwrap();
    let cl = w.close_loop(&h1_gain()).unwrap();
    let mut p = eigenvalues(&cl.approx_a, "A_w - B_w H").unwrap();
    sort_poles(&mut p);
    let want = [
        Complex::new(-0.0367, 0.0429),
        Complex::new(-0.0367, -0.0429),
        Complex::new(-0.0002, 0.0002),
        Complex::new(-0.0002, -0.0002),
    ];
    for (g, w) in p.iter().zip(want) {
        assert!((g - w).norm() < 0.75e-4, "{g} vs {w}");
    }
}

#[test]
fn exact_w_plane_closed_loop_has_the_poles_of_the_sampled_loop() {
    // The study's A_w - B_w H differs from the exact closed loop; the exact
    // one has the w-images of the discrete closed loop Phi - Psi H.
    let d = zoh(&f4e(), 0.0125).unwrap();
    let h = h1_gain();
    let cl = to_w(&d).unwrap().close_loop(&h).unwrap();
    let mut exact = eigenvalues(&cl.exact.a, "A_cl").unwrap();
    let mut sampled: Vec<Complex<f64>> = eigenvalues(&(d.phi() - d.psi() * &h), "Phi - Psi H")
        .unwrap()
        .into_iter()
        .map(|z| (z - 1.0) / (z + 1.0))
        .collect();
    sort_poles(&mut exact);
    sort_poles(&mut sampled);
    for (e, s) in exact.iter().zip(&sampled) {
        assert!((e - s).norm() < 1e-12, "{e} vs {s}");
    }
    // The exact short-period pole is -0.0378 +- j0.0423, visibly not the
    // study's -0.0367 +- j0.0429. This pair is this project's derivation,
    // not a printed value of the study; scipy derives it independently in
    // scipy_crosscheck.rs.
    assert!(
        (exact[0] - Complex::new(-0.0378, 0.0423)).norm() < 1e-4,
        "{}",
        exact[0]
    );
}

#[test]
fn second_order_example_w_and_w_prime() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -25.0, -7.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let sys = Continuous::new(a, b, c, DMatrix::zeros(1, 1)).unwrap();
    let d = zoh(&sys, 0.05).unwrap();
    let w = to_w(&d).unwrap();
    // Printed to 4 decimals where the entry is small, to 3 significant
    // figures otherwise; each is checked to half a unit of what is printed.
    let close =
        |g: f64, want: f64, half_unit: f64| assert!((g - want).abs() <= half_unit, "{g} vs {want}");
    close(w.a[(0, 0)], -0.0009, 0.5e-4);
    close(w.a[(0, 1)], 0.025, 0.5e-3);
    close(w.a[(1, 0)], -0.622, 0.5e-3);
    close(w.a[(1, 1)], -0.175, 0.5e-3);
    close(w.b[(0, 0)], -0.0006, 0.5e-4);
    close(w.b[(1, 0)], 0.0293, 0.5e-4);
    let wp = to_w_prime(&d).unwrap();
    close(wp.a[(0, 0)], -0.036, 0.5e-3);
    close(wp.a[(0, 1)], 0.995, 0.5e-3);
    close(wp.a[(1, 0)], -24.87, 0.5e-2);
    close(wp.a[(1, 1)], -7.0, 0.5e-2);
    close(wp.b[(0, 0)], -0.023, 0.5e-3);
    close(wp.b[(1, 0)], 1.17, 0.5e-2);
}

#[test]
fn z_plane_margin_gives_the_published_period_for_the_short_period() {
    let mut p = eigenvalues(f4e().a(), "A").unwrap();
    sort_poles(&mut p);
    let report = MarginRule::default().apply(&p[..2]).unwrap();
    // omega h <= pi / 4 binds: pi / (4 * 7.7453) = 0.1014 s.
    let h = report.max_period.unwrap();
    assert!((h - 0.1014).abs() < 0.5e-4, "{h}");
    assert!(
        report.poles[0].by_radius.unwrap() > h,
        "the radius rule does not bind"
    );
    let mut all = p.clone();
    all.sort_by(|a, b| a.re.total_cmp(&b.re));
    assert_eq!(
        MarginRule::default().apply(&all).unwrap().max_period,
        report.max_period
    );
}

#[test]
fn decrement_per_cycle_is_independent_of_the_period() {
    let s = Complex::new(-2.149, 7.745);
    for h in [0.0125, 0.05, 0.1] {
        let z = (s * h).exp();
        let pp = PoleParameters::of(z).unwrap();
        let gamma = pp.decrement_per_cycle.unwrap();
        assert!(
            (gamma - (s.re / s.im).exp()).abs() < 1e-12,
            "h {h}: {gamma}"
        );
        assert!(
            (pp.samples_per_cycle.unwrap() - 2.0 * std::f64::consts::PI / (s.im * h)).abs() < 1e-9
        );
    }
}
