//! Dense complex kernels for the small matrices the margins evaluate
//! thousands of times: a linear solve and the eigenvalues of a matrix of
//! a few rows, on caller-owned row-major buffers so that nothing is
//! allocated per evaluation.
//!
//! The margins' searches spend nearly all their time here (a lifted loop
//! of four frames is a 4 x 4 matrix per frequency), and a general library
//! routine pays for allocation and for Schur vectors the margins do not
//! need. The eigenvalues come from the textbook algorithm: Householder
//! reduction to Hessenberg form, then QR steps with Wilkinson shifts and
//! deflation, the last 2 x 2 block solved in closed form.

// Matrix kernels index rows and columns together; iterators would hide
// the algebra.
#![allow(clippy::needless_range_loop)]

use crate::{Complex, Error, Result};

type C = Complex<f64>;

const ZERO: C = C::new(0.0, 0.0);

/// Solves `M X = R` in place for `M` (`n x n`, row-major, overwritten by
/// its LU factors) and `R` (`n x k`, row-major, overwritten by `X`), by
/// Gaussian elimination with partial pivoting. `None` when `M` is
/// singular.
pub(crate) fn solve(n: usize, m: &mut [C], k: usize, r: &mut [C]) -> Option<()> {
    let (m, r) = (&mut m[..n * n], &mut r[..n * k]);
    for col in 0..n {
        let pivot =
            (col..n).max_by(|&i, &j| abs1(m[i * n + col]).total_cmp(&abs1(m[j * n + col])))?;
        if m[pivot * n + col] == ZERO {
            return None;
        }
        if pivot != col {
            for j in 0..n {
                m.swap(pivot * n + j, col * n + j);
            }
            for j in 0..k {
                r.swap(pivot * k + j, col * k + j);
            }
        }
        // Rows below the pivot row, eliminated with it.
        let (top, below) = m.split_at_mut((col + 1) * n);
        let (rtop, rbelow) = r.split_at_mut((col + 1) * k);
        let prow = &top[col * n..];
        let rrow = &rtop[col * k..];
        let inv = C::new(1.0, 0.0) / prow[col];
        for (row, rhs) in below.chunks_exact_mut(n).zip(rbelow.chunks_exact_mut(k)) {
            let f = row[col] * inv;
            if f == ZERO {
                continue;
            }
            for (x, &p) in row[col + 1..].iter_mut().zip(&prow[col + 1..]) {
                *x -= f * p;
            }
            for (x, &p) in rhs.iter_mut().zip(rrow) {
                *x -= f * p;
            }
        }
    }
    for col in (0..n).rev() {
        let (upto, after) = r.split_at_mut((col + 1) * k);
        let row = &m[col * n..(col + 1) * n];
        let inv = C::new(1.0, 0.0) / row[col];
        let target = &mut upto[col * k..];
        for (i, solved) in after.chunks_exact(k).enumerate() {
            let c = row[col + 1 + i];
            for (x, &s) in target.iter_mut().zip(solved) {
                *x -= c * s;
            }
        }
        for x in target.iter_mut() {
            *x *= inv;
        }
    }
    Some(())
}

