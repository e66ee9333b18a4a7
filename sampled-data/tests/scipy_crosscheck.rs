//! Cross-check against scipy: the matrix exponential, zero-order-hold
//! discretisation and both Lyapunov solvers on 24 random systems of up to 50
//! states must agree with scipy to 1e-11 relative.
//!
//! The Python interpreter comes from `DFC_PYTHON`, which the README's test
//! command sets to the project's virtual environment (with numpy and
//! scipy). Without it the test fails and says how to get one: a
//! cross-check that silently skips would prove nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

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

fn python() -> PathBuf {
    match std::env::var_os("DFC_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => panic!(
            "DFC_PYTHON is not set: run the README's test command, which creates the Python \
             environment with scipy and sets it, or set DFC_PYTHON to a python with numpy and scipy"
        ),
    }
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
