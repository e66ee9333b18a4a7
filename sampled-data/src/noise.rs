//! Process noise and state covariance: the exact discrete covariance of
//! sampled white noise, and covariance time histories for choosing
//! sampling periods.
//!
//! Continuous white noise of intensity `Qc` entering through `B_N` gives,
//! over one period `h`, a discrete noise of covariance
//! `Qd(h) = integral_0^h exp(A s) B_N Qc B_N^T exp(A^T s) ds`, computed
//! exactly from one block exponential (Van Loan, 1978):
//! `exp([[-A, Q], [0, A^T]] h) = [[., F12], [0, F22]]`, `Phi = F22^T`,
//! `Qd = Phi F12`, with `Q = B_N Qc B_N^T`.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};
use crate::linalg::{check_finite, check_period, check_shape, check_square, expm};

/// `(Phi, Qd)` over one period `h` for `x' = A x + B_N w`, `w` white of
/// intensity `Qc` (square, inputs x inputs of `B_N`).
pub fn van_loan(
    a: &DMatrix<f64>,
    b_n: &DMatrix<f64>,
    qc: &DMatrix<f64>,
    h: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    check_square("A", a)?;
    let n = a.nrows();
    check_shape("B_N", b_n, n, b_n.ncols(), "states x noise inputs")?;
    check_shape(
        "Qc",
        qc,
        b_n.ncols(),
        b_n.ncols(),
        "noise inputs x noise inputs",
    )?;
    check_finite("B_N", b_n)?;
    check_finite("Qc", qc)?;
    let q = b_n * qc * b_n.transpose();
    van_loan_q(a, &q, h)
}

/// [`van_loan`] with the state-space intensity `Q = B_N Qc B_N^T` given.
pub fn van_loan_q(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    h: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    check_square("A", a)?;
    let n = a.nrows();
    check_shape("Q", q, n, n, "states x states")?;
    check_finite("A", a)?;
    check_finite("Q", q)?;
    check_period("sampling period h", h)?;
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(-a * h));
    m.view_mut((0, n), (n, n)).copy_from(&(q * h));
    m.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * h));
    let e = expm(&m)?;
    let phi = e.view((n, n), (n, n)).transpose();
    let qd = &phi * e.view((0, n), (n, n));
    // Qd is symmetric in exact arithmetic; averaging removes the rounding
    // asymmetry so that factorisations downstream see a symmetric matrix.
    let qd = (&qd + qd.transpose()) * 0.5;
    Ok((phi, qd))
}

/// Which states are reset (sampled) and how often, for the multirate
/// covariance: `period_of[i] = Some(N)` resets row and column `i` of the
/// covariance every `N` record periods; `None` never resets it.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Resets {
    /// Per state, its sampling multiple of the record period, if sampled.
    pub period_of: Vec<Option<usize>>,
}

impl Resets {
    /// No state is ever reset: the open-loop covariance growth.
    pub fn none(n: usize) -> Self {
        Resets {
            period_of: vec![None; n],
        }
    }

    fn check(&self, n: usize) -> Result<()> {
        if self.period_of.len() != n {
            return Err(Error::invalid(
                "covariance resets",
                format!(
                    "list {} states but the system has {n}",
                    self.period_of.len()
                ),
            ));
        }
        if let Some(i) = self.period_of.iter().position(|p| *p == Some(0)) {
            return Err(Error::invalid(
                "covariance resets",
                format!("state {i} has a sampling multiple of 0"),
            ));
        }
        Ok(())
    }

    /// Zeroes row and column `i` of `g` for every state sampled at record `k`.
    fn apply(&self, g: &mut DMatrix<f64>, k: usize) {
        for (i, p) in self.period_of.iter().enumerate() {
            if let Some(p) = p {
                if k.is_multiple_of(*p) {
                    g.row_mut(i).fill(0.0);
                    g.column_mut(i).fill(0.0);
                }
            }
        }
    }
}

