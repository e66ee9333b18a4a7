//! Frequency responses and stability margins of sampled state-feedback
//! loops, one loop broken at a time.
//!
//! A discrete system answers at `z = e^{j w h}` for `0 <= w <= pi/h`; a w'
//! model at `w' = j nu` with `nu = (2/h) tan(w h / 2)` (the warping of
//! [`crate::wplane`]), so the two responses agree at warped frequencies.
//!
//! Breaking the study's law `u = v - H x` at plant input `j`, the other
//! inputs keep their feedback: the loop seen at the break is
//! `L(z) = h_j (z I - A_o)^-1 psi_j`, where `A_o = Phi - sum_{i != j}
//! psi_i h_i`, `psi_j` the input's column of `Psi` and `h_j` its row of
//! `H`; a gain `k` at the break closes `A_o - k psi_j h_j` (`k = 1` the
//! nominal loop). The margins:
//!
//! - gain margins, exactly: the gains `k` at which a closed-loop pole
//!   reaches the unit circle, `1 + k L(e^{j theta}) = 0` with `L` real
//!   there; the phase crossings are found on `0 <= theta <= pi` and the
//!   two ends (`z = 1` and `z = -1`, where a real loop's `L` is always
//!   real) are candidates too, which is where a sampled loop often loses
//!   stability first. Upper: the smallest such `k > 1`; lower: the
//!   largest `k < 1` (none when the loop stays stable down to `k = 0`);
//! - the phase margin `180 deg + arg L` at each gain crossover
//!   `|L| = 1`, the smallest in magnitude;
//! - the symmetric disk margin `alpha = 2 / max |(1 - L) / (1 + L)|`,
//!   which guarantees the gains `[(2 - alpha)/(2 + alpha), (2 + alpha)/(2 -
//!   alpha)]` and phases `+-2 atan(alpha / 2)` at once;
//! - the delay margin: the smallest extra transport delay of the input,
//!   before its hold, that makes the loop unstable, from the exact
//!   discretisation of the fractional delay (the held value splits the
//!   period in two; the state carries the inputs still in flight), found
//!   by a scan (a sixteenth of a period at a time, up to 20 periods) and
//!   bisection on the spectral radius.

use std::f64::consts::PI;

use crate::c2d::{eigenvalues, phi_psi};
use crate::linalg::{check_finite, check_period, check_shape};
use crate::statespace::Discrete;
use crate::wplane::PlaneModel;
use crate::{Complex, Continuous, DMatrix, DVector, Error, Result};

type C = Complex<f64>;

/// `C (s I - A)^-1 B + D` at one point.
fn transfer(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    s: C,
) -> Result<DMatrix<C>> {
    let n = a.nrows();
    let m = DMatrix::<C>::from_fn(n, n, |i, j| {
        let v = C::new(-a[(i, j)], 0.0);
        if i == j {
            v + s
        } else {
            v
        }
    });
    let bc = b.map(|v| C::new(v, 0.0));
    let x = m
        .lu()
        .solve(&bc)
        .ok_or_else(|| Error::invalid("frequency response", format!("a pole lies at {s}")))?;
    Ok(c.map(|v| C::new(v, 0.0)) * x + d.map(|v| C::new(v, 0.0)))
}

fn check_frequencies(omegas: &[f64], nyquist: Option<f64>) -> Result<()> {
    if omegas.is_empty() {
        return Err(Error::invalid("frequencies", "the grid has no points"));
    }
    for &w in omegas {
        let bad = !w.is_finite() || w < 0.0 || nyquist.is_some_and(|n| w > n * (1.0 + 1e-12));
        if bad {
            return Err(Error::invalid(
                "frequencies",
                match nyquist {
                    Some(n) => format!("{w} rad/s is outside [0, pi/h] = [0, {n}]"),
                    None => format!("{w} rad/s is not a finite frequency of at least 0"),
                },
            ));
        }
    }
    Ok(())
}

/// The response of a discrete system at `z = e^{j w h}` for each `w`
/// (rad/s, `0 <= w <= pi/h`): outputs x inputs per frequency.
pub fn discrete_response(sys: &Discrete, omegas: &[f64]) -> Result<Vec<DMatrix<C>>> {
    let h = sys.period();
    check_frequencies(omegas, Some(PI / h))?;
    omegas
        .iter()
        .map(|&w| {
            transfer(
                sys.phi(),
                sys.psi(),
                sys.c(),
                sys.d(),
                C::from_polar(1.0, w * h),
            )
        })
        .collect()
}

