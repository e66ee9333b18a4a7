//! The design tools of the method: choosing a multirate sampling policy
//! from the open-loop plant (covariance divergence, the z-plane margin,
//! wordlength), and the two-parameter root locus of one channel with its
//! transfer-function factors in the z, w and w' planes.
//!
//! Sampling policy. White noise of intensity `Qc` through `B` drives the
//! open loop from zero covariance; a state's divergence time is when its
//! variance first reaches the level the designer accepts (the exact
//! discrete propagation `G <- Phi G Phi^T + Qd` on a fine record grid,
//! linear between records). An input's time is the earliest time at which
//! noise through that input alone brings any state to its level (an input
//! that brings none there takes the slowest rate). The base period is the
//! largest preferred number (1, 1.25, 2, 2.5, 5 times a power of ten) not
//! above the shortest time, and every state and input gets the largest
//! power-of-two multiple of it not above its own time, so the program
//! period is the largest multiple.
//!
//! Root locus. For the channel `u_j -> y_i` at period `h`, `G(z) = N(z) /
//! D(z)` with `D` the characteristic polynomial of `Phi` and
//! `N = c adj(zI - Phi) psi + d D`; the loop `u = v - K y` has the poles of `D + K N`. For
//! a grid of gains the roots are continued from one gain to the next by the
//! Aberth-Ehrlich iteration (a companion-matrix eigenvalue solve when it
//! does not converge), which is what makes a 100 x 200 grid cheap. The
//! polynomials are kept in the variable `y = z - 1` (the delta operator's
//! form): sampled slow modes crowd around z = 1, and in z their
//! coefficients would lose the digits that tell those roots apart.

use std::f64::consts::PI;

mod decouple;

pub use decouple::{cancelled_zeros, decouple, decouple_in, Decoupling, Plane};

use crate::analysis::{MarginRule, PoleLimit};
use crate::c2d::{eigenvalues, zoh};
use crate::linalg::{check_finite, check_period, check_shape};
use crate::noise::{covariance_exact, CovarianceHistory, Resets};
use crate::wplane::z_to_w;
use crate::{Complex, Continuous, DMatrix, DVector, Error, Result};

/// What the policy search needs.
#[derive(Debug, Clone)]
pub struct PolicyProblem<'a> {
    /// State names (for messages and tables).
    pub states: &'a [String],
    /// Input names.
    pub inputs: &'a [String],
    /// `A`.
    pub a: &'a DMatrix<f64>,
    /// `B`.
    pub b: &'a DMatrix<f64>,
    /// Noise intensity at the inputs (inputs x inputs).
    pub qc: &'a DMatrix<f64>,
    /// The accepted variance of each state.
    pub thresholds: &'a [f64],
    /// The record step of the histories, s.
    pub resolution: f64,
    /// How long to propagate, s.
    pub horizon: f64,
    /// A base period to use instead of the proposed one.
    pub base: Option<f64>,
}

/// A proposed policy.
#[derive(Debug, Clone, PartialEq)]
pub struct Policy {
    /// Divergence time of each state, s.
    pub state_times: Vec<f64>,
    /// Time of each input (`None`: it brings no state to its level).
    pub input_times: Vec<Option<f64>>,
    /// The base period, s.
    pub base: f64,
    /// Multiple of the base period of each state.
    pub state_multiples: Vec<u64>,
    /// Multiple of each input.
    pub input_multiples: Vec<u64>,
    /// The open-loop history (exact).
    pub history: CovarianceHistory,
}

/// The largest preferred number (1, 1.25, 2, 2.5, 5 times 10^k) not above
/// `t` (> 0).
pub fn preferred_at_most(t: f64) -> f64 {
    let decade = 10f64.powf(t.log10().floor());
    [5.0, 2.5, 2.0, 1.25, 1.0]
        .iter()
        .map(|m| m * decade)
        .find(|v| *v <= t * (1.0 + 1e-12))
        .unwrap_or(decade)
}

fn power_of_two_at_most(m: f64) -> u64 {
    let mut p = 1u64;
    while ((p * 2) as f64) <= m * (1.0 + 1e-12) {
        p *= 2;
    }
    p
}