/// The eigenvalues of `a` (`n x n`, row-major, destroyed), appended to
/// `out` in no particular order. `hints` are approximations of them if
/// any (the loci at a nearby point: every search moves in small steps):
/// each split-off block starts with a QR step shifted by the hint nearest
/// its corner, which saves about one step of the iteration per eigenvalue
/// and changes nothing else (a shift only decides how fast it converges).
pub(crate) fn eigenvalues(n: usize, a: &mut [C], hints: &[C], out: &mut Vec<C>) -> Result<()> {
    out.clear();
    if a.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return Err(Error::invalid(
            "characteristic loci",
            "L has non-finite entries (a pole of the loop on the unit circle)",
        ));
    }
    // Fixed-size copies let the compiler unroll the loops of the sizes a
    // lifted loop has (a value per frame of a program period); a loop of
    // more than 16 values goes to the library.
    match n {
        0 => Ok(()),
        1 => {
            out.push(a[0]);
            Ok(())
        }
        2 => {
            let (x, y) = pair(a[0], a[1], a[2], a[3]);
            out.extend([x, y]);
            Ok(())
        }
        3 => fixed::<3>(3, a, hints, out),
        4 => fixed::<4>(4, a, hints, out),
        5..=8 => fixed::<8>(n, a, hints, out),
        9..=16 => fixed::<16>(n, a, hints, out),
        _ => {
            let m = nalgebra::DMatrix::from_fn(n, n, |i, j| a[i * n + j]);
            let e = m.eigenvalues().ok_or_else(not_converged)?;
            out.extend(e.iter().copied());
            Ok(())
        }
    }
}

fn not_converged() -> Error {
    Error::invalid(
        "characteristic loci",
        "the eigenvalue iteration did not converge",
    )
}

/// [`eigenvalues`] on an `N x N` array whose leading `n x n` block is the
/// matrix.
fn fixed<const N: usize>(n: usize, src: &[C], hints: &[C], out: &mut Vec<C>) -> Result<()> {
    let mut a = [[ZERO; N]; N];
    for (i, row) in a.iter_mut().enumerate().take(n) {
        row[..n].copy_from_slice(&src[i * n..i * n + n]);
    }
    hessenberg(n, &mut a);
    let mut hi = n;
    let mut iterations = 0;
    while hi > 0 {
        if hi == 1 {
            out.push(a[0][0]);
            break;
        }
        // The active block is rows and columns lo..hi, split off where a
        // subdiagonal entry is negligible beside its diagonal neighbours.
        let mut lo = hi - 1;
        while lo > 0 {
            let sub = abs1(a[lo][lo - 1]);
            let beside = abs1(a[lo][lo]) + abs1(a[lo - 1][lo - 1]);
            if sub <= f64::EPSILON * beside || sub < f64::MIN_POSITIVE {
                a[lo][lo - 1] = ZERO;
                break;
            }
            lo -= 1;
        }
        if lo == hi - 1 {
            out.push(a[hi - 1][hi - 1]);
            hi -= 1;
            iterations = 0;
            continue;
        }
        if lo == hi - 2 {
            let (x, y) = pair(a[lo][lo], a[lo][lo + 1], a[lo + 1][lo], a[lo + 1][lo + 1]);
            out.extend([x, y]);
            hi -= 2;
            iterations = 0;
            continue;
        }
        iterations += 1;
        if iterations > 100 {
            return Err(not_converged());
        }
        // Wilkinson's shift: the trailing 2 x 2 block's eigenvalue nearer
        // its last diagonal entry; every tenth step an exceptional one
        // breaks a cycle.
        let d = a[hi - 1][hi - 1];
        let hint = hints
            .iter()
            .min_by(|x, y| abs1(**x - d).total_cmp(&abs1(**y - d)));
        let mu = if let (1, Some(&h)) = (iterations, hint) {
            h
        } else if iterations % 10 == 0 {
            d + C::new(abs1(a[hi - 1][hi - 2]), 0.0)
        } else {
            let (x, y) = pair(a[hi - 2][hi - 2], a[hi - 2][hi - 1], a[hi - 1][hi - 2], d);
            if abs1(x - d) <= abs1(y - d) {
                x
            } else {
                y
            }
        };
        qr_step(&mut a, lo, hi, mu);
    }
    Ok(())
}

/// `|re| + |im|`: as good as the modulus for comparisons and tests of
/// smallness, and much cheaper.
fn abs1(z: C) -> f64 {
    z.re.abs() + z.im.abs()
}

