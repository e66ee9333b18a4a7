//! Dense linear-algebra building blocks the rest of the core shares.
//!
//! Input validation (shape, finiteness, periods), an LU solve that refuses a
//! singular matrix instead of returning garbage, the matrix exponential, and
//! a real Schur form with a convergence limit. Everything here works on
//! `DMatrix<f64>` because the public API is dynamic in dimension.

use nalgebra::{DMatrix, Schur};

use crate::error::{Error, Result};

/// Checks that every entry of `m` is finite.
pub fn check_finite(what: &str, m: &DMatrix<f64>) -> Result<()> {
    // Column-major order, so the first bad entry reported is the first one
    // found in storage; rows and columns are recomputed from the index.
    match m.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::NonFinite {
            what: what.to_string(),
            row: i % m.nrows(),
            col: i / m.nrows(),
            value: m[i],
        }),
    }
}

/// Checks that `m` is `rows x cols`; `expected` explains the shape in words.
pub fn check_shape(
    what: &str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
    expected: &str,
) -> Result<()> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(Error::Dimension {
            what: what.to_string(),
            expected: format!("{rows}x{cols} ({expected})"),
            rows: m.nrows(),
            cols: m.ncols(),
        })
    }
}

/// Checks that `m` is square and not empty.
pub fn check_square(what: &str, m: &DMatrix<f64>) -> Result<()> {
    if m.nrows() == m.ncols() && m.nrows() > 0 {
        Ok(())
    } else {
        Err(Error::Dimension {
            what: what.to_string(),
            expected: "square and non-empty".to_string(),
            rows: m.nrows(),
            cols: m.ncols(),
        })
    }
}

/// Checks that a period or time step is positive and finite.
pub fn check_period(what: &str, h: f64) -> Result<()> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(Error::NonPositivePeriod {
            what: what.to_string(),
            value: h,
        })
    }
}

/// Checks that a scalar is finite.
pub fn check_scalar(what: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::NonFinite {
            what: what.to_string(),
            row: 0,
            col: 0,
            value: v,
        })
    }
}

/// Solves `m x = rhs`, refusing a matrix that is singular to working
/// precision. `what` names `m` in the error and `why` says what a
/// singular `m` means for the caller.
pub fn solve(m: &DMatrix<f64>, rhs: &DMatrix<f64>, what: &str, why: &str) -> Result<DMatrix<f64>> {
    let lu = m.clone().lu();
    // The ratio of the smallest to the largest pivot is a cheap stand-in for
    // the reciprocal condition number: it catches exact and near-exact
    // singularity (a pole at z = -1 for I + Phi, an algebraic loop) without
    // the cost of an SVD on every call.
    let u = lu.u();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for i in 0..u.nrows() {
        let p = u[(i, i)].abs();
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let tol = (m.nrows().max(1) as f64) * f64::EPSILON;
    if u.nrows() > 0 && !(hi > 0.0 && lo > tol * hi) {
        return Err(Error::singular(what, why));
    }
    let x = lu.solve(rhs).ok_or_else(|| Error::singular(what, why))?;
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(Error::singular(what, why))
    }
}

/// Inverse of `m`, refusing a singular matrix (see [`solve`]).
pub fn inverse(m: &DMatrix<f64>, what: &str, why: &str) -> Result<DMatrix<f64>> {
    solve(m, &DMatrix::identity(m.nrows(), m.nrows()), what, why)
}

/// `m^k` by repeated squaring; `m^0 = I`.
pub fn power(m: &DMatrix<f64>, mut k: usize) -> DMatrix<f64> {
    let n = m.nrows();
    let mut result = DMatrix::identity(n, n);
    let mut base = m.clone();
    while k > 0 {
        if k & 1 == 1 {
            result = &result * &base;
        }
        k >>= 1;
        if k > 0 {
            base = &base * &base;
        }
    }
    result
}

/// Induced 1-norm (largest absolute column sum).
pub fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Coefficients `c_0..=c_m` of the diagonal [m/m] Padé approximant of
/// `exp`, normalised to `c_0 = 1`. From the closed form
/// `c_k = (2m-k)! m! / ((2m)! k! (m-k)!)`, by the ratio of successive terms.
fn pade_coefficients(m: usize) -> Vec<f64> {
    let mut c = vec![1.0; m + 1];
    for k in 1..=m {
        c[k] = c[k - 1] * (m - k + 1) as f64 / (k as f64 * (2 * m - k + 1) as f64);
    }
    c
}

/// Largest 1-norm for which the [m/m] Padé approximant, without scaling,
/// meets double-precision backward error (Higham, "The scaling and squaring
/// method for the matrix exponential revisited", 2005, table 2.3).
const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_230e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068),
    (13, 5.371_920_351_148_152),
];

