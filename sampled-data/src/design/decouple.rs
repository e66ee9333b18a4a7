//! Falb-Wolovich input-output decoupling, in continuous time (the w and
//! w' models: derivatives) and in discrete time (the sampled plant:
//! shifts), and the zero dynamics a decoupling law cancels.
//!
//! The algebra is the same in both: output `i` of relative degree `d_i`
//! (the first `k` with `c_i A^(k-1) B != 0`) gets `d_i` closed-loop poles
//! and the law `F = B*^-1 C*` with `B*` the rows `c_i A^(d_i - 1) B` and
//! `C*` the rows `c_i p_i(A)`, `p_i` the monic polynomial of the chosen
//! poles; only the unit steady-state gain differs (at `s = 0`, `p_i(0)`;
//! at `z = 1`, `p_i(1)`). The other `n - sum d_i` closed-loop poles are
//! the system's transmission zeros: the law makes them unobservable from
//! the outputs by cancelling them, which is harmless only when they lie in
//! the stable region. [`cancelled_zeros`] returns them.

use super::poly_from_roots;
use crate::c2d::eigenvalues;
use crate::linalg::check_shape;
use crate::{Complex, DMatrix, Error, Result};

/// Where a decoupled system lives: it sets the steady state the commands
/// are scaled to and the stable region of its zeros.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// `x' = A x + B u` (s, w or w' models): steady state at 0, stable in
    /// the open left half plane.
    Continuous,
    /// `x(k+1) = A x(k) + B u(k)`: steady state at `z = 1`, stable inside
    /// the unit circle.
    Discrete,
}

impl Plane {
    /// Whether a pole (or zero) at `p` is in the stable region.
    pub fn is_stable(self, p: Complex<f64>) -> bool {
        match self {
            Plane::Continuous => p.re < 0.0,
            Plane::Discrete => p.norm() < 1.0,
        }
    }
}

/// A decoupling law `u = v_g - F x`, `v_g = G v`, and what it gives.
#[derive(Debug, Clone, PartialEq)]
pub struct Decoupling {
    /// Relative degree of each output.
    pub degrees: Vec<usize>,
    /// State feedback `F` (inputs x states), in the `u = v - F x` sense.
    pub f: DMatrix<f64>,
    /// Command mixing `G` (inputs x outputs).
    pub g: DMatrix<f64>,
}

/// Falb-Wolovich input-output decoupling of a square system
/// (`x' = A x + B u`, `y = C x + D u`): output `i` of relative degree `d_i`
/// (0 when row `i` of `D` is non-zero) follows
/// `y_i^(d_i) + a_1 y_i^(d_i - 1) + ... + a_d y_i = a_d v_i` with the
/// closed-loop poles `poles[i]` (d_i of them; unit steady-state gain), so
/// the closed loop is diagonal. Fails, naming the cause, when the
/// decoupling matrix is singular.
pub fn decouple(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    poles: &[Vec<f64>],
) -> Result<Decoupling> {
    decouple_in(Plane::Continuous, a, b, c, d, poles)
}

