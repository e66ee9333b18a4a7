//! The w- and w'-planes: direct state-space maps of a discrete quadruple,
//! both directions, transfer-matrix evaluation, and closing a loop there.
//!
//! `w = (z - 1) / (z + 1)` maps the unit disc onto the left half plane, and
//! `w' = (2 / h) w` tends to `s` as `h -> 0`, so continuous design rules
//! (root loci, Bode, pole placement) can be applied to a sampled plant. The
//! maps keep the state coordinates of the discrete model.

use nalgebra::{Complex, DMatrix};

use crate::error::{Error, Result};
use crate::linalg::{check_finite, check_period, check_shape, inverse};
use crate::statespace::Discrete;

/// Which bilinear plane a [`PlaneModel`] lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    /// `w = (z - 1) / (z + 1)`, dimensionless.
    W,
    /// `w' = (2 / h) (z - 1) / (z + 1)`, in rad/s like `s`.
    WPrime,
}

/// `d/dw x = A x + B u`, `y = C x + D u` in the w or w' plane, for a
/// discrete model of period `h`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneModel {
    /// Which plane.
    pub plane: Plane,
    /// Period of the discrete model it came from, in seconds.
    pub h: f64,
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix.
    pub b: DMatrix<f64>,
    /// Output matrix.
    pub c: DMatrix<f64>,
    /// Feedthrough matrix.
    pub d: DMatrix<f64>,
}

const WHY_PHI: &str = "Phi has an eigenvalue at z = -1, which the bilinear map sends to infinity";

/// The w-plane model of a discrete quadruple:
/// `A_w = -(I + Phi)^-1 (I - Phi)`, `B_w = 2 (I + Phi)^-2 Psi`,
/// `C_w = C_D`, `D_w = D_D - C_D (I + Phi)^-1 Psi`.
pub fn to_w(sys: &Discrete) -> Result<PlaneModel> {
    let n = sys.states();
    let id = DMatrix::<f64>::identity(n, n);
    let inv = inverse(&(&id + sys.phi()), "I + Phi", WHY_PHI)?;
    let inv_psi = &inv * sys.psi();
    Ok(PlaneModel {
        plane: Plane::W,
        h: sys.period(),
        a: -&inv * (&id - sys.phi()),
        b: &inv * &inv_psi * 2.0,
        c: sys.c().clone(),
        d: sys.d() - sys.c() * &inv_psi,
    })
}

/// The w'-plane model: the w-plane one with `A_w' = (2/h) A_w` and
/// `B_w' = (2/h) B_w = (4/h) (I + Phi)^-2 Psi`; `C` and `D` unchanged.
pub fn to_w_prime(sys: &Discrete) -> Result<PlaneModel> {
    let w = to_w(sys)?;
    Ok(w.rescaled(Plane::WPrime))
}

impl PlaneModel {
    /// The same model in the other plane (`W <-> WPrime`), or a copy.
    pub fn rescaled(&self, plane: Plane) -> PlaneModel {
        let factor = match (self.plane, plane) {
            (Plane::W, Plane::WPrime) => 2.0 / self.h,
            (Plane::WPrime, Plane::W) => self.h / 2.0,
            _ => 1.0,
        };
        PlaneModel {
            plane,
            h: self.h,
            a: &self.a * factor,
            b: &self.b * factor,
            c: self.c.clone(),
            d: self.d.clone(),
        }
    }