/// The principal square root, from real square roots only (the library's
/// goes through the polar form, which costs more than the rest of a QR
/// step).
fn sqrt(z: C) -> C {
    let m = (z.re * z.re + z.im * z.im).sqrt();
    if m == 0.0 {
        return ZERO;
    }
    let t = (0.5 * (z.re.abs() + m)).sqrt();
    if z.re >= 0.0 {
        C::new(t, z.im / (2.0 * t))
    } else {
        C::new(z.im.abs() / (2.0 * t), t.copysign(z.im))
    }
}

/// The two eigenvalues of `[[a, b], [c, d]]`, the smaller one from the
/// determinant so that it keeps its relative accuracy.
fn pair(a: C, b: C, c: C, d: C) -> (C, C) {
    let mean = (a + d) * 0.5;
    let half = (a - d) * 0.5;
    let root = sqrt(half * half + b * c);
    let big = if abs1(mean + root) >= abs1(mean - root) {
        mean + root
    } else {
        mean - root
    };
    if big == ZERO {
        return (ZERO, ZERO);
    }
    (big, (a * d - b * c) / big)
}

/// Reduces the leading `n x n` block of `a` to upper Hessenberg form by
/// Householder reflections (a similarity, so the eigenvalues are kept).
fn hessenberg<const N: usize>(n: usize, a: &mut [[C; N]; N]) {
    let mut v = [ZERO; N];
    for k in 0..n.saturating_sub(2) {
        let norm = (k + 1..n).map(|i| a[i][k].norm_sqr()).sum::<f64>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let x0 = a[k + 1][k];
        let phase = if x0 == ZERO {
            C::new(1.0, 0.0)
        } else {
            x0 / x0.norm()
        };
        // v = x + e^{i arg x0} |x| e1, normalised: the reflection maps x to
        // a multiple of e1 without cancellation.
        for i in 0..n {
            v[i] = if i > k { a[i][k] } else { ZERO };
        }
        v[k + 1] += phase * norm;
        let vn = v[..n].iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        for z in v[..n].iter_mut() {
            *z /= vn;
        }
        // a <- (I - 2 v v^H) a (I - 2 v v^H)
        for j in 0..n {
            let mut s = ZERO;
            for i in k + 1..n {
                s += v[i].conj() * a[i][j];
            }
            let s = s * 2.0;
            for i in k + 1..n {
                a[i][j] -= v[i] * s;
            }
        }
        for row in a.iter_mut().take(n) {
            let mut s = ZERO;
            for j in k + 1..n {
                s += row[j] * v[j];
            }
            let s = s * 2.0;
            for j in k + 1..n {
                row[j] -= s * v[j].conj();
            }
        }
        for row in a.iter_mut().take(n).skip(k + 2) {
            row[k] = ZERO;
        }
    }
}