impl PolicyProblem<'_> {
    fn check(&self) -> Result<usize> {
        let n = self.a.nrows();
        check_shape("A", self.a, n, n, "states x states")?;
        check_shape("B", self.b, n, self.b.ncols(), "states x inputs")?;
        let m = self.b.ncols();
        check_shape("Qc", self.qc, m, m, "inputs x inputs")?;
        check_finite("Qc", self.qc)?;
        if self.thresholds.len() != n || self.states.len() != n || self.inputs.len() != m {
            return Err(Error::invalid(
                "policy",
                format!(
                    "{} thresholds and {} state names for {n} states, {} input names for {m} inputs",
                    self.thresholds.len(),
                    self.states.len(),
                    self.inputs.len()
                ),
            ));
        }
        for (name, t) in self.states.iter().zip(self.thresholds) {
            if !(t.is_finite() && *t > 0.0) {
                return Err(Error::invalid(
                    format!("threshold of state '{name}'"),
                    format!("must be a positive variance, got {t}"),
                ));
            }
        }
        check_period("resolution", self.resolution)?;
        check_period("horizon", self.horizon)?;
        if let Some(b) = self.base {
            check_period("base period", b)?;
        }
        Ok(n)
    }

    fn records(&self) -> usize {
        (self.horizon / self.resolution).ceil().max(1.0) as usize
    }

    /// The exact history from zero covariance with state noise intensity
    /// `q`, over the horizon at the resolution.
    fn propagate(&self, q: &DMatrix<f64>, resets: &Resets) -> Result<CovarianceHistory> {
        let n = self.a.nrows();
        covariance_exact(
            self.a,
            q,
            &DMatrix::zeros(n, n),
            self.resolution,
            self.records(),
            resets,
        )
    }

    /// The open-loop history with noise through all inputs.
    pub fn history(&self) -> Result<CovarianceHistory> {
        let n = self.check()?;
        self.propagate(&(self.b * self.qc * self.b.transpose()), &Resets::none(n))
    }

    /// Proposes the policy; a state that never reaches its level within
    /// the horizon is an error naming it.
    pub fn propose(&self) -> Result<Policy> {
        let n = self.check()?;
        let history = self.history()?;
        let mut state_times = Vec::with_capacity(n);
        for i in 0..n {
            let t = history
                .time_to_reach(i, self.thresholds[i])
                .ok_or_else(|| {
                    let last = history.variances.last().map_or(0.0, |v| v[i]);
                    Error::invalid(
                        format!("threshold of state '{}'", self.states[i]),
                        format!(
                            "is never reached within the horizon of {} s (the variance ends at {last:.4e} < {:.4e}): raise the horizon or lower the threshold",
                            self.horizon, self.thresholds[i]
                        ),
                    )
                })?;
            state_times.push(t);
        }
        let mut input_times = Vec::with_capacity(self.b.ncols());
        for j in 0..self.b.ncols() {
            let col = self.b.column(j);
            let h = self.propagate(&(col * col.transpose() * self.qc[(j, j)]), &Resets::none(n))?;
            let t = (0..n)
                .filter_map(|i| h.time_to_reach(i, self.thresholds[i]))
                .fold(None, |acc: Option<f64>, t| {
                    Some(acc.map_or(t, |a| a.min(t)))
                });
            input_times.push(t);
        }
        let fastest = state_times.iter().copied().fold(f64::INFINITY, f64::min);
        let base = self.base.unwrap_or_else(|| preferred_at_most(fastest));
        let multiple = |t: f64| power_of_two_at_most((t / base).max(1.0));
        let state_multiples: Vec<u64> = state_times.iter().map(|&t| multiple(t)).collect();
        let slowest = state_multiples.iter().copied().max().unwrap_or(1);
        let input_multiples = input_times
            .iter()
            .map(|t| t.map_or(slowest, multiple).min(slowest))
            .collect();
        Ok(Policy {
            state_times,
            input_times,
            base,
            state_multiples,
            input_multiples,
            history,
        })
    }
}