/// The response of a w or w' model at `j nu` for each `nu` (the plane's
/// frequency: rad/s in w', dimensionless in w).
pub fn plane_response(model: &PlaneModel, nus: &[f64]) -> Result<Vec<DMatrix<C>>> {
    check_frequencies(nus, None)?;
    nus.iter()
        .map(|&nu| transfer(&model.a, &model.b, &model.c, &model.d, C::new(0.0, nu)))
        .collect()
}

/// Bode data of a SISO response: `(magnitude dB, phase deg)` per point,
/// the phase unwrapped along the grid (starting in (-180, 180]).
pub fn bode(response: &[C]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(response.len());
    let mut last: Option<f64> = None;
    for z in response {
        let mut p = z.arg().to_degrees();
        if let Some(l) = last {
            while p - l > 180.0 {
                p -= 360.0;
            }
            while p - l < -180.0 {
                p += 360.0;
            }
        }
        last = Some(p);
        out.push((20.0 * z.norm().log10(), p));
    }
    out
}

/// The loop of a state-feedback law broken at one plant input.
#[derive(Debug, Clone, PartialEq)]
pub struct BrokenLoop {
    /// The other loops closed: `Phi - sum_{i != j} psi_i h_i`.
    pub a_others: DMatrix<f64>,
    /// The input's column of `Psi`.
    pub psi: DVector<f64>,
    /// The input's row of `H`.
    pub gain: DMatrix<f64>,
    /// The period, s.
    pub h: f64,
    /// The input broken, from 0.
    pub input: usize,
    /// The continuous plant's `A` and the broken input's column of `B`,
    /// for the delay margin.
    plant: (DMatrix<f64>, DMatrix<f64>),
}

/// An input that does not exist cannot be broken.
fn check_input(input: usize, inputs: usize) -> Result<()> {
    if input >= inputs {
        return Err(Error::invalid(
            "loop break",
            format!(
                "input {input} does not exist: the plant has {inputs} inputs (numbered from 0)"
            ),
        ));
    }
    Ok(())
}

/// Margins are measured from a stable loop only.
fn check_stable(radius: f64) -> Result<()> {
    if radius >= 1.0 {
        return Err(Error::invalid(
            "loop break",
            format!(
                "the closed loop is unstable before the break (spectral radius {radius:.6}): margins are undefined"
            ),
        ));
    }
    Ok(())
}

impl BrokenLoop {
    /// Breaks `u = v - H x` (H: inputs x states) on plant `(A, B)`
    /// sampled at `h` with a zero-order hold, at plant input `input`.
    pub fn new(plant: &Continuous, h: f64, gain: &DMatrix<f64>, input: usize) -> Result<Self> {
        check_period("sampling period h", h)?;
        let (n, m) = (plant.states(), plant.inputs());
        check_shape("H", gain, m, n, "inputs x states")?;
        check_finite("H", gain)?;
        check_input(input, m)?;
        if gain.row(input).iter().all(|v| *v == 0.0) {
            return Err(Error::invalid(
                "loop break",
                format!("the law does not use input {input}: its row of H is zero, so there is no loop to break"),
            ));
        }
        let (phi, psi) = phi_psi(plant.a(), plant.b(), h)?;
        let mut others = gain.clone();
        others.row_mut(input).fill(0.0);
        let a_others = &phi - &psi * &others;
        let l = BrokenLoop {
            a_others,
            psi: psi.column(input).into_owned(),
            gain: DMatrix::from_row_slice(1, n, gain.row(input).transpose().as_slice()),
            h,
            input,
            plant: (
                plant.a().clone(),
                DMatrix::from_column_slice(n, 1, plant.b().column(input).as_slice()),
            ),
        };
        check_stable(l.radius(1.0)?)?;
        Ok(l)
    }

    /// `L(z)`.
    pub fn at(&self, z: C) -> Result<C> {
        let d = DMatrix::zeros(1, 1);
        let psi = DMatrix::from_column_slice(self.psi.len(), 1, self.psi.as_slice());
        Ok(transfer(&self.a_others, &psi, &self.gain, &d, z)?[(0, 0)])
    }

