//! Cross-check against scipy: the matrix exponential, zero-order-hold
//! discretisation and both Lyapunov solvers on 24 random systems of up to 50
//! states must agree with scipy to 1e-11 relative.
//!
//! The Python interpreter comes from `DFC_PYTHON`, which the README's test
//! command sets to the project's virtual environment (with numpy and
//! scipy), or from that `.venv` itself. Without either the test fails and
//! says how to get one: a cross-check that silently skips would prove
//! nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::python;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::Command;

use sampled_data::c2d::phi_psi;
use sampled_data::linalg::expm;
use sampled_data::lyapunov::{solve_continuous, solve_discrete};
use sampled_data::DMatrix;

/// A 64-bit LCG; enough to make varied, reproducible test matrices.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn matrix(&mut self, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| self.uniform())
    }
}

struct Case {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: DMatrix<f64>,
    h: f64,
}

fn cases() -> Vec<Case> {
    let mut rng = Lcg(20261212);
    let sizes = [
        1, 2, 3, 4, 4, 5, 6, 8, 10, 12, 15, 20, 20, 25, 30, 35, 40, 45, 50, 50, 7, 9, 16, 33,
    ];
    sizes
        .iter()
        .enumerate()
        .map(|(k, &n)| {
            let m = 1 + k % 3;
            // Stable by a diagonal shift; the spread of scales exercises
            // several Padé degrees and squaring counts.
            let scale = [0.3, 1.0, 3.0][k % 3];
            let mut a = rng.matrix(n, n) * (scale / (n as f64).sqrt());
            for i in 0..n {
                a[(i, i)] -= scale + 0.2;
            }
            let b = rng.matrix(n, m);
            let l = rng.matrix(n, n);
            let q = &l * l.transpose() + DMatrix::identity(n, n) * 0.1;
            let h = [0.0125, 0.05, 0.3, 1.0][k % 4];
            Case { a, b, q, h }
        })
        .collect()
}

fn write_matrix(out: &mut String, m: &DMatrix<f64>) {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            // `{:?}` prints the shortest representation that parses back to
            // the same double.
            write!(out, "{:?} ", m[(i, j)]).unwrap();
        }
    }
    out.push('\n');
}

fn read_matrices(text: &str) -> Vec<DMatrix<f64>> {
    let mut tok = text.split_whitespace();
    let mut out = Vec::new();
    while let Some(r) = tok.next() {
        let r: usize = r.parse().unwrap();
        let c: usize = tok.next().unwrap().parse().unwrap();
        let v: Vec<f64> = (0..r * c)
            .map(|_| tok.next().unwrap().parse().unwrap())
            .collect();
        out.push(DMatrix::from_row_slice(r, c, &v));
    }
    out
}

fn rel(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    (got - want).amax() / want.amax()
}

#[test]
fn agrees_with_scipy_to_1e_11() {
    let cases = cases();
    let dir = std::env::temp_dir().join(format!("sampled-data-scipy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (input, output) = (dir.join("systems.txt"), dir.join("scipy.txt"));
    let mut text = format!("{}\n", cases.len());
    for c in &cases {
        writeln!(text, "{} {} {:?}", c.a.nrows(), c.b.ncols(), c.h).unwrap();
        write_matrix(&mut text, &c.a);
        write_matrix(&mut text, &c.b);
        write_matrix(&mut text, &c.q);
    }
    std::fs::write(&input, text).unwrap();
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/python/crosscheck.py");
    let status = Command::new(python())
        .arg(&script)
        .arg(&input)
        .arg(&output)
        .status()
        .unwrap();
    assert!(status.success(), "{} failed: {status}", script.display());
    let reference = read_matrices(&std::fs::read_to_string(&output).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(reference.len(), 5 * cases.len());
    let mut worst = [0.0f64; 5];
    for (k, (c, r)) in cases.iter().zip(reference.chunks(5)).enumerate() {
        let e = expm(&(&c.a * c.h)).unwrap();
        let (phi, psi) = phi_psi(&c.a, &c.b, c.h).unwrap();
        let xc = solve_continuous(&c.a, &c.q).unwrap();
        let xd = solve_discrete(&phi, &c.q).unwrap();
        let errs = [
            rel(&e, &r[0]),
            rel(&phi, &r[1]),
            rel(&psi, &r[2]),
            rel(&xc, &r[3]),
            rel(&xd, &r[4]),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        let names = [
            "expm",
            "Phi",
            "Psi",
            "continuous Lyapunov",
            "discrete Lyapunov",
        ];
        for (name, e) in names.iter().zip(errs) {
            assert!(
                e < 1e-11,
                "case {k} (n = {}): {name} differs from scipy by {e:e}",
                c.a.nrows()
            );
        }
    }
    eprintln!("worst relative differences from scipy (expm, Phi, Psi, clyap, dlyap): {worst:?}");
}

#[test]
fn the_exact_short_period_pair_is_derived_by_scipy_too() {
    // The exact w-plane short-period pair of the F-4E with H1 at 12.5 ms is
    // this project's derivation, not a value printed by the study: scipy
    // derives it independently (expm of the augmented matrix, eig of
    // Phi - Psi H, w = (z - 1) / (z + 1)).
    let script = r#"
import numpy as np
from scipy.linalg import expm, eigvals
A = np.array([[-0.068, -0.011, 0.0, -9.81], [0.023, -2.1, 375.0, 0.0], [0.011, -0.16, -2.2, 0.0], [0.0, 0.0, 1.0, 0.0]])
B = np.array([[-0.41, 1.0], [-77.0, -0.09], [-61.0, -0.11], [0.0, 0.0]])
H = np.array([[0.0, 0.0, -0.12, 0.0], [0.0, 0.0, 0.0, 0.0]])
h = 0.0125
m = np.zeros((6, 6)); m[:4, :4] = A * h; m[:4, 4:] = B * h
e = expm(m)
z = eigvals(e[:4, :4] - e[:4, 4:] @ H)
w = (z - 1) / (z + 1)
w = sorted(w, key=lambda c: (-abs(c.imag), c.real))[0]
print(repr(float(w.real)), repr(float(abs(w.imag))))
"#;
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(
        (v[0] + 0.0378).abs() < 1e-4 && (v[1] - 0.0423).abs() < 1e-4,
        "scipy: {v:?}"
    );
    // And ours equals scipy's to 1e-10.
    use sampled_data::c2d::{eigenvalues, zoh};
    use sampled_data::wplane::to_w;
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0, 0.0,
            1.0, 0.0,
        ],
    );
    let b = DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]);
    let sys =
        sampled_data::Continuous::new(a, b, DMatrix::identity(4, 4), DMatrix::zeros(4, 2)).unwrap();
    let hgain = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let cl = to_w(&zoh(&sys, 0.0125).unwrap())
        .unwrap()
        .close_loop(&hgain)
        .unwrap();
    let ours = eigenvalues(&cl.exact.a, "A_cl").unwrap();
    let best = ours
        .iter()
        .map(|p| ((p.re - v[0]).powi(2) + (p.im.abs() - v[1]).powi(2)).sqrt())
        .fold(f64::INFINITY, f64::min);
    assert!(best < 1e-10, "ours {ours:?} vs scipy {v:?}");
}