/// The covariance under a policy: the history with the row and column of
/// each state reset at its sampling instants, recorded every `resolution`
/// (which must divide the base period).
pub fn policy_history(p: &PolicyProblem, policy: &Policy) -> Result<CovarianceHistory> {
    p.check()?;
    let sub = (policy.base / p.resolution).round();
    if sub < 1.0 || ((sub * p.resolution) - policy.base).abs() > 1e-9 * policy.base {
        return Err(Error::invalid(
            "resolution",
            format!(
                "{} s does not divide the base period {} s",
                p.resolution, policy.base
            ),
        ));
    }
    let sub = sub as usize;
    let resets = Resets {
        period_of: policy
            .state_multiples
            .iter()
            .map(|&m| Some(m as usize * sub))
            .collect(),
    };
    p.propagate(&(p.b * p.qc * p.b.transpose()), &resets)
}

/// One mode's limits: the continuous pole, the largest period the margin
/// rule allows (radius and angle parts) and the Nyquist limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeBoundary {
    /// Continuous pole (upper half plane for a pair).
    pub s: Complex<f64>,
    /// `ln(0.45) / sigma`.
    pub by_radius: Option<f64>,
    /// `(pi / 4) / omega`.
    pub by_angle: Option<f64>,
    /// `pi / omega`: two samples per cycle.
    pub nyquist: Option<f64>,
}

impl ModeBoundary {
    /// The binding part of the margin rule ([`PoleLimit::limit`]).
    pub fn limit(&self) -> Option<f64> {
        PoleLimit {
            s: self.s,
            by_radius: self.by_radius,
            by_angle: self.by_angle,
        }
        .limit()
    }
}

/// The modes of `A`: its eigenvalues with each conjugate pair listed once
/// (upper half plane), fastest first.
fn modes(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let mut poles: Vec<Complex<f64>> = eigenvalues(a, "A")?
        .into_iter()
        .filter(|s| s.im >= 0.0)
        .collect();
    poles.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
    Ok(poles)
}

/// The period boundaries of every mode of `A` (pairs listed once).
pub fn boundaries(a: &DMatrix<f64>, rule: &MarginRule) -> Result<Vec<ModeBoundary>> {
    let report = rule.apply(&modes(a)?)?;
    Ok(report
        .poles
        .iter()
        .map(|l| ModeBoundary {
            s: l.s,
            by_radius: l.by_radius,
            by_angle: l.by_angle,
            nyquist: (l.s.im != 0.0).then(|| PI / l.s.im.abs()),
        })
        .collect())
}

// ------------------------------------------------------------ polynomials

/// Monic polynomial (highest power first) with the given roots; real parts
/// of the coefficients (the roots come in conjugate pairs).
fn poly_from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (k, v) in c.iter().enumerate() {
            next[k] += v;
            next[k + 1] -= v * r;
        }
        c = next;
    }
    c.iter().map(|v| v.re).collect()
}

/// Roots of a polynomial (highest power first, leading coefficient
/// non-zero) from its companion matrix.
fn roots(p: &[f64]) -> Result<Vec<Complex<f64>>> {
    let lead = p.first().copied().unwrap_or(0.0);
    let n = p.len().saturating_sub(1);
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut m = DMatrix::zeros(n, n);
    for k in 0..n {
        m[(0, k)] = -p[k + 1] / lead;
    }
    for k in 1..n {
        m[(k, k - 1)] = 1.0;
    }
    eigenvalues(&m, "companion matrix")
}

fn eval(p: &[f64], z: Complex<f64>) -> Complex<f64> {
    p.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * z + c)
}

fn eval_d(p: &[f64], z: Complex<f64>) -> Complex<f64> {
    let n = p.len().saturating_sub(1);
    p.iter()
        .take(n)
        .enumerate()
        .fold(Complex::new(0.0, 0.0), |acc, (k, &c)| {
            acc * z + c * (n - k) as f64
        })
}