    /// `L(e^{j w h})` for each `w`.
    pub fn response(&self, omegas: &[f64]) -> Result<Vec<C>> {
        check_frequencies(omegas, Some(PI / self.h))?;
        omegas
            .iter()
            .map(|&w| self.at(C::from_polar(1.0, w * self.h)))
            .collect()
    }

    /// The closed loop with gain `k` at the break.
    pub fn closed(&self, k: f64) -> DMatrix<f64> {
        &self.a_others - &self.psi * &self.gain * k
    }

    /// The spectral radius of [`BrokenLoop::closed`].
    pub fn radius(&self, k: f64) -> Result<f64> {
        Ok(eigenvalues(&self.closed(k), "the closed loop")?
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max))
    }

    /// All margins of this break.
    pub fn margins(&self) -> Result<Margins> {
        let theta = |k: usize, n: usize| PI * k as f64 / n as f64;
        let n = 4000;
        let l: Vec<C> = (0..=n)
            .map(|k| self.at(C::from_polar(1.0, theta(k, n))))
            .collect::<Result<_>>()?;
        let at = |t: f64| self.at(C::from_polar(1.0, t));
        // Phase crossings: Im L = 0 (the ends always are).
        let mut crossings: Vec<(f64, f64)> = vec![(0.0, l[0].re), (PI, l[n].re)];
        for k in 0..n {
            let (a, b) = (l[k].im, l[k + 1].im);
            if a == 0.0 && k > 0 {
                crossings.push((theta(k, n), l[k].re));
            } else if a * b < 0.0 {
                let t = bisect(theta(k, n), theta(k + 1, n), |t| Ok(at(t)?.im))?;
                crossings.push((t, at(t)?.re));
            }
        }
        let mut upper: Option<(f64, f64)> = None;
        let mut lower: Option<(f64, f64)> = None;
        for &(t, re) in &crossings {
            if re == 0.0 || !re.is_finite() {
                continue;
            }
            let k = -1.0 / re;
            if k > 1.0 && upper.is_none_or(|(u, _)| k < u) {
                upper = Some((k, t / self.h));
            }
            if k > 0.0 && k < 1.0 && lower.is_none_or(|(u, _)| k > u) {
                lower = Some((k, t / self.h));
            }
        }
        // Gain crossovers: |L| = 1.
        let mut phase: Option<(f64, f64)> = None;
        for k in 0..n {
            let (a, b) = (l[k].norm() - 1.0, l[k + 1].norm() - 1.0);
            if a * b < 0.0 || (a == 0.0) {
                let t = if a == 0.0 {
                    theta(k, n)
                } else {
                    bisect(theta(k, n), theta(k + 1, n), |t| Ok(at(t)?.norm() - 1.0))?
                };
                let arg = at(t)?.arg();
                // 180 deg + arg L, wrapped into (-180, 180].
                let mut pm = (arg + PI).to_degrees();
                while pm > 180.0 {
                    pm -= 360.0;
                }
                while pm <= -180.0 {
                    pm += 360.0;
                }
                if phase.is_none_or(|(p, _)| pm.abs() < p.abs()) {
                    phase = Some((pm, t / self.h));
                }
            }
        }
        // The symmetric disk margin: 2 / max |(1 - L)/(1 + L)|, the
        // maximum refined around the grid's largest value.
        let f = |z: C| ((C::new(1.0, 0.0) - z) / (C::new(1.0, 0.0) + z)).norm();
        let (kmax, _) = l.iter().enumerate().map(|(k, z)| (k, f(*z))).fold(
            (0, f64::NEG_INFINITY),
            |acc, (k, v)| if v > acc.1 { (k, v) } else { acc },
        );
        let (lo, hi) = (
            theta(kmax.saturating_sub(1), n),
            theta((kmax + 1).min(n), n),
        );
        let (t_disk, peak) = golden_max(lo, hi, |t| Ok(f(at(t)?)))?;
        let alpha = 2.0 / peak;
        let disk = DiskMargin {
            alpha,
            frequency: t_disk / self.h,
            gains: if alpha < 2.0 {
                ((2.0 - alpha) / (2.0 + alpha), (2.0 + alpha) / (2.0 - alpha))
            } else {
                (0.0, f64::INFINITY)
            },
            phase_deg: (2.0 * (alpha / 2.0).atan()).to_degrees(),
        };
        Ok(Margins {
            upper_gain: upper.map(|(k, w)| (20.0 * k.log10(), w)),
            lower_gain: lower.map(|(k, w)| (20.0 * k.log10(), w)),
            phase,
            disk,
            delay: self.delay_margin()?,
        })
    }

    /// The closed loop with an extra delay `tau` of input `j` before its
    /// hold, exactly. The law computes `c(k) = -h_j x(k)` at each sample;
    /// with `tau = m h + d` (`0 <= d < h`) the plant sees `c(k - m - 1)`
    /// for the first `d` seconds of period `k` and `c(k - m)` for the
    /// remaining `h - d`:
    /// `x(k+1) = A_o x(k) + e^{A (h-d)} G(d) c(k-m-1) + G(h-d) c(k-m)`,
    /// `G(t) = int_0^t e^{A s} ds b_j`. The state is
    /// `[x; c(k-1); ...; c(k-m-1)]`.
    pub fn delayed(&self, tau: f64) -> Result<DMatrix<f64>> {
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(Error::invalid(
                "delay",
                format!("{tau} s is not a delay of at least 0"),
            ));
        }
        let (a, bj) = &self.plant;
        let h = self.h;
        let mut m = (tau / h).floor();
        let mut d = (tau - m * h).max(0.0);
        // A whole number of periods whose quotient rounded down leaves
        // d = h: that is one period more and no fraction.
        if d >= h {
            m += 1.0;
            d = 0.0;
        }
        let m = m as usize;
        let n = a.nrows();
        let (phi_rest, g_new) = phi_psi(a, bj, h - d)?;
        // No fractional part: the older value is in force for no time.
        let g_old = if d > 0.0 {
            &phi_rest * phi_psi(a, bj, d)?.1
        } else {
            DMatrix::zeros(n, 1)
        };
        let size = n + m + 1;
        let mut z = DMatrix::zeros(size, size);
        z.view_mut((0, 0), (n, n)).copy_from(&self.a_others);
        // c(k - m): the value computed now when m = 0, else q_m.
        if m == 0 {
            let t = &g_new * &self.gain;
            let mut top = z.view_mut((0, 0), (n, n));
            top -= t;
        } else {
            z.view_mut((0, n + m - 1), (n, 1)).copy_from(&g_new);
        }
        // c(k - m - 1) is q_{m+1}.
        z.view_mut((0, n + m), (n, 1)).copy_from(&g_old);
        // The values in flight shift: q_1 <- c(k) = -h_j x, q_{i+1} <- q_i.
        z.view_mut((n, 0), (1, n)).copy_from(&(-&self.gain));
        for i in 1..=m {
            z[(n + i, n + i - 1)] = 1.0;
        }
        Ok(z)
    }

    /// The smallest extra delay (s) that makes the loop unstable, or
    /// `None` when it stays stable up to 20 periods: a scan in steps of a
    /// sixteenth of a period, then bisection.
    pub fn delay_margin(&self) -> Result<Option<f64>> {
        let rho = |tau: f64| -> Result<f64> {
            Ok(eigenvalues(&self.delayed(tau)?, "the delayed loop")?
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max))
        };
        let step = self.h / 16.0;
        let mut lo = 0.0;
        let limit = 20.0 * self.h;
        while lo < limit {
            let hi = lo + step;
            if rho(hi)? >= 1.0 {
                let t = bisect(lo, hi, |t| Ok(rho(t)? - 1.0))?;
                return Ok(Some(t));
            }
            lo = hi;
        }
        Ok(None)
    }
}