/// A covariance time history: the variances (diagonal of the covariance)
/// at `t = k * record_period`, `k = 0..=records`, taken just before any
/// reset due at that instant, so a sampled state shows the peak it reached.
#[derive(Debug, Clone, PartialEq)]
pub struct CovarianceHistory {
    /// Record times in seconds.
    pub times: Vec<f64>,
    /// Variances of every state at each record time.
    pub variances: Vec<DVector<f64>>,
    /// The full covariance after the last record (and its resets).
    pub last: DMatrix<f64>,
}

impl CovarianceHistory {
    /// The first time at which the variance of `state` reaches `level`,
    /// interpolated linearly between records; `None` if it never does.
    pub fn time_to_reach(&self, state: usize, level: f64) -> Option<f64> {
        let mut prev: Option<(f64, f64)> = None;
        for (t, v) in self.times.iter().zip(&self.variances) {
            let x = *v.get(state)?;
            if x >= level {
                return Some(match prev {
                    Some((t0, x0)) if x > x0 => t0 + (t - t0) * (level - x0) / (x - x0),
                    _ => *t,
                });
            }
            prev = Some((*t, x));
        }
        None
    }
}

fn check_history_args(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    g0: &DMatrix<f64>,
    record_period: f64,
    resets: &Resets,
) -> Result<()> {
    check_square("A", a)?;
    let n = a.nrows();
    check_shape("Q", q, n, n, "states x states")?;
    check_shape("initial covariance G0", g0, n, n, "states x states")?;
    check_finite("A", a)?;
    check_finite("Q", q)?;
    check_finite("initial covariance G0", g0)?;
    check_period("record period", record_period)?;
    resets.check(n)
}

/// Exact covariance propagation `G(k+1) = Phi G(k) Phi^T + Qd(h)` with the
/// record period as `h`, starting from `g0`, with multirate resets.
pub fn covariance_exact(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    g0: &DMatrix<f64>,
    record_period: f64,
    records: usize,
    resets: &Resets,
) -> Result<CovarianceHistory> {
    check_history_args(a, q, g0, record_period, resets)?;
    let (phi, qd) = van_loan_q(a, q, record_period)?;
    let mut g = g0.clone();
    let mut hist = start_history(&mut g, resets, records);
    for k in 1..=records {
        g = &phi * &g * phi.transpose() + &qd;
        record(&mut hist, &mut g, resets, k, record_period);
    }
    hist.last = g;
    Ok(hist)
}

/// The study's Euler step for the covariance equation,
/// `dt = 1 / (2 |A|_F 10^4)`.
pub fn study_euler_step(a: &DMatrix<f64>) -> Result<f64> {
    check_finite("A", a)?;
    let f = a.norm();
    if f == 0.0 {
        return Err(Error::invalid(
            "A",
            "is zero, so the study's Euler step 1 / (2 |A|_F 10^4) is infinite",
        ));
    }
    Ok(1.0 / (2.0 * f * 1e4))
}

/// Euler integration of `G' = A G + G A^T + Q`, the study's method, with
/// the same records and resets as [`covariance_exact`]. Each record period
/// is split into `ceil(record_period / study_euler_step(A))` equal steps, so
/// the step never exceeds the study's and records fall on step boundaries.
pub fn covariance_euler(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    g0: &DMatrix<f64>,
    record_period: f64,
    records: usize,
    resets: &Resets,
) -> Result<CovarianceHistory> {
    check_history_args(a, q, g0, record_period, resets)?;
    let dt_max = study_euler_step(a)?;
    let steps = (record_period / dt_max).ceil().max(1.0) as usize;
    let dt = record_period / steps as f64;
    let mut g = g0.clone();
    let mut hist = start_history(&mut g, resets, records);
    let n = a.nrows();
    let at = a.transpose();
    let (mut ag, mut gat) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    for k in 1..=records {
        for _ in 0..steps {
            // G += dt (A G + G A^T + Q), without allocating: millions of
            // these steps make up one history.
            a.mul_to(&g, &mut ag);
            g.mul_to(&at, &mut gat);
            for ((gi, (x, y)), qi) in g.iter_mut().zip(ag.iter().zip(gat.iter())).zip(q.iter()) {
                *gi += dt * (x + y + qi);
            }
        }
        record(&mut hist, &mut g, resets, k, record_period);
    }
    hist.last = g;
    Ok(hist)
}

