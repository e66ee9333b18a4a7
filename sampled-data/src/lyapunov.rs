//! Continuous and discrete Lyapunov equations by the Bartels-Stewart
//! method on a real Schur form.
//!
//! - continuous: `A X + X A^T + Q = 0` (the steady covariance of
//!   `x' = A x + w` with `E[w w^T] = Q delta`);
//! - discrete: `A X A^T - X + Q = 0` (the steady covariance of
//!   `x(k+1) = A x(k) + w(k)` with `E[w w^T] = Q`).
//!
//! With `A = U T U^T`, `T` upper quasi-triangular (1x1 and 2x2 diagonal
//! blocks), the equation becomes one in `Y = U^T X U` that is solved block
//! column by block column from the right, and within a block column block
//! row by block row from the bottom; each step is a Sylvester equation of
//! at most 4 unknowns, solved on the stack.

use nalgebra::DMatrix;

use crate::error::{Error, Result};
use crate::linalg::{check_finite, check_shape, check_square, real_schur};

/// Which Lyapunov equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Continuous,
    Discrete,
}

/// Solves `A X + X A^T + Q = 0`. Unique when no two eigenvalues of `A` sum
/// to zero; otherwise [`Error::Singular`].
pub fn solve_continuous(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    solve(a, q, Kind::Continuous)
}

/// Solves `A X A^T - X + Q = 0`. Unique when no two eigenvalues of `A`
/// multiply to one; otherwise [`Error::Singular`].
pub fn solve_discrete(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    solve(a, q, Kind::Discrete)
}

/// Relative residual of a continuous solution,
/// `|A X + X A^T + Q| / (2 |A| |X| + |Q|)` in Frobenius norms.
pub fn continuous_residual(a: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let r = a * x + x * a.transpose() + q;
    r.norm() / (2.0 * a.norm() * x.norm() + q.norm()).max(f64::MIN_POSITIVE)
}

/// Relative residual of a discrete solution,
/// `|A X A^T - X + Q| / (|A|^2 |X| + |X| + |Q|)` in Frobenius norms.
pub fn discrete_residual(a: &DMatrix<f64>, q: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let r = a * x * a.transpose() - x + q;
    let na = a.norm();
    r.norm() / (na * na * x.norm() + x.norm() + q.norm()).max(f64::MIN_POSITIVE)
}

/// The diagonal blocks of a quasi-triangular matrix as `(start, size)`.
fn blocks(t: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            out.push((i, 2));
            i += 2;
        } else {
            out.push((i, 1));
            i += 1;
        }
    }
    out
}

/// Gaussian elimination with partial pivoting on a system of at most four
/// unknowns; `None` when a pivot falls below `tol`.
fn solve_small(mut k: [[f64; 4]; 4], mut r: [f64; 4], n: usize, tol: f64) -> Option<[f64; 4]> {
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| k[i][col].abs().total_cmp(&k[j][col].abs()))?;
        if k[piv][col].abs() <= tol {
            return None;
        }
        k.swap(col, piv);
        r.swap(col, piv);
        let pivot_row = k[col];
        for row in col + 1..n {
            let f = k[row][col] / pivot_row[col];
            for (x, p) in k[row][col..n].iter_mut().zip(&pivot_row[col..n]) {
                *x -= f * p;
            }
            r[row] -= f * r[col];
        }
    }
    for row in (0..n).rev() {
        let mut s = r[row];
        for c in row + 1..n {
            s -= k[row][c] * r[c];
        }
        r[row] = s / k[row][row];
    }
    Some(r)
}

fn solve(a: &DMatrix<f64>, q: &DMatrix<f64>, kind: Kind) -> Result<DMatrix<f64>> {
    check_square("A", a)?;
    let n = a.nrows();
    check_shape("Q", q, n, n, "states x states")?;
    check_finite("A", a)?;
    check_finite("Q", q)?;
    let (u, t) = real_schur(a, "A")?;
    // C = -U^T Q U; the equation in Y is T Y + Y T^T = C or T Y T^T - Y = C.
    let c = -(u.transpose() * q * &u);
    let blk = blocks(&t);
    let tol = 64.0
        * f64::EPSILON
        * t.amax().max(1.0)
        * if kind == Kind::Discrete {
            t.amax().max(1.0)
        } else {
            1.0
        };
    let mut y = DMatrix::<f64>::zeros(n, n);
    for &(cj, sj) in blk.iter().rev() {
        let after = cj + sj;
        // Right-hand side of block column j: C_j minus what the block
        // columns already solved (to its right) contribute.
        let mut rhs = c.columns(cj, sj).into_owned();
        if after < n {
            // W_j = sum_{k>j} Y_k T_jk^T.
            let w = y.columns(after, n - after) * t.view((cj, after), (sj, n - after)).transpose();
            match kind {
                Kind::Continuous => rhs -= w,
                Kind::Discrete => rhs -= &t * w,
            }
        }
        let tjj = t.view((cj, cj), (sj, sj));
        for &(ci, si) in blk[..].iter().rev() {
            let below = ci + si;
            // sum_{l>i} T_il Y_lj, from the rows of this block column solved.
            let mut acc = [[0.0f64; 2]; 2];
            for r in 0..si {
                for cc in 0..sj {
                    let mut s = 0.0;
                    for l in below..n {
                        s += t[(ci + r, l)] * y[(l, cj + cc)];
                    }
                    acc[r][cc] = s;
                }
            }
            let mut b = [0.0f64; 4];
            for r in 0..si {
                for cc in 0..sj {
                    let mut v = rhs[(ci + r, cc)];
                    match kind {
                        Kind::Continuous => v -= acc[r][cc],
                        Kind::Discrete => {
                            // (sum_{l>i} T_il Y_lj) T_jj^T
                            for e in 0..sj {
                                v -= acc[r][e] * tjj[(cc, e)];
                            }
                        }
                    }
                    b[r + si * cc] = v;
                }
            }
            let mut k = [[0.0f64; 4]; 4];
            for c1 in 0..sj {
                for r1 in 0..si {
                    for c2 in 0..sj {
                        for r2 in 0..si {
                            let tii = t[(ci + r1, ci + r2)];
                            let tj = tjj[(c1, c2)];
                            let entry = match kind {
                                Kind::Continuous => {
                                    (if c1 == c2 { tii } else { 0.0 })
                                        + (if r1 == r2 { tj } else { 0.0 })
                                }
                                Kind::Discrete => {
                                    tj * tii - if c1 == c2 && r1 == r2 { 1.0 } else { 0.0 }
                                }
                            };
                            k[r1 + si * c1][r2 + si * c2] = entry;
                        }
                    }
                }
            }
            let sol = solve_small(k, b, si * sj, tol).ok_or_else(|| {
                Error::singular(
                    "the Lyapunov operator",
                    match kind {
                        Kind::Continuous => "A has two eigenvalues that sum to zero (a mode on or mirrored across the imaginary axis), so A X + X A^T + Q = 0 has no unique solution",
                        Kind::Discrete => "A has two eigenvalues whose product is one (a mode on or mirrored across the unit circle), so A X A^T - X + Q = 0 has no unique solution",
                    },
                )
            })?;
            for r in 0..si {
                for cc in 0..sj {
                    y[(ci + r, cj + cc)] = sol[r + si * cc];
                }
            }
        }
    }
    Ok(&u * y * u.transpose())
}
