//! Discrete-domain analysis parameters and the z-plane margin rule for
//! choosing a sampling period.
//!
//! A discrete pole `z0 = r0 exp(j phi0)` is read directly, without going
//! back to `s`: its envelope frequency `phi0` (rad per sample), samples per
//! envelope cycle `mu = 2 pi / phi0`, decrement per cycle
//! `gamma = r0^(1/phi0)`, natural frequency, resonance magnification and
//! resonance frequency (METHOD section 6).

use std::f64::consts::PI;

use nalgebra::Complex;

use crate::error::{Error, Result};
use crate::linalg::check_period;

/// The analysis parameters of one discrete pole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleParameters {
    /// The pole.
    pub z: Complex<f64>,
    /// Radius `r0 = |z0|`.
    pub radius: f64,
    /// Envelope frequency `phi0 = |arg z0|`, rad per sample.
    pub envelope_frequency: f64,
    /// Samples per envelope cycle `mu = 2 pi / phi0`; `None` for a real pole.
    pub samples_per_cycle: Option<f64>,
    /// Decrement per envelope cycle `gamma = r0^(1/phi0)`, `exp(sigma/omega)`
    /// for `z = exp(s h)`; `None` for a real pole.
    pub decrement_per_cycle: Option<f64>,
    /// Natural frequency `phi_n = arccos(2 r0 cos(phi0) / (1 + r0^2))`,
    /// rad per sample.
    pub natural_frequency: f64,
    /// Resonance magnification
    /// `m_z = ((1 + r0^2) - 2 r0 cos phi0) / ((1 - r0^2) sin phi0)`;
    /// `None` for a real pole or one on the unit circle.
    pub resonance_magnification: Option<f64>,
    /// Resonance frequency `phi_m = arccos((1 + r0^2) cos(phi0) / (2 r0))`,
    /// rad per sample; `None` where the argument leaves [-1, 1] (no
    /// resonance peak).
    pub resonance_frequency: Option<f64>,
}

impl PoleParameters {
    /// Computes the parameters of `z`, which must be finite and non-zero.
    pub fn of(z: Complex<f64>) -> Result<Self> {
        if !(z.re.is_finite() && z.im.is_finite()) || z.norm() == 0.0 {
            return Err(Error::invalid(
                "discrete pole",
                format!("{z} must be finite and non-zero"),
            ));
        }
        let r0 = z.norm();
        let phi0 = z.arg().abs();
        let oscillatory = phi0 > 0.0;
        let r2 = r0 * r0;
        let natural = (2.0 * r0 * phi0.cos() / (1.0 + r2)).clamp(-1.0, 1.0).acos();
        let magnification = if oscillatory && (1.0 - r2).abs() > 0.0 && phi0 < PI {
            Some(((1.0 + r2) - 2.0 * r0 * phi0.cos()) / ((1.0 - r2) * phi0.sin()))
        } else {
            None
        };
        let arg_m = (1.0 + r2) * phi0.cos() / (2.0 * r0);
        Ok(PoleParameters {
            z,
            radius: r0,
            envelope_frequency: phi0,
            samples_per_cycle: oscillatory.then(|| 2.0 * PI / phi0),
            decrement_per_cycle: oscillatory.then(|| r0.powf(1.0 / phi0)),
            natural_frequency: natural,
            resonance_magnification: magnification,
            resonance_frequency: (oscillatory && (-1.0..=1.0).contains(&arg_m))
                .then(|| arg_m.acos()),
        })
    }
}

/// Damping ratio and natural frequency (rad/s) of a continuous pole `s`:
/// `zeta = -Re(s) / |s|`, `omega_n = |s|`.
pub fn damping_and_frequency(s: Complex<f64>) -> (f64, f64) {
    let wn = s.norm();
    if wn == 0.0 {
        (1.0, 0.0)
    } else {
        (-s.re / wn, wn)
    }
}

/// The z-plane margin rule: keep discrete poles away from the origin's
/// neighbourhood and from the Nyquist line by requiring
/// `exp(sigma h) >= min_radius` and `|omega| h <= max_angle`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginRule {
    /// Smallest admissible pole radius (the study uses 0.45).
    pub min_radius: f64,
    /// Largest admissible pole angle in rad per sample (the study: pi/4).
    pub max_angle: f64,
}

impl Default for MarginRule {
    fn default() -> Self {
        MarginRule {
            min_radius: 0.45,
            max_angle: PI / 4.0,
        }
    }
}

/// The largest period one continuous pole allows, and which part of the
/// rule binds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleLimit {
    /// The continuous pole.
    pub s: Complex<f64>,
    /// `ln(min_radius) / sigma` for a decaying pole, else `None` (no limit).
    pub by_radius: Option<f64>,
    /// `max_angle / |omega|` for an oscillatory pole, else `None`.
    pub by_angle: Option<f64>,
}

impl PoleLimit {
    /// The binding limit, `None` if neither part limits the period.
    pub fn limit(&self) -> Option<f64> {
        match (self.by_radius, self.by_angle) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
}

/// The margin rule applied to a set of continuous poles.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginReport {
    /// One entry per pole, in the order given.
    pub poles: Vec<PoleLimit>,
    /// The largest admissible period for all poles together; `None` when no
    /// pole limits it (all at the origin or growing without oscillation).
    pub max_period: Option<f64>,
    /// The Nyquist limit `pi / max |omega|`: the period that gives two
    /// samples per cycle of the fastest oscillatory mode.
    pub nyquist_period: Option<f64>,
}

impl MarginRule {
    /// Applies the rule to continuous poles.
    pub fn apply(&self, poles: &[Complex<f64>]) -> Result<MarginReport> {
        if !(self.min_radius > 0.0 && self.min_radius < 1.0) {
            return Err(Error::invalid(
                "margin rule min_radius",
                format!("must be in (0, 1), got {}", self.min_radius),
            ));
        }
        if !(self.max_angle > 0.0 && self.max_angle <= PI) {
            return Err(Error::invalid(
                "margin rule max_angle",
                format!("must be in (0, pi], got {}", self.max_angle),
            ));
        }
        let mut out = Vec::with_capacity(poles.len());
        for &s in poles {
            if !(s.re.is_finite() && s.im.is_finite()) {
                return Err(Error::invalid(
                    "continuous pole",
                    format!("{s} is not finite"),
                ));
            }
            out.push(PoleLimit {
                s,
                by_radius: (s.re < 0.0).then(|| self.min_radius.ln() / s.re),
                by_angle: (s.im != 0.0).then(|| self.max_angle / s.im.abs()),
            });
        }
        let max_period = out
            .iter()
            .filter_map(PoleLimit::limit)
            .fold(None, |acc: Option<f64>, l| {
                Some(acc.map_or(l, |a| a.min(l)))
            });
        let fastest = poles.iter().map(|s| s.im.abs()).fold(0.0, f64::max);
        Ok(MarginReport {
            poles: out,
            max_period,
            nyquist_period: (fastest > 0.0).then(|| PI / fastest),
        })
    }
}

/// Whether a period satisfies the rule for every pole.
pub fn satisfies_margin(rule: &MarginRule, poles: &[Complex<f64>], h: f64) -> Result<bool> {
    check_period("sampling period h", h)?;
    let report = rule.apply(poles)?;
    Ok(report.max_period.is_none_or(|hmax| h <= hmax))
}
