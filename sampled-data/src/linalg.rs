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
    check_square(what, m)?;
    check_shape(
        &format!("right-hand side for {what}"),
        rhs,
        m.nrows(),
        rhs.ncols(),
        "rows of the matrix x columns",
    )?;
    let mut lu = m.clone();
    let perm = lu_in_place(&mut lu);
    // The ratio of the smallest to the largest pivot is a cheap stand-in for
    // the reciprocal condition number: it catches exact and near-exact
    // singularity (a pole at z = -1 for I + Phi, an algebraic loop) without
    // the cost of an SVD on every call.
    let n = lu.nrows();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0_f64);
    for i in 0..n {
        let p = lu[(i, i)].abs();
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let tol = (n.max(1) as f64) * f64::EPSILON;
    if !(hi > 0.0 && lo > tol * hi) {
        return Err(Error::singular(what, why));
    }
    let mut x = rhs.clone();
    for (k, &p) in perm.iter().enumerate() {
        if p != k {
            x.swap_rows(k, p);
        }
    }
    lu_solve_in_place(&lu, &mut x);
    if x.iter().all(|v| v.is_finite()) {
        Ok(x)
    } else {
        Err(Error::singular(what, why))
    }
}

/// Panel width of the blocked LU and triangular solves: wide enough that
/// the trailing updates run in the matrix-product kernel, narrow enough
/// that the unblocked panel work stays small.
const NB: usize = 32;

/// LU factorisation with partial pivoting, in place (`L` unit lower below
/// the diagonal, `U` on and above it), blocked so that most of the work is
/// matrix products. Returns the row interchanges: at step `k`, row `k` was
/// swapped with row `perm[k]`. A zero pivot column is left as it is; the
/// caller detects it from the diagonal of `U`.
fn lu_in_place(a: &mut DMatrix<f64>) -> Vec<usize> {
    let n = a.nrows();
    let mut perm = Vec::with_capacity(n);
    let mut k0 = 0;
    while k0 < n {
        let kb = NB.min(n - k0);
        // Unblocked factorisation of the panel a[k0.., k0..k0+kb], with the
        // row interchanges applied across the whole matrix.
        for k in k0..k0 + kb {
            let col = &a.as_slice()[k * n..(k + 1) * n];
            let p = (k..n).fold(k, |best, i| {
                if col[i].abs() > col[best].abs() {
                    i
                } else {
                    best
                }
            });
            perm.push(p);
            if p != k {
                a.swap_rows(k, p);
            }
            let pivot = a[(k, k)];
            if pivot == 0.0 {
                continue;
            }
            let data = a.as_mut_slice();
            for v in &mut data[k * n + k + 1..(k + 1) * n] {
                *v /= pivot;
            }
            for j in k + 1..k0 + kb {
                let ukj = data[j * n + k];
                col_axpy(data, n, k, j, k + 1..n, ukj);
            }
        }
        let rest = n - k0 - kb;
        if rest > 0 {
            // U12 = L11^-1 A12 (unit lower), then A22 -= L21 U12.
            let data = a.as_mut_slice();
            for j in k0 + kb..n {
                for k in k0..k0 + kb {
                    let v = data[j * n + k];
                    col_axpy(data, n, k, j, k + 1..k0 + kb, v);
                }
            }
            let l21 = a.view((k0 + kb, k0), (rest, kb)).into_owned();
            let u12 = a.view((k0, k0 + kb), (kb, rest)).into_owned();
            let mut a22 = a.view_mut((k0 + kb, k0 + kb), (rest, rest));
            a22.gemm(-1.0, &l21, &u12, 1.0);
        }
        k0 += kb;
    }
    perm
}

/// `column dst -= f * column src` over `rows`, for two distinct columns of
/// one column-major `n`-row matrix.
fn col_axpy(
    data: &mut [f64],
    n: usize,
    src: usize,
    dst: usize,
    rows: std::ops::Range<usize>,
    f: f64,
) {
    if f == 0.0 || rows.is_empty() {
        return;
    }
    let (s, d) = if src < dst {
        let (lo, hi) = data.split_at_mut(dst * n);
        (&lo[src * n..src * n + n], &mut hi[..n])
    } else {
        let (lo, hi) = data.split_at_mut(src * n);
        (&hi[..n], &mut lo[dst * n..dst * n + n])
    };
    for (x, y) in d[rows.clone()].iter_mut().zip(&s[rows]) {
        *x -= f * y;
    }
}