/// The margins of one loop break.
#[derive(Debug, Clone, PartialEq)]
pub struct Margins {
    /// Upper gain margin (dB, > 0) and the frequency (rad/s) where the
    /// loop leaves the unit circle; `None`: no gain above 1 destabilises.
    pub upper_gain: Option<(f64, f64)>,
    /// Lower gain margin (dB, < 0) and its frequency; `None`: stable down
    /// to zero gain.
    pub lower_gain: Option<(f64, f64)>,
    /// Phase margin (deg) at the gain crossover (rad/s) where it is
    /// smallest; `None`: `|L|` never crosses 1.
    pub phase: Option<(f64, f64)>,
    /// The symmetric disk margin.
    pub disk: DiskMargin,
    /// The delay margin, s (`None`: stable up to 20 periods of delay).
    pub delay: Option<f64>,
}

/// The symmetric disk margin of a loop and what it guarantees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskMargin {
    /// `alpha = 2 / max |(1 - L)/(1 + L)|`.
    pub alpha: f64,
    /// Where the maximum is, rad/s.
    pub frequency: f64,
    /// The gain range it guarantees, `(low, high)`.
    pub gains: (f64, f64),
    /// The phase it guarantees, +- deg.
    pub phase_deg: f64,
}

/// A root of `f` in `[a, b]` (a sign change), to 1e-15 relative.
fn bisect(mut a: f64, mut b: f64, f: impl Fn(f64) -> Result<f64>) -> Result<f64> {
    let mut fa = f(a)?;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        let fm = f(m)?;
        if fm == 0.0 {
            return Ok(m);
        }
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    Ok(0.5 * (a + b))
}