/// [`decouple`] in either plane: for [`Plane::Discrete`], `(A, B, C, D)` is
/// the sampled plant `(Phi, Psi, C, D)`, the poles are z-plane poles and
/// output `i` follows `y_i(k + d_i) + a_1 y_i(k + d_i - 1) + ... + a_d
/// y_i(k) = p_i(1) v_i(k)`.
pub fn decouple_in(
    plane: Plane,
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    poles: &[Vec<f64>],
) -> Result<Decoupling> {
    let n = a.nrows();
    let m = b.ncols();
    check_shape("A", a, n, n, "states x states")?;
    check_shape("B", b, n, m, "states x inputs")?;
    check_shape(
        "C",
        c,
        m,
        n,
        "outputs x states (square: as many outputs as inputs)",
    )?;
    check_shape("D", d, m, m, "outputs x inputs")?;
    let scale = a.norm().max(b.norm()).max(c.norm()).max(1.0);
    let mut degrees = Vec::with_capacity(m);
    let mut bstar = DMatrix::zeros(m, m);
    let mut cstar = DMatrix::zeros(m, n);
    for i in 0..m {
        let di = d.row(i);
        if di.iter().any(|v| v.abs() > 1e-14 * scale) {
            degrees.push(0);
            bstar.set_row(i, &di);
            let p = poles.get(i).map_or(0, Vec::len);
            if p != 0 {
                return Err(Error::invalid(
                    "poles",
                    format!("output {i} has relative degree 0 (direct feedthrough): give it no pole, got {p}"),
                ));
            }
            cstar.set_row(i, &c.row(i));
            continue;
        }
        let mut row = c.row(i).into_owned();
        let mut k = 1;
        let found = loop {
            let cb = &row * b;
            if cb
                .iter()
                .any(|v| v.abs() > 1e-12 * scale.powi(k as i32 + 1))
            {
                break Some(cb);
            }
            if k >= n {
                break None;
            }
            row = &row * a;
            k += 1;
        };
        let Some(cb) = found else {
            return Err(Error::invalid(
                format!("output {i}"),
                "is not affected by any input (infinite relative degree)",
            ));
        };
        let want = poles.get(i).map_or(0, Vec::len);
        if want != k {
            return Err(Error::invalid(
                "poles",
                format!("output {i} has relative degree {k}: give it {k} pole(s), got {want}"),
            ));
        }
        degrees.push(k);
        bstar.set_row(i, &cb);
        // c_i A^k + a_1 c_i A^(k-1) + ... + a_k c_i, from the monic
        // polynomial with the chosen poles.
        let coeffs = poly_from_roots(
            &poles[i]
                .iter()
                .map(|p| Complex::new(*p, 0.0))
                .collect::<Vec<_>>(),
        );
        let mut acc = DMatrix::zeros(1, n);
        let mut power = c.row(i).into_owned();
        for j in (0..=k).rev() {
            acc += &power * coeffs[j];
            power = &power * a;
        }
        cstar.set_row(i, &acc.row(0));
    }
    let f = crate::linalg::solve(
        &bstar,
        &cstar,
        "the decoupling matrix B*",
        "the outputs cannot be steered independently: B* is singular",
    )?;
    let mut lam = DMatrix::zeros(m, m);
    for i in 0..m {
        lam[(i, i)] = if degrees[i] == 0 {
            1.0
        } else {
            let p = poly_from_roots(
                &poles[i]
                    .iter()
                    .map(|p| Complex::new(*p, 0.0))
                    .collect::<Vec<_>>(),
            );
            match plane {
                // p_i(0), the constant coefficient.
                Plane::Continuous => p[degrees[i]],
                // p_i(1), the sum of the coefficients.
                Plane::Discrete => p.iter().sum(),
            }
        };
    }
    let g = crate::linalg::solve(&bstar, &lam, "the decoupling matrix B*", "B* is singular")?;
    Ok(Decoupling { degrees, f, g })
}

/// The closed-loop poles of `A - B F` that are not the chosen `poles`: the
/// transmission zeros the decoupling law cancels (its zero dynamics), in
/// the plane of `(A, B)`. Each chosen pole takes the nearest closed-loop
/// pole not yet taken.
pub fn cancelled_zeros(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    law: &Decoupling,
    poles: &[Vec<f64>],
) -> Result<Vec<Complex<f64>>> {
    let closed = a - b * &law.f;
    let mut rest = eigenvalues(&closed, "the decoupled loop A - B F")?;
    for p in poles.iter().flatten() {
        let target = Complex::new(*p, 0.0);
        let nearest = rest
            .iter()
            .enumerate()
            .min_by(|x, y| (x.1 - target).norm().total_cmp(&(y.1 - target).norm()))
            .map(|(k, _)| k);
        if let Some(k) = nearest {
            rest.remove(k);
        }
    }
    Ok(rest)
}