/// Refines `z` (roots of `p`, as many as its degree) in place by the
/// Aberth-Ehrlich iteration; false if it did not converge. Magnitudes are
/// compared squared: `hypot` would cost more than the arithmetic.
fn aberth(p: &[f64], z: &mut [Complex<f64>]) -> bool {
    let one = Complex::new(1.0, 0.0);
    for _ in 0..60 {
        let mut moved = false;
        for k in 0..z.len() {
            let zk = z[k];
            let pk = eval(p, zk);
            // Converged when the value is within the rounding error of
            // Horner's rule at this point (with a margin): closer than that
            // the iteration only chases noise, which clustered roots (a
            // pole and zero near z = 1) would make it do for ever.
            let r = zk.norm_sqr().sqrt();
            let bound = 64.0 * f64::EPSILON * p.iter().fold(0.0, |acc, c| acc * r + c.abs());
            if pk.norm_sqr() <= bound * bound {
                continue;
            }
            let ratio = pk / eval_d(p, zk);
            let mut s = Complex::new(0.0, 0.0);
            for (j, zj) in z.iter().enumerate() {
                if j != k {
                    s += one / (zk - zj);
                }
            }
            let step = ratio / (one - ratio * s);
            if !(step.re.is_finite() && step.im.is_finite()) {
                return false;
            }
            z[k] = zk - step;
            if step.norm_sqr() > 1e-26 * zk.norm_sqr().max(1.0) {
                moved = true;
            }
        }
        if !moved {
            return true;
        }
    }
    false
}

/// The factors of a SISO transfer function: `gain * prod(x - zeros) /
/// prod(x - poles)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Factors {
    /// Leading gain.
    pub gain: f64,
    /// Finite zeros.
    pub zeros: Vec<Complex<f64>>,
    /// Poles.
    pub poles: Vec<Complex<f64>>,
}

/// One channel at one period: its polynomials and z-plane factors.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Period, s.
    pub h: f64,
    /// `D` as a polynomial in `y = z - 1`, monic, highest power first.
    pub den: Vec<f64>,
    /// `N` in `y = z - 1`, same length as `den`.
    pub num: Vec<f64>,
    /// Factors in z.
    pub z: Factors,
}

/// The channel `input -> output` of `sys` sampled with a zero-order hold.
pub fn channel(sys: &Continuous, input: usize, output: usize, h: f64) -> Result<Channel> {
    if input >= sys.inputs() || output >= sys.outputs() {
        return Err(Error::invalid(
            "channel",
            format!(
                "input {input} / output {output} out of range ({} inputs, {} outputs)",
                sys.inputs(),
                sys.outputs()
            ),
        ));
    }
    let d = zoh(sys, h)?;
    let phi = d.phi();
    let psi = d.psi().column(input).into_owned();
    let c = d.c().row(output).into_owned();
    let dd = d.d()[(output, input)];
    let poles = eigenvalues(phi, "Phi")?;
    let one = Complex::new(1.0, 0.0);
    let minus_one =
        |v: &[Complex<f64>]| -> Vec<Complex<f64>> { v.iter().map(|p| p - one).collect() };
    let den = poly_from_roots(&minus_one(&poles));
    // det(zI - Phi + psi c) = D(z) (1 + c (zI - Phi)^-1 psi), so
    // c adj(zI - Phi) psi = charpoly(Phi - psi c) - D.
    let shifted = poly_from_roots(&minus_one(&eigenvalues(&(phi - &psi * &c), "Phi - psi c")?));
    let num: Vec<f64> = shifted
        .iter()
        .zip(&den)
        .map(|(s, dv)| s - dv + dd * dv)
        .collect();
    let z = factors(&num, &poles)?;
    Ok(Channel { h, den, num, z })
}

/// Factors of `num / den` (in `y = z - 1`) given the z poles (numerator
/// coefficients that are negligible against the largest are treated as
/// zero, so the degree is the true one).
fn factors(num: &[f64], poles: &[Complex<f64>]) -> Result<Factors> {
    let big = num.iter().map(|c| c.abs()).fold(0.0, f64::max);
    let first = num
        .iter()
        .position(|c| c.abs() > 1e-10 * big)
        .unwrap_or(num.len());
    if first == num.len() {
        return Ok(Factors {
            gain: 0.0,
            zeros: Vec::new(),
            poles: poles.to_vec(),
        });
    }
    let one = Complex::new(1.0, 0.0);
    Ok(Factors {
        gain: num[first],
        zeros: roots(&num[first..])?.into_iter().map(|y| y + one).collect(),
        poles: poles.to_vec(),
    })
}