/// The maximum of a unimodal `f` on `[a, b]` by golden-section search:
/// `(where, value)`.
fn golden_max(mut a: f64, mut b: f64, f: impl Fn(f64) -> Result<f64>) -> Result<(f64, f64)> {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..200 {
        if (b - a).abs() <= 1e-15 * b.abs().max(1.0) {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d)?;
        }
    }
    let t = 0.5 * (a + b);
    let ends = [(a, f(a)?), (b, f(b)?), (t, f(t)?)];
    Ok(ends.into_iter().fold(
        (t, f64::NEG_INFINITY),
        |acc, (x, v)| if v > acc.1 { (x, v) } else { acc },
    ))
}

/// The gain margins of a multirate law broken at plant input `input`,
/// through the program-period (lifted) closed loop: the scalar gain `k`
/// on that input path (the plant's column `b_j` scaled, so the whole law
/// output of that input, every group and every frame, is scaled) at which
/// the program-period closed loop's spectral radius reaches 1, above and
/// below 1. Found by a scan in steps of 1 % of `k` (up to `k = 10^4` and
/// down to `k = 10^-4`) and bisection to 1e-13 relative. For a unirate
/// law they are [`BrokenLoop`]'s gain margins. Returns `(upper dB,
/// lower dB)`, `None` where the loop stays stable to the end of the scan.
pub fn multirate_gain_margins(
    plant: &Continuous,
    law: &crate::multirate::MultirateLaw,
    input: usize,
) -> Result<(Option<f64>, Option<f64>)> {
    check_input(input, plant.inputs())?;
    if law
        .groups()
        .iter()
        .all(|g| g.gain.row(input).iter().all(|v| *v == 0.0))
    {
        return Err(Error::invalid(
            "loop break",
            format!("the law does not use input {input}: no group feeds back to it, so there is no loop to break"),
        ));
    }
    let rho = |k: f64| -> Result<f64> {
        let mut b = plant.b().clone();
        b.column_mut(input).scale_mut(k);
        let p = Continuous::new(plant.a().clone(), b, plant.c().clone(), plant.d().clone())?;
        let cl = crate::multirate::ClosedLoopProgram::new(&p, law)?;
        Ok(eigenvalues(&cl.phi_cl, "the program-period closed loop")?
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max))
    };
    check_stable(rho(1.0)?)?;
    let search = |up: bool| -> Result<Option<f64>> {
        let mut k = 1.0;
        let ratio: f64 = if up { 1.01 } else { 1.0 / 1.01 };
        for _ in 0..930 {
            let next = k * ratio;
            if rho(next)? >= 1.0 {
                // Bisect in log k between the last stable and first unstable.
                let (mut lo, mut hi) = (k.ln(), next.ln());
                for _ in 0..100 {
                    let mid = 0.5 * (lo + hi);
                    if rho(mid.exp())? >= 1.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                    if (hi - lo).abs() < 1e-13 {
                        break;
                    }
                }
                return Ok(Some(20.0 * (0.5 * (lo + hi)).exp().log10()));
            }
            k = next;
        }
        Ok(None)
    };
    Ok((search(true)?, search(false)?))
}