/// Solves `L U x = b` in place for a factorisation from [`lu_in_place`]
/// (rows of `b` already permuted), block by block so that the updates are
/// matrix products.
fn lu_solve_in_place(lu: &DMatrix<f64>, x: &mut DMatrix<f64>) {
    let n = lu.nrows();
    let r = x.ncols();
    let l = lu.as_slice();
    // Forward substitution with the unit lower factor.
    let mut k0 = 0;
    while k0 < n {
        let kb = NB.min(n - k0);
        for xc in x.as_mut_slice().chunks_exact_mut(n.max(1)) {
            for k in k0..k0 + kb {
                let v = xc[k];
                if v != 0.0 {
                    let lk = &l[k * n..(k + 1) * n];
                    for (xi, li) in xc[k + 1..k0 + kb].iter_mut().zip(&lk[k + 1..k0 + kb]) {
                        *xi -= li * v;
                    }
                }
            }
        }
        let rest = n - k0 - kb;
        if rest > 0 {
            let xk = x.view((k0, 0), (kb, r)).into_owned();
            let mut below = x.view_mut((k0 + kb, 0), (rest, r));
            below.gemm(-1.0, &lu.view((k0 + kb, k0), (rest, kb)), &xk, 1.0);
        }
        k0 += kb;
    }
    // Backward substitution with the upper factor, last block first.
    let mut k1 = n;
    while k1 > 0 {
        let kb = NB.min(k1);
        let k0 = k1 - kb;
        for xc in x.as_mut_slice().chunks_exact_mut(n) {
            for k in (k0..k1).rev() {
                let lk = &l[k * n..(k + 1) * n];
                let v = xc[k] / lk[k];
                xc[k] = v;
                if v != 0.0 {
                    for (xi, ui) in xc[k0..k].iter_mut().zip(&lk[k0..k]) {
                        *xi -= ui * v;
                    }
                }
            }
        }
        if k0 > 0 {
            let xk = x.view((k0, 0), (kb, r)).into_owned();
            let mut above = x.view_mut((0, 0), (k0, r));
            above.gemm(-1.0, &lu.view((0, k0), (k0, kb)), &xk, 1.0);
        }
        k1 = k0;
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

/// `out = phi x + psi u` for column-major `phi` (n x n) and `psi`
/// (n x m) with `n <= 8`, with the dimension fixed at compile time so the
/// loops unroll; returns `false` (doing nothing) for larger `n` or slices
/// of inconsistent lengths, leaving the caller to use a general product.
/// This is the inner loop of every plant step.
pub fn affine_step_small(phi: &[f64], psi: &[f64], x: &[f64], u: &[f64], out: &mut [f64]) -> bool {
    fn fixed<const N: usize>(phi: &[f64], psi: &[f64], x: &[f64], u: &[f64], out: &mut [f64]) {
        let mut acc = [0.0f64; N];
        for (col, &xj) in phi.chunks_exact(N).zip(x) {
            for i in 0..N {
                acc[i] += col[i] * xj;
            }
        }
        for (col, &uk) in psi.chunks_exact(N).zip(u) {
            for i in 0..N {
                acc[i] += col[i] * uk;
            }
        }
        out.copy_from_slice(&acc);
    }
    let n = x.len();
    if phi.len() != n * n || out.len() != n || psi.len() != n * u.len() {
        return false;
    }
    match n {
        1 => fixed::<1>(phi, psi, x, u, out),
        2 => fixed::<2>(phi, psi, x, u, out),
        3 => fixed::<3>(phi, psi, x, u, out),
        4 => fixed::<4>(phi, psi, x, u, out),
        5 => fixed::<5>(phi, psi, x, u, out),
        6 => fixed::<6>(phi, psi, x, u, out),
        7 => fixed::<7>(phi, psi, x, u, out),
        8 => fixed::<8>(phi, psi, x, u, out),
        _ => return false,
    }
    true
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

/// Largest value of `max(||A^k||^(1/k))` over the relevant powers for which
/// the [m/m] Padé approximant, without scaling, meets double-precision
/// backward error (Higham 2005, table 2.3; Al-Mohy and Higham 2009).
const THETA: [(usize, f64); 5] = [
    (3, 1.495_585_217_958_292e-2),
    (5, 2.539_398_330_063_23e-1),
    (7, 9.504_178_996_162_932e-1),
    (9, 2.097_847_961_257_068),
    (13, 5.371_920_351_148_152),
];

/// Unit roundoff of double precision, 2^-53.
const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// The correction `ell(A, m)` of Al-Mohy and Higham (2009): extra
/// squarings needed when `A` is so far from normal that the norms of its
/// powers understate the rounding error of the approximant. It uses
/// `|| |A|^(2m+1) ||_1`, which for an entrywise non-negative matrix is the
/// largest entry of `1^T |A|^(2m+1)` and so costs `2m + 1` vector-matrix
/// products, no matrix product.
fn ell(a: &DMatrix<f64>, norm_a: f64, m: usize) -> i32 {
    if norm_a == 0.0 {
        return 0;
    }
    let n = a.nrows();
    let abs = a.abs();
    let (mut row, mut next) = (vec![1.0; n], vec![0.0; n]);
    for _ in 0..2 * m + 1 {
        // next = row |A|, one contiguous column at a time.
        for (out, col) in next.iter_mut().zip(abs.as_slice().chunks_exact(n)) {
            *out = col.iter().zip(&row).map(|(x, r)| x * r).sum();
        }
        std::mem::swap(&mut row, &mut next);
    }
    let power_norm = row.iter().copied().fold(0.0, f64::max);
    // c_{2m+1} = (m!)^2 / ((2m)! (2m+1)!), the leading coefficient of the
    // backward-error series, built as a product to avoid overflow.
    let mut c = 1.0;
    for k in 1..=m {
        c *= k as f64 / (m + k) as f64;
    }
    for k in 1..=2 * m + 1 {
        c /= k as f64;
    }
    let alpha = c * power_norm / norm_a;
    if alpha <= 0.0 {
        return 0;
    }
    ((alpha / UNIT_ROUNDOFF).log2() / (2 * m) as f64)
        .ceil()
        .max(0.0) as i32
}

/// Matrix exponential by scaling and squaring with a Padé approximant of
/// degree 3, 5, 7, 9 or 13 (Al-Mohy and Higham, "A new scaling and
/// squaring algorithm for the matrix exponential", 2009). The degree and
/// the number of squarings come from the norms of the powers `A^2, A^4,
/// A^6` that the approximant needs anyway, rather than from `||A||`: for
/// the augmented c2d matrix `[[A h, B h], [0, 0]]`, whose input block is
/// nilpotent, that often saves a degree or several squarings.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_square("argument of expm", a)?;
    check_finite("argument of expm", a)?;
    let n = a.nrows();
    let norm_a = norm1(a);
    let a2 = a * a;
    let n2 = norm1(&a2);
    // Every ||A^k||^(1/k) with k >= 4 is at most ||A^2||^(1/2): a tiny
    // argument is done after one product.
    if n2.sqrt() <= THETA[0].1 && ell(a, norm_a, 3) == 0 {
        return pade_low(a, 3, &[&a2]);
    }
    let a4 = &a2 * &a2;
    let n4 = norm1(&a4);
    let d4 = n4.powf(0.25);
    // Upper bounds from submultiplicativity where a power is not formed.
    let d6_bound = (n2 * n4).powf(1.0 / 6.0);
    let eta1 = d4.max(d6_bound);
    for &(m, theta) in &THETA[..2] {
        if eta1 <= theta && ell(a, norm_a, m) == 0 {
            return pade_low(a, m, &[&a2, &a4]);
        }
    }
    let a6 = &a4 * &a2;
    let n6 = norm1(&a6);
    let d6 = n6.powf(1.0 / 6.0);
    let d8_bound = d4;
    let eta3 = d6.max(d8_bound);
    for &(m, theta) in &THETA[2..4] {
        if eta3 <= theta && ell(a, norm_a, m) == 0 {
            return pade_low(a, m, &[&a2, &a4, &a6]);
        }
    }
    let d10_bound = (n4 * n6).powf(0.1);
    let eta4 = d8_bound.max(d10_bound);
    let eta5 = eta3.min(eta4);
    let theta13 = THETA[4].1;
    let mut s = if eta5 > theta13 {
        (eta5 / theta13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    s += ell(&(a * 2f64.powi(-s)), norm_a * 2f64.powi(-s), 13);
    let mut r = if s == 0 {
        pade13(a, &a2, &a4, &a6)?
    } else {
        // Scaling A by 2^-s scales A^(2k) by 4^-(ks): no new products.
        let f = 2f64.powi(-s);
        pade13(
            &(a * f),
            &(&a2 * f.powi(2)),
            &(&a4 * f.powi(4)),
            &(&a6 * f.powi(6)),
        )?
    };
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

/// Padé approximant of degree 3, 5, 7 or 9 from the even powers already
/// formed (`A^2, A^4, ...`); any further even power is formed here.
fn pade_low(a: &DMatrix<f64>, m: usize, have: &[&DMatrix<f64>]) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let c = pade_coefficients(m);
    let needed = m.div_ceil(2) - 1;
    let mut extra: Vec<DMatrix<f64>> = Vec::new();
    while have.len() + extra.len() < needed {
        let last = extra.last().unwrap_or(have[have.len() - 1]);
        extra.push(last * have[0]);
    }
    let evens = have.iter().copied().chain(extra.iter()).take(needed);
    let mut uu = DMatrix::<f64>::identity(n, n) * c[1];
    let mut v = DMatrix::<f64>::identity(n, n) * c[0];
    for (j, p) in evens.enumerate() {
        uu += p * c[2 * j + 3];
        v += p * c[2 * j + 2];
    }
    let u = a * uu;
    pade_finish(u, v)
}

/// Padé approximant of degree 13 with the usual six-product evaluation
/// (three of which, the even powers, the caller has done).
fn pade13(
    a: &DMatrix<f64>,
    a2: &DMatrix<f64>,
    a4: &DMatrix<f64>,
    a6: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let c = pade_coefficients(13);
    let id = DMatrix::<f64>::identity(n, n);
    let inner_u = a6 * c[13] + a4 * c[11] + a2 * c[9];
    let u = a * (a6 * inner_u + a6 * c[7] + a4 * c[5] + a2 * c[3] + &id * c[1]);
    let inner_v = a6 * c[12] + a4 * c[10] + a2 * c[8];
    let v = a6 * inner_v + a6 * c[6] + a4 * c[4] + a2 * c[2] + id * c[0];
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
            k.view_mut((i * rb, j * cb), (rb, cb))
                .copy_from(&(b * a[(i, j)]));
        }
    }
    k
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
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
    fn blocked_lu_solve_matches_a_direct_check_across_block_sizes() {
        // Sizes below, at and across the panel width, with row interchanges.
        for n in [1, 5, 31, 32, 33, 70, 130] {
            let m = DMatrix::from_fn(n, n, |i, j| {
                ((i * 37 + j * 11) % 23) as f64 - 11.0 + if i == j { 0.5 } else { 0.0 }
            });
            let x = DMatrix::from_fn(n, 3, |i, j| (i + 2 * j) as f64 * 0.25 - 1.0);
            let b = &m * &x;
            let got = solve(&m, &b, "M", "").unwrap();
            assert!(
                (&got - &x).amax() < 1e-9 * x.amax(),
                "n = {n}: {}",
                (&got - &x).amax()
            );
        }
    }

    #[test]
    fn affine_step_small_matches_the_general_product() {
        for n in 1..=9 {
            let phi = DMatrix::from_fn(n, n, |i, j| (i as f64 + 1.0) * 0.1 - j as f64 * 0.03);
            let psi = DMatrix::from_fn(n, 2, |i, j| i as f64 - j as f64 * 0.5);
            let x = DMatrix::from_fn(n, 1, |i, _| 1.0 / (i as f64 + 1.0));
            let u = DMatrix::from_column_slice(2, 1, &[0.3, -0.2]);
            let mut out = vec![0.0; n];
            let done = affine_step_small(
                phi.as_slice(),
                psi.as_slice(),
                x.as_slice(),
                u.as_slice(),
                &mut out,
            );
            assert_eq!(done, n <= 8);
            if done {
                let want = &phi * &x + &psi * &u;
                for i in 0..n {
                    assert!((out[i] - want[i]).abs() < 1e-14);
                }
            }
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