/// The factors mapped to the w plane (`scale` 1) or the w' plane (`scale`
/// 2/h): poles and zeros by `w = (z - 1)/(z + 1)`, each zero at infinity
/// becomes a zero at `w = 1` (w' = 2/h), and the gain matches the
/// transfer function at a test point.
pub fn map_factors(ch: &Channel, scale: f64) -> Factors {
    let n = ch.z.poles.len();
    let m = ch.z.zeros.len();
    let map = |z: Complex<f64>| z_to_w(z) * scale;
    let mut zeros: Vec<Complex<f64>> = ch.z.zeros.iter().map(|&z| map(z)).collect();
    zeros.extend(std::iter::repeat_n(Complex::new(scale, 0.0), n - m));
    let poles: Vec<Complex<f64>> = ch.z.poles.iter().map(|&z| map(z)).collect();
    // G(w) at a point away from every root, through z = (1 + w)/(1 - w).
    let w0 = Complex::new(0.3141, 0.2718) * scale;
    let z0 = (Complex::new(1.0, 0.0) + w0 / scale) / (Complex::new(1.0, 0.0) - w0 / scale);
    let y0 = z0 - Complex::new(1.0, 0.0);
    let g = eval(&ch.num, y0) / eval(&ch.den, y0);
    let shape = zeros
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, z| acc * (w0 - z))
        / poles
            .iter()
            .fold(Complex::new(1.0, 0.0), |acc, p| acc * (w0 - p));
    Factors {
        gain: (g / shape).re,
        zeros,
        poles,
    }
}

/// The two-parameter root locus: for each period, the closed-loop z poles
/// of `u = v - K y` for each gain (`[period][gain][pole]`).
pub fn root_locus(
    sys: &Continuous,
    input: usize,
    output: usize,
    periods: &[f64],
    gains: &[f64],
) -> Result<Vec<Vec<Vec<Complex<f64>>>>> {
    for (k, g) in gains.iter().enumerate() {
        if !g.is_finite() {
            return Err(Error::invalid(
                "gains",
                format!("gain {k} is {g}, not a finite number"),
            ));
        }
    }
    let mut out = Vec::with_capacity(periods.len());
    for &h in periods {
        let ch = channel(sys, input, output, h)?;
        let n = ch.den.len() - 1;
        let mut row: Vec<Vec<Complex<f64>>> = Vec::with_capacity(gains.len());
        let mut p = vec![0.0; n + 1];
        // Each gain starts from the roots of the previous one, extrapolated
        // along the locus from the two before (the first from the open-loop
        // poles, the roots of D at K = 0).
        let one = Complex::new(1.0, 0.0);
        let mut last: (f64, Vec<Complex<f64>>) =
            (0.0, ch.z.poles.iter().map(|p| p - one).collect());
        let mut before: Option<(f64, Vec<Complex<f64>>)> = None;
        for &k in gains {
            for (i, v) in p.iter_mut().enumerate() {
                *v = ch.den[i] + k * ch.num[i];
            }
            if p[0].abs() < 1e-300 {
                return Err(Error::invalid(
                    "gains",
                    format!("at K = {k} the closed loop loses its leading term (K d = -1): an algebraic loop"),
                ));
            }
            let mut current = last.1.clone();
            if let Some((k0, z0)) = &before {
                if last.0 != *k0 {
                    let s = (k - last.0) / (last.0 - k0);
                    for (c, (a, b)) in current.iter_mut().zip(last.1.iter().zip(z0)) {
                        *c = a + (a - b) * s;
                    }
                }
            }
            if k != 0.0 && !aberth(&p, &mut current) {
                current = roots(&p)?;
            }
            row.push(current.iter().map(|y| y + one).collect());
            before = Some(std::mem::replace(&mut last, (k, current)));
        }
        out.push(row);
    }
    Ok(out)
}