fn start_history(g: &mut DMatrix<f64>, resets: &Resets, records: usize) -> CovarianceHistory {
    let mut hist = CovarianceHistory {
        times: Vec::with_capacity(records + 1),
        variances: Vec::with_capacity(records + 1),
        last: DMatrix::zeros(0, 0),
    };
    record(&mut hist, g, resets, 0, 0.0);
    hist
}

fn record(
    hist: &mut CovarianceHistory,
    g: &mut DMatrix<f64>,
    resets: &Resets,
    k: usize,
    record_period: f64,
) {
    hist.times.push(k as f64 * record_period);
    hist.variances.push(g.diagonal());
    resets.apply(g, k);
}

/// A small, seeded, portable source of standard normal numbers
/// (xoshiro256++ for the bits, the Marsaglia polar method for the normals).
/// The same seed gives the same sequence on every platform, so a noisy run
/// is reproducible bit for bit; the whole state is `state()` and can be
/// saved and restored.
#[derive(Debug, Clone, PartialEq)]
pub struct Gaussian {
    s: [u64; 4],
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator seeded by expanding `seed` with SplitMix64 (any seed,
    /// zero included, gives a valid non-zero state).
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        Gaussian {
            s: [next(), next(), next(), next()],
            spare: None,
        }
    }

    /// The complete state: the four words and the cached second normal.
    pub fn state(&self) -> ([u64; 4], Option<f64>) {
        (self.s, self.spare)
    }

    /// Restores a state from [`Gaussian::state`].
    pub fn from_state(s: [u64; 4], spare: Option<f64>) -> Self {
        Gaussian { s, spare }
    }

    fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[0].wrapping_add(s[3]).rotate_left(23).wrapping_add(s[0]);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// Uniform in (-1, 1).
    fn uniform_pm1(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 52) as f64 - 1.0
    }

    /// One standard normal sample.
    pub fn sample(&mut self) -> f64 {
        if let Some(v) = self.spare.take() {
            return v;
        }
        loop {
            let (u, v) = (self.uniform_pm1(), self.uniform_pm1());
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * s.ln() / s).sqrt();
                self.spare = Some(v * f);
                return u * f;
            }
        }
    }
}

/// A factor `L` with `L L^T = Q` for a symmetric positive semidefinite
/// `Q`, from its eigendecomposition (so a singular `Q`, as from noise
/// entering through fewer channels than states, is fine). Eigenvalues below
/// `-1e-12 max|Q|` mean `Q` is not semidefinite and are an error; smaller
/// negative rounding is clipped to zero.
pub fn psd_factor(what: &str, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_square(what, q)?;
    check_finite(what, q)?;
    let scale = q.amax();
    if (q - q.transpose()).amax() > 1e-12 * scale.max(f64::MIN_POSITIVE) {
        return Err(Error::invalid(what, "must be symmetric"));
    }
    let eig = nalgebra::SymmetricEigen::new((q + q.transpose()) * 0.5);
    let min = eig
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if min < -1e-12 * scale {
        return Err(Error::invalid(
            what,
            format!("must be positive semidefinite, but has the eigenvalue {min:e}"),
        ));
    }
    let mut v = eig.eigenvectors;
    for (j, lambda) in eig.eigenvalues.iter().enumerate() {
        let s = lambda.max(0.0).sqrt();
        v.column_mut(j).scale_mut(s);
    }
    Ok(v)
}
