//! Criterion benchmarks of the numerical core's heavy kernels: c2d (one
//! augmented exponential) and the two Lyapunov solvers, at n = 4, 20, 100
//! and 200 states with 2 inputs.
//!
//! The matrices come from the same 64-bit LCG as
//! `benches/scipy_peer.py`, which times scipy's `cont2discrete`,
//! `solve_continuous_lyapunov` and `solve_discrete_lyapunov` on identical
//! inputs. Run both and get the ratios with
//! `.venv/bin/python sampled-data/benches/scipy_peer.py --with-cargo`
//! (see BENCHMARKS.md). The `root_locus` and `margins` groups have
//! python-control peers in `benches/control_peer.py`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sampled_data::c2d::phi_psi;
use sampled_data::lyapunov::{solve_continuous, solve_discrete};
use sampled_data::DMatrix;
use std::hint::black_box;

/// The benchmark systems; `scipy_peer.py` builds the same ones.
fn system(n: usize) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut state = 0x5eed_0000_u64 + n as u64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    // Row-major fill, as the Python script does.
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = next() / (n as f64).sqrt();
        }
    }
    for i in 0..n {
        a[(i, i)] -= 1.5;
    }
    let mut b = DMatrix::zeros(n, 2);
    for i in 0..n {
        for j in 0..2 {
            b[(i, j)] = next();
        }
    }
    let mut l = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            l[(i, j)] = next();
        }
    }
    let q = &l * l.transpose();
    (a, b, q)
}

const H: f64 = 0.05;

fn benches(c: &mut Criterion) {
    let sizes = [4usize, 20, 100, 200];
    let mut g = c.benchmark_group("c2d");
    for &n in &sizes {
        let (a, b, _) = system(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| phi_psi(black_box(&a), black_box(&b), H))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("lyap_continuous");
    g.sample_size(20);
    for &n in &sizes {
        let (a, _, q) = system(n);
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| solve_continuous(black_box(&a), black_box(&q)))
        });
    }
    g.finish();
    let mut g = c.benchmark_group("lyap_discrete");
    g.sample_size(20);
    for &n in &sizes {
        let (a, b, q) = system(n);
        let (phi, _) = phi_psi(&a, &b, H).unwrap_or_else(|e| panic!("benchmark system: {e}"));
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| solve_discrete(black_box(&phi), black_box(&q)))
        });
    }
    g.finish();
}

/// The F-4E longitudinal model (states u, w, q, theta; inputs eta, thrust).
fn f4e() -> sampled_data::Continuous {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0, 0.0,
            1.0, 0.0,
        ],
    );
    let b = DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]);
    sampled_data::Continuous::with_state_output(a, b)
        .unwrap_or_else(|e| panic!("benchmark system: {e}"))
}

/// The two-parameter root locus of the F-4E channel eta -> q (4 states):
/// 100 periods (1 to 100 ms) x 200 gains (0 to 1.99), discretisation
/// included. `benches/control_peer.py` times python-control on the same
/// grid.
fn root_locus(c: &mut Criterion) {
    use sampled_data::design::root_locus;
    let sys = f4e();
    let periods: Vec<f64> = (1..=100).map(|k| k as f64 * 0.001).collect();
    let gains: Vec<f64> = (0..200).map(|k| k as f64 * 0.01).collect();
    let mut g = c.benchmark_group("root_locus");
    g.sample_size(20);
    g.bench_function("f4e_eta_q_100x200", |bench| {
        bench.iter(|| root_locus(black_box(&sys), 0, 2, &periods, &gains))
    });
    g.finish();
}

/// All margins (gain both ways, phase, disk, delay) of the F-4E laws at
/// both loop breaks (elevator, thrust), at 100 base periods (5.2 to 25 ms):
/// the multirate law (decoupling every 4 frames, thrust held 4 frames)
/// through its lifted loop, and the unirate law (both groups every frame).
/// `benches/control_peer.py --margins` times python-control on the unirate
/// loops of the same grid.
fn margins(c: &mut Criterion) {
    use sampled_data::margins::BrokenLoop;
    use sampled_data::multirate::{FeedbackGroup, MultirateLaw};
    let sys = f4e();
    let h1 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let h2 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.034, -1.27, 0.23, 0.0, 0.0, 0.0]);
    let periods: Vec<f64> = (1..=100).map(|k| 0.005 + 0.0002 * k as f64).collect();
    let multirate = |base: f64| {
        MultirateLaw::new(
            base,
            vec![
                FeedbackGroup {
                    multiple: 1,
                    gain: h1.clone(),
                    mixing: DMatrix::zeros(2, 2),
                },
                FeedbackGroup {
                    multiple: 4,
                    gain: h2.clone(),
                    mixing: DMatrix::identity(2, 2),
                },
            ],
            0,
        )
        .and_then(|l| l.with_input_hold(vec![1, 4]))
        .unwrap_or_else(|e| panic!("benchmark law: {e}"))
    };
    let unirate = &h1 + &h2;
    let mut g = c.benchmark_group("margins");
    g.sample_size(10);
    g.bench_function("f4e_multirate_100_periods", |bench| {
        bench.iter(|| {
            for &base in &periods {
                for input in 0..2 {
                    let m = BrokenLoop::multirate(black_box(&sys), &multirate(base), input)
                        .and_then(|l| l.margins())
                        .unwrap_or_else(|e| panic!("{base}: {e}"));
                    black_box(m);
                }
            }
        })
    });
    g.bench_function("f4e_unirate_100_periods", |bench| {
        bench.iter(|| {
            for &base in &periods {
                for input in 0..2 {
                    let m = BrokenLoop::new(black_box(&sys), base, &unirate, input)
                        .and_then(|l| l.margins())
                        .unwrap_or_else(|e| panic!("{base}: {e}"));
                    black_box(m);
                }
            }
        })
    });
    g.finish();
}

criterion_group!(core, benches, root_locus, margins);
criterion_main!(core);
