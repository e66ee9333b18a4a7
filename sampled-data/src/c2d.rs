//! CACT -> CADT: exact discretisation with a zero-order hold, and the
//! checks that tell whether a discretisation can be trusted.
//!
//! `Phi = exp(A h)` and `Psi = (integral_0^h exp(A s) ds) B` come from ONE
//! exponential of the augmented matrix `[[A h, B h], [0, 0]]`, whose result
//! is `[[Phi, Psi], [0, I]]`. That path never inverts `A`, so plants with
//! free integrators (pitch attitude) discretise like any other; the formula
//! `Psi = A^-1 (Phi - I) B` is deliberately absent.

use nalgebra::{Complex, DMatrix};

use crate::error::{Error, Result};
use crate::linalg::{check_finite, check_period, check_shape, check_square, expm, real_schur};
use crate::statespace::{Continuous, Discrete};

/// `(Phi, Psi)` for the pair `(A, B)` and a held input over `h` seconds.
pub fn phi_psi(a: &DMatrix<f64>, b: &DMatrix<f64>, h: f64) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    check_square("A", a)?;
    let n = a.nrows();
    check_shape("B", b, n, b.ncols(), "states x inputs")?;
    check_finite("A", a)?;
    check_finite("B", b)?;
    check_period("sampling period h", h)?;
    let m = b.ncols();
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = expm(&aug)?;
    Ok((
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    ))
}

/// Zero-order-hold discretisation with synchronous output:
/// `C_D = C`, `D_D = D`.
pub fn zoh(sys: &Continuous, h: f64) -> Result<Discrete> {
    let (phi, psi) = phi_psi(sys.a(), sys.b(), h)?;
    Discrete::new(phi, psi, sys.c().clone(), sys.d().clone(), h)
}

/// Zero-order-hold discretisation with non-synchronous output: the output
/// is read `delta` seconds after the input update, `0 <= delta < h`, so
/// `C_D = C Phi(delta)` and `D_D = C Psi(delta) + D`. `delta = 0` gives
/// [`zoh`].
pub fn zoh_with_output_delay(sys: &Continuous, h: f64, delta: f64) -> Result<Discrete> {
    check_period("sampling period h", h)?;
    if !(delta.is_finite() && (0.0..h).contains(&delta)) {
        return Err(Error::invalid(
            "output delay Delta",
            format!("must satisfy 0 <= Delta < h = {h}, got {delta}"),
        ));
    }
    let (phi, psi) = phi_psi(sys.a(), sys.b(), h)?;
    if delta == 0.0 {
        return Discrete::new(phi, psi, sys.c().clone(), sys.d().clone(), h);
    }
    let (phi_d, psi_d) = phi_psi(sys.a(), sys.b(), delta)?;
    let c = sys.c() * phi_d;
    let d = sys.c() * psi_d + sys.d();
    Discrete::new(phi, psi, c, d, h)
}

/// Residual of the steady-state identity `A Psi = (Phi - I) B`, relative to
/// `|A| |Psi| + (|Phi| + 1) |B|` (max-norms). It holds for any `A`, singular
/// or not; the source study prints it with the wrong sign. A correct
/// discretisation leaves a residual of a few machine epsilons.
pub fn steady_state_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    phi: &DMatrix<f64>,
    psi: &DMatrix<f64>,
) -> Result<f64> {
    check_square("A", a)?;
    let n = a.nrows();
    check_shape("B", b, n, b.ncols(), "states x inputs")?;
    check_shape("Phi", phi, n, n, "states x states")?;
    check_shape("Psi", psi, n, b.ncols(), "states x inputs")?;
    let id = DMatrix::<f64>::identity(n, n);
    let lhs = a * psi;
    let rhs = (phi - &id) * b;
    let scale = a.amax() * psi.amax() + (phi.amax() + 1.0) * b.amax();
    let r = (lhs - rhs).amax();
    Ok(if scale > 0.0 { r / scale } else { r })
}