/// Bits needed per real mode `lambda` (negative real parts of the poles of
/// `A`) to keep quantisation's state noise below `sigma_x` at period `h`.
pub fn wordlengths(a: &DMatrix<f64>, sigma_x: f64, h: f64) -> Result<Vec<(Complex<f64>, f64)>> {
    modes(a)?
        .into_iter()
        .filter(|s| s.re < 0.0)
        .map(|s| Ok((s, crate::quantise::wordlength_for(s.re, h, sigma_x)?)))
        .collect()
}

/// The variance of every state at one instant of a history (linear
/// between records).
pub fn variance_at(history: &CovarianceHistory, t: f64) -> Option<DVector<f64>> {
    let k = history.times.iter().position(|&x| x >= t - 1e-12)?;
    if k == 0 || (history.times[k] - t).abs() < 1e-12 {
        return history.variances.get(k).cloned();
    }
    let (t0, t1) = (history.times[k - 1], history.times[k]);
    let s = (t - t0) / (t1 - t0);
    Some(&history.variances[k - 1] * (1.0 - s) + &history.variances[k] * s)
}

// ------------------------------------------------- pole placement (KNV 0)

type CMatrix = DMatrix<Complex<f64>>;

fn to_complex(m: &DMatrix<f64>) -> CMatrix {
    m.map(|v| Complex::new(v, 0.0))
}

/// An orthonormal basis of the null space of `m` (complex), from its SVD.
fn null_space(m: &CMatrix, dim: usize) -> CMatrix {
    let cols = m.ncols();
    // The right singular vectors of the smallest singular values: those of
    // m^H m, Hermitian, from a full SVD of the stacked matrix.
    let mut padded = CMatrix::zeros(m.nrows().max(cols), cols);
    padded.view_mut((0, 0), (m.nrows(), cols)).copy_from(m);
    let svd = padded.svd(false, true);
    let v_t = svd.v_t.unwrap_or_else(|| CMatrix::identity(cols, cols));
    let mut order: Vec<usize> = (0..cols).collect();
    order.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let mut out = CMatrix::zeros(cols, dim);
    for (k, &i) in order.iter().take(dim).enumerate() {
        for r in 0..cols {
            out[(r, k)] = v_t[(i, r)].conj();
        }
    }
    out
}