    /// Validates a model given by hand (shapes, finite entries, period).
    pub fn new(
        plane: Plane,
        h: f64,
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Result<Self> {
        check_period("sampling period h", h)?;
        // A Continuous quadruple has exactly the same validity rules.
        let q = crate::statespace::Continuous::new(a, b, c, d)?;
        Ok(PlaneModel {
            plane,
            h,
            a: q.a().clone(),
            b: q.b().clone(),
            c: q.c().clone(),
            d: q.d().clone(),
        })
    }

    /// Back to the discrete quadruple: `Phi = (I + A_w)(I - A_w)^-1`,
    /// `Psi = 2 (I - A_w)^-2 B_w`, `C_D = C_w`,
    /// `D_D = D_w + C_w (I - A_w)^-1 B_w` (w' models are rescaled first).
    pub fn to_discrete(&self) -> Result<Discrete> {
        let w = self.rescaled(Plane::W);
        let n = w.a.nrows();
        let id = DMatrix::<f64>::identity(n, n);
        let inv = inverse(
            &(&id - &w.a),
            "I - A_w",
            "A_w has an eigenvalue at w = 1, the image of z = infinity",
        )?;
        let inv_b = &inv * &w.b;
        Discrete::new(
            (&id + &w.a) * &inv,
            &inv * &inv_b * 2.0,
            w.c.clone(),
            &w.d + &w.c * inv_b,
            self.h,
        )
    }

    /// `G(w) = C (w I - A)^-1 B + D` at a complex point of this plane.
    pub fn transfer_at(&self, w: Complex<f64>) -> Result<DMatrix<Complex<f64>>> {
        transfer_at(&self.a, &self.b, &self.c, &self.d, w, "w I - A_w")
    }

    /// Closes `u = v - K y` around the model, exactly: with the feedthrough
    /// `D`, `u = (I + K D)^-1 (v - K C x)`, so
    /// `A_cl = A - B (I + K D)^-1 K C`, `B_cl = B (I + K D)^-1`,
    /// `C_cl = C - D (I + K D)^-1 K C`, `D_cl = D (I + K D)^-1`.
    /// The study's approximation `A - B K C` (it wrote `A_w - B_w H` with
    /// `C = I`) is returned beside it: in the w-plane `D_w` is never zero for
    /// a sampled plant, so only the exact form has the poles of the sampled
    /// closed loop.
    pub fn close_loop(&self, k: &DMatrix<f64>) -> Result<ClosedLoop> {
        let (p, m) = self.d.shape();
        check_shape("feedback gain K", k, m, p, "inputs x outputs")?;
        check_finite("feedback gain K", k)?;
        let im = DMatrix::<f64>::identity(m, m);
        let s = inverse(
            &(&im + k * &self.d),
            "I + K D",
            "the feedthrough closes an algebraic loop with no solution",
        )?;
        let kc = k * &self.c;
        let exact = PlaneModel {
            plane: self.plane,
            h: self.h,
            a: &self.a - &self.b * &s * &kc,
            b: &self.b * &s,
            c: &self.c - &self.d * &s * &kc,
            d: &self.d * &s,
        };
        Ok(ClosedLoop {
            approx_a: &self.a - &self.b * kc,
            exact,
        })
    }
}

/// A loop closed in the w or w' plane, both ways.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    /// The exact closed loop (with the feedthrough term).
    pub exact: PlaneModel,
    /// The study's approximation of the closed-loop state matrix, `A - B K C`,
    /// which ignores `D`.
    pub approx_a: DMatrix<f64>,
}

/// `C (s I - A)^-1 B + D` at a complex point `s`; `what` names `s I - A`
/// in the error raised when `s` is a pole.
pub fn transfer_at(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s: Complex<f64>,
    what: &str,
) -> Result<DMatrix<Complex<f64>>> {
    if !(s.re.is_finite() && s.im.is_finite()) {
        return Err(Error::invalid(
            "evaluation point",
            format!("{s} is not finite"),
        ));
    }
    let n = a.nrows();
    let to_c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
    let mut si_a = -to_c(a);
    for i in 0..n {
        si_a[(i, i)] += s;
    }
    let lu = si_a.lu();
    let x = lu
        .solve(&to_c(b))
        .filter(|x| x.iter().all(|v| v.re.is_finite() && v.im.is_finite()))
        .ok_or_else(|| Error::singular(what, format!("{s} is a pole")))?;
    Ok(to_c(c) * x + to_c(d))
}

impl Discrete {
    /// `G(z) = C_D (z I - Phi)^-1 Psi + D_D` at a complex point.
    pub fn transfer_at(&self, z: Complex<f64>) -> Result<DMatrix<Complex<f64>>> {
        transfer_at(self.phi(), self.psi(), self.c(), self.d(), z, "z I - Phi")
    }
}

/// Maps a frequency in rad/s to the w-plane frequency `tan(omega h / 2)`.
pub fn w_frequency(omega: f64, h: f64) -> Result<f64> {
    check_period("sampling period h", h)?;
    Ok((omega * h / 2.0).tan())
}

/// Maps a w-plane frequency back to rad/s: `(2/h) arctan(omega_w)`.
pub fn from_w_frequency(omega_w: f64, h: f64) -> Result<f64> {
    check_period("sampling period h", h)?;
    Ok(2.0 / h * omega_w.atan())
}

/// Maps a z-plane point to the w-plane, `(z - 1) / (z + 1)`.
pub fn z_to_w(z: Complex<f64>) -> Complex<f64> {
    (z - 1.0) / (z + 1.0)
}

/// Maps a w-plane point to the z-plane, `(1 + w) / (1 - w)`.
pub fn w_to_z(w: Complex<f64>) -> Complex<f64> {
    (1.0 + w) / (1.0 - w)
}