/// Eigenvalues of a square matrix, from its real Schur form. Complex pairs
/// come out adjacent; use [`sort_poles`] for a canonical order.
pub fn eigenvalues(m: &DMatrix<f64>, what: &str) -> Result<Vec<Complex<f64>>> {
    check_square(what, m)?;
    check_finite(what, m)?;
    let (_, t) = real_schur(m, what)?;
    let n = t.nrows();
    let mut out = Vec::with_capacity(n);
    let mut i = 0;
    while i < n {
        if i + 1 < n && t[(i + 1, i)] != 0.0 {
            // A 2x2 block [[a, b], [c, d]]: eigenvalues from its trace and
            // determinant, written to avoid cancellation in the real part.
            let (a, b, c, d) = (t[(i, i)], t[(i, i + 1)], t[(i + 1, i)], t[(i + 1, i + 1)]);
            let half_tr = 0.5 * (a + d);
            let disc = 0.25 * (a - d) * (a - d) + b * c;
            if disc < 0.0 {
                let im = (-disc).sqrt();
                out.push(Complex::new(half_tr, im));
                out.push(Complex::new(half_tr, -im));
            } else {
                let r = disc.sqrt();
                out.push(Complex::new(half_tr + r, 0.0));
                out.push(Complex::new(half_tr - r, 0.0));
            }
            i += 2;
        } else {
            out.push(Complex::new(t[(i, i)], 0.0));
            i += 1;
        }
    }
    Ok(out)
}

/// Sorts poles by real part, then imaginary part (descending, so a pair
/// reads `a + jb, a - jb`), for reproducible tables and comparisons.
pub fn sort_poles(poles: &mut [Complex<f64>]) {
    poles.sort_by(|x, y| {
        x.re.partial_cmp(&y.re)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(y.im.partial_cmp(&x.im).unwrap_or(std::cmp::Ordering::Equal))
    });
}

/// The discrete images `z = exp(s h)` of continuous poles.
pub fn discrete_poles(s: &[Complex<f64>], h: f64) -> Result<Vec<Complex<f64>>> {
    check_period("sampling period h", h)?;
    Ok(s.iter().map(|s| (s * h).exp()).collect())
}

/// The continuous poles `s = ln(z) / h` (principal branch) of discrete
/// poles. The inverse is unique only while every mode is sampled above its
/// Nyquist rate; a pole on the non-positive real axis has no unique
/// preimage (`z = 0` has none at all) and is reported as
/// [`Error::NyquistAmbiguity`].
pub fn continuous_poles(z: &[Complex<f64>], h: f64) -> Result<Vec<Complex<f64>>> {
    check_period("sampling period h", h)?;
    z.iter()
        .map(|&z| {
            if !(z.re.is_finite() && z.im.is_finite()) {
                return Err(Error::invalid("discrete pole", format!("{z} is not finite")));
            }
            let r = z.norm();
            if r == 0.0 {
                return Err(Error::NyquistAmbiguity {
                    what: "discrete pole z = 0".to_string(),
                    reason: "no continuous pole maps to it (exp(s h) is never 0)".to_string(),
                });
            }
            if z.re < 0.0 && z.im.abs() <= 8.0 * f64::EPSILON * r {
                return Err(Error::NyquistAmbiguity {
                    what: format!("discrete pole z = {z}"),
                    reason: format!(
                        "it lies on the negative real axis, the image of a mode at exactly the Nyquist frequency pi/h = {:.6} rad/s; ln(z)/h is ambiguous (+-j pi/h)",
                        std::f64::consts::PI / h
                    ),
                });
            }
            Ok(z.ln() / h)
        })
        .collect()
}

/// Checks that sampling at period `h` keeps every mode of `A` below the
/// Nyquist frequency (`|Im(s)| h < pi`), so that `eig(Phi) = exp(eig(A) h)`
/// can be inverted without ambiguity. The error names the first pole that
/// folds.
pub fn check_nyquist(a: &DMatrix<f64>, h: f64) -> Result<()> {
    check_period("sampling period h", h)?;
    let poles = eigenvalues(a, "A")?;
    for s in poles {
        if s.im.abs() * h >= std::f64::consts::PI {
            return Err(Error::NyquistAmbiguity {
                what: format!("pole s = {:.6}{:+.6}j", s.re, s.im),
                reason: format!(
                    "|Im(s)| h = {:.6} >= pi at h = {h} s: the sampling rate is below the mode's Nyquist rate, so ln(z)/h returns a different (aliased) pole",
                    s.im.abs() * h
                ),
            });
        }
    }
    Ok(())
}