/// State feedback `H` with `eig(A - B H)` = `poles` (conjugate pairs
/// complete), by the robust eigenstructure assignment of Kautsky, Nichols
/// and Van Dooren (their method 0: each eigenvector in turn made as
/// orthogonal as its admissible subspace allows to the others). `B` must
/// have full column rank; no pole may be repeated more than `B` has
/// columns. Single-input placement is unique, and this returns it.
#[allow(clippy::needless_range_loop)] // j indexes poles, spaces and columns together
pub fn place_poles(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex<f64>],
) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    check_shape("A", a, n, n, "states x states")?;
    check_shape("B", b, n, b.ncols(), "states x inputs")?;
    check_finite("A", a)?;
    check_finite("B", b)?;
    let m = b.ncols();
    if poles.len() != n {
        return Err(Error::invalid(
            "poles",
            format!("{} poles for {n} states", poles.len()),
        ));
    }
    for p in poles {
        if !(p.re.is_finite() && p.im.is_finite()) {
            return Err(Error::invalid("poles", format!("{p} is not finite")));
        }
        if p.im != 0.0
            && !poles
                .iter()
                .any(|q| (q - p.conj()).norm() <= 1e-12 * p.norm())
        {
            return Err(Error::invalid(
                "poles",
                format!("{p} has no conjugate in the list: the gain would not be real"),
            ));
        }
        let count = poles
            .iter()
            .filter(|q| (*q - p).norm() <= 1e-12 * p.norm().max(1.0))
            .count();
        if count > m {
            return Err(Error::invalid(
                "poles",
                format!("{p} is asked {count} times but B has {m} columns: at most {m}"),
            ));
        }
    }
    // B = [U0 U1] [Z; 0].
    let qr = b.clone().qr();
    let (q_full, r) = (full_q(b), qr.r());
    let u0 = q_full.columns(0, m).into_owned();
    let u1 = q_full.columns(m, n - m).into_owned();
    let z = r.rows(0, m).into_owned();
    if z.diagonal().iter().any(|d| d.abs() <= 1e-12 * b.norm()) {
        return Err(Error::invalid("B", "does not have full column rank"));
    }
    // Order: real poles, then one of each conjugate pair (upper first).
    let mut reps: Vec<Complex<f64>> = poles.iter().copied().filter(|p| p.im >= 0.0).collect();
    reps.sort_by(|x, y| x.im.total_cmp(&y.im).then(x.re.total_cmp(&y.re)));
    let mut order: Vec<Complex<f64>> = Vec::with_capacity(n);
    for p in &reps {
        order.push(*p);
        if p.im > 0.0 {
            order.push(p.conj());
        }
    }
    let ac = to_complex(a);
    let u1h = to_complex(&u1).adjoint();
    // Admissible subspace of each eigenvector: null(U1^H (A - lambda I)).
    let spaces: Vec<CMatrix> = order
        .iter()
        .map(|&l| {
            if n == m {
                CMatrix::identity(n, n)
            } else {
                let shifted = &ac - CMatrix::identity(n, n) * l;
                null_space(&(&u1h * shifted), m)
            }
        })
        .collect();
    let mut x = CMatrix::zeros(n, n);
    for (j, s) in spaces.iter().enumerate() {
        // Start from a generic combination so repeated poles start apart.
        let mut v = CMatrix::zeros(s.ncols(), 1);
        for k in 0..s.ncols() {
            v[k] = Complex::new(1.0 + 0.37 * (j + k) as f64, 0.0);
        }
        let col = s * v;
        let norm = col.norm();
        x.set_column(j, &(col / Complex::new(norm, 0.0)).column(0));
    }
    let conj_pair = |j: usize| order[j].im < 0.0;
    for _sweep in 0..50 {
        let mut change: f64 = 0.0;
        for j in 0..n {
            if conj_pair(j) {
                continue;
            }
            // The direction orthogonal to every other eigenvector: the
            // last left singular vector of X without column j.
            let mut others = CMatrix::zeros(n, n - 1);
            let mut c = 0;
            for k in 0..n {
                if k != j {
                    others.set_column(c, &x.column(k));
                    c += 1;
                }
            }
            let y = null_space(&others.adjoint(), 1);
            let s = &spaces[j];
            let proj = s * (s.adjoint() * &y);
            let norm = proj.norm();
            if norm < 1e-300 {
                continue;
            }
            let new = proj / Complex::new(norm, 0.0);
            // Compare up to a phase.
            let overlap = (new.adjoint() * x.column(j))[(0, 0)].norm();
            change = change.max(1.0 - overlap);
            x.set_column(j, &new.column(0));
            if j + 1 < n && conj_pair(j + 1) {
                x.set_column(j + 1, &new.map(|v| v.conj()).column(0));
            }
        }
        if change < 1e-14 {
            break;
        }
    }
    // A - B H = X diag(poles) X^-1  =>  H = Z^-1 U0^T (A - M).
    let lambda = CMatrix::from_diagonal(&nalgebra::DVector::from_vec(order.clone()));
    let xinv = x.clone().try_inverse().ok_or_else(|| {
        Error::invalid(
            "poles",
            "the eigenvectors found are dependent: the placement is ill-posed",
        )
    })?;
    let mcl = (&x * lambda * xinv).map(|v| v.re);
    let rhs = u0.transpose() * (a - mcl);
    crate::linalg::solve(
        &z,
        &rhs,
        "Z of the QR factorisation of B",
        "B is rank deficient",
    )
}

/// The full `n x n` orthogonal factor of `B = Q R` (Householder).
fn full_q(b: &DMatrix<f64>) -> DMatrix<f64> {
    let n = b.nrows();
    let mut aug = DMatrix::zeros(n, n);
    aug.view_mut((0, 0), (n, b.ncols())).copy_from(b);
    // Columns beyond B's make the factorisation square; Q is complete.
    for k in b.ncols()..n {
        aug[(k, k)] = 1.0;
    }
    let qr = aug.qr();
    qr.q()
}