/// Matrix exponential by scaling and squaring with a Padé approximant of
/// degree 3, 5, 7, 9 or 13 chosen from the 1-norm (Higham 2005). Small
/// arguments, the common case for `A h` with a short sampling period, take
/// the low degrees and cost only a few products.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_square("argument of expm", a)?;
    check_finite("argument of expm", a)?;
    let n = a.nrows();
    let nrm = norm1(a);
    for &(m, theta) in &THETA[..4] {
        if nrm <= theta {
            return pade_low(a, m);
        }
    }
    // Scale so the norm is within theta_13, approximate, then square back.
    let theta13 = THETA[4].1;
    let s = if nrm > theta13 {
        (nrm / theta13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    let scaled = a * 2f64.powi(-s);
    let mut r = pade13(&scaled)?;
    let mut tmp = DMatrix::zeros(n, n);
    for _ in 0..s {
        r.mul_to(&r, &mut tmp);
        std::mem::swap(&mut r, &mut tmp);
    }
    Ok(r)
}

/// Finishes a Padé approximant: `(V - U)^-1 (V + U)`.
fn pade_finish(u: DMatrix<f64>, v: DMatrix<f64>) -> Result<DMatrix<f64>> {
    let p = &v + &u;
    let q = v - u;
    solve(
        &q,
        &p,
        "denominator of the Pade approximant in expm",
        "the argument's norm is too large or it is badly scaled",
    )
}

/// Padé approximant of degree 3, 5, 7 or 9, by Horner-free even powers.
fn pade_low(a: &DMatrix<f64>, m: usize) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let c = pade_coefficients(m);
    let a2 = a * a;
    // Even powers A^0, A^2, ..., A^(m-1) are shared by U and V.
    let mut evens = vec![DMatrix::identity(n, n), a2.clone()];
    while evens.len() < m.div_ceil(2) {
        let next = evens[evens.len() - 1].clone() * &a2;
        evens.push(next);
    }
    let mut uu = DMatrix::zeros(n, n);
    let mut v = DMatrix::zeros(n, n);
    for (j, p) in evens.iter().enumerate() {
        uu += p * c[2 * j + 1];
        v += p * c[2 * j];
    }
    let u = a * uu;
    pade_finish(u, v)
}

/// Padé approximant of degree 13 with the usual six-product evaluation.
fn pade13(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let c = pade_coefficients(13);
    let id = DMatrix::<f64>::identity(n, n);
    let a2 = a * a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let inner_u = &a6 * c[13] + &a4 * c[11] + &a2 * c[9];
    let u = a * (&a6 * inner_u + &a6 * c[7] + &a4 * c[5] + &a2 * c[3] + &id * c[1]);
    let inner_v = &a6 * c[12] + &a4 * c[10] + &a2 * c[8];
    let v = &a6 * inner_v + &a6 * c[6] + &a4 * c[4] + &a2 * c[2] + id * c[0];
    pade_finish(u, v)
}

/// Real Schur form `a = q t q^T`, with `t` upper quasi-triangular.
pub fn real_schur(a: &DMatrix<f64>, what: &str) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    let limit = 100 * n.max(1);
    Schur::try_new(a.clone(), f64::EPSILON, limit)
        .map(|s| s.unpack())
        .ok_or_else(|| Error::NoConvergence {
            what: format!("real Schur decomposition of {what}"),
            iterations: limit,
        })
}

/// Kronecker product `a ⊗ b`.
pub fn kron(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let (ra, ca) = a.shape();
    let (rb, cb) = b.shape();
    let mut k = DMatrix::zeros(ra * rb, ca * cb);
    for i in 0..ra {
        for j in 0..ca {
            k.view_mut((i * rb, j * cb), (rb, cb)).copy_from(&(b * a[(i, j)]));
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pade_coefficients_match_the_closed_form() {
        // [3/3]: 1, 1/2, 1/10, 1/120.
        let c = pade_coefficients(3);
        let want = [1.0, 0.5, 0.1, 1.0 / 120.0];
        for (got, want) in c.iter().zip(want) {
            assert!((got - want).abs() < 1e-16, "{got} vs {want}");
        }
    }

    #[test]
    fn expm_of_a_rotation_generator_is_a_rotation_at_every_degree() {
        // exp([[0, t], [-t, 0]]) = [[cos t, sin t], [-sin t, cos t]]; the
        // values of t walk through every Padé degree and some squaring.
        for t in [1e-3, 0.2, 0.9, 2.0, 5.0, 40.0] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, t, -t, 0.0]);
            let e = expm(&a).unwrap();
            let want = DMatrix::from_row_slice(2, 2, &[t.cos(), t.sin(), -t.sin(), t.cos()]);
            assert!((e - want).amax() < 1e-13 * t.max(1.0), "t = {t}");
        }
    }

    #[test]
    fn solve_reports_a_singular_matrix_by_name() {
        let m = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let err = inverse(&m, "I + Phi", "a pole at z = -1").unwrap_err();
        assert_eq!(
            err.to_string(),
            "I + Phi is singular to working precision: a pole at z = -1"
        );
    }

    #[test]
    fn check_finite_names_the_entry() {
        let mut m = DMatrix::zeros(2, 3);
        m[(1, 2)] = f64::NAN;
        assert_eq!(
            check_finite("A", &m).unwrap_err().to_string(),
            "A[1,2] is not finite (NaN)"
        );
    }
}