/// One explicitly shifted QR step on the Hessenberg block `lo..hi`:
/// `H - mu I = Q R`, `H <- R Q + mu I`, by Givens rotations. Only the
/// block is updated: its eigenvalues are all that is wanted.
fn qr_step<const N: usize>(a: &mut [[C; N]; N], lo: usize, hi: usize, mu: C) {
    let mut rot = [(0.0, ZERO); N];
    for i in lo..hi {
        a[i][i] -= mu;
    }
    for k in lo..hi - 1 {
        let (x, y) = (a[k][k], a[k + 1][k]);
        let (nx, ny) = (x.norm_sqr(), y.norm_sqr());
        let (c, s) = if ny == 0.0 {
            (1.0, ZERO)
        } else if nx == 0.0 {
            (0.0, C::new(1.0, 0.0))
        } else {
            let (ax, r) = (nx.sqrt(), (nx + ny).sqrt());
            (ax / r, x * y.conj() / (ax * r))
        };
        rot[k] = (c, s);
        for j in k..hi {
            let (p, q) = (a[k][j], a[k + 1][j]);
            a[k][j] = p * c + s * q;
            a[k + 1][j] = q * c - s.conj() * p;
        }
    }
    for k in lo..hi - 1 {
        let (c, s) = rot[k];
        for row in a.iter_mut().take((k + 2).min(hi)).skip(lo) {
            let (p, q) = (row[k], row[k + 1]);
            row[k] = p * c + q * s.conj();
            row[k + 1] = q * c - p * s;
        }
    }
    for i in lo..hi {
        a[i][i] += mu;
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use nalgebra::DMatrix;

    fn random(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// Each eigenvalue of one set is within `tol` of a distinct one of
    /// the other.
    fn same_set(mut a: Vec<C>, b: &[C], tol: f64) -> bool {
        b.iter().all(|z| {
            let Some((i, d)) = a
                .iter()
                .enumerate()
                .map(|(i, w)| (i, (w - z).norm()))
                .min_by(|x, y| x.1.total_cmp(&y.1))
            else {
                return false;
            };
            a.swap_remove(i);
            d <= tol
        }) && a.is_empty()
    }

    #[test]
    fn eigenvalues_match_the_library_on_random_and_rank_deficient_matrices() {
        let mut seed = 7;
        let mut out = Vec::new();
        for n in 1..=9 {
            for case in 0..40 {
                let mut m = DMatrix::<C>::from_fn(n, n, |_, _| {
                    C::new(random(&mut seed), random(&mut seed))
                });
                // Every fourth case has rank 1 (a held input's lifted loop),
                // every fourth a real matrix (conjugate pairs).
                if case % 4 == 1 {
                    let u = m.column(0).into_owned();
                    let v = m.row(n - 1).into_owned();
                    m = u * v;
                } else if case % 4 == 2 {
                    m = m.map(|z| C::new(z.re, 0.0));
                }
                let want: Vec<C> = m.clone().eigenvalues().unwrap().iter().copied().collect();
                let scale = m.iter().map(|z| z.norm()).fold(1.0, f64::max);
                // Without hints, with good ones (the eigenvalues moved a
                // little) and with useless ones: the same eigenvalues.
                let good: Vec<C> = want.iter().map(|z| z * 1.01 + 1e-3).collect();
                let useless = vec![C::new(1e3, -1e3); 2];
                for hints in [&[][..], &good, &useless] {
                    let mut buf: Vec<C> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
                    eigenvalues(n, &mut buf, hints, &mut out).unwrap();
                    assert!(
                        same_set(out.clone(), &want, 1e-10 * scale * n as f64),
                        "n {n} case {case} hints {hints:?}: {out:?} vs {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_solve_matches_the_library_and_refuses_a_singular_matrix() {
        let mut seed = 11;
        for n in 1..=6 {
            let m =
                DMatrix::<C>::from_fn(n, n, |_, _| C::new(random(&mut seed), random(&mut seed)));
            let r = DMatrix::<C>::from_fn(n, 3, |_, _| C::new(random(&mut seed), 0.0));
            let want = m.clone().lu().solve(&r).unwrap();
            let mut mb: Vec<C> = (0..n * n).map(|k| m[(k / n, k % n)]).collect();
            let mut rb: Vec<C> = (0..n * 3).map(|k| r[(k / 3, k % 3)]).collect();
            solve(n, &mut mb, 3, &mut rb).unwrap();
            for k in 0..n * 3 {
                assert!((rb[k] - want[(k / 3, k % 3)]).norm() < 1e-10);
            }
        }
        let mut singular = vec![
            C::new(1.0, 0.0),
            C::new(2.0, 0.0),
            C::new(2.0, 0.0),
            C::new(4.0, 0.0),
        ];
        let mut r = vec![ZERO; 2];
        assert!(solve(2, &mut singular, 1, &mut r).is_none());
    }

    #[test]
    fn non_finite_entries_are_refused() {
        let mut a = vec![C::new(f64::NAN, 0.0); 4];
        let e = eigenvalues(2, &mut a, &[], &mut Vec::new())
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "characteristic loci: L has non-finite entries (a pole of the loop on the unit circle)"
        );
    }
}
