//! Amplitude quantisation: the uniform W-bit converter shared by the
//! ADC/DAC FMU and the analysis, and the wordlength-versus-period relation.
//!
//! Levels are `min + k q`, `k = 0 .. 2^W - 1`, with `q = (max - min) / 2^W`;
//! the top of the range, `max`, is the first level that does not exist (a
//! two's-complement converter over [-1, 1) has `0` as its level
//! `2^(W-1)`). Codes are the integers `k`.

use crate::error::{Error, Result};
use crate::linalg::check_period;

/// How a value between two levels is mapped to a level.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rounding {
    /// The nearest level (ties away from `min`): error in [-q/2, q/2].
    Nearest,
    /// The level at or below the value: error in (-q, 0].
    Floor,
    /// The level between the value and zero (magnitude truncation, as in
    /// sign-magnitude arithmetic): at or below for positive values, at or
    /// above for negative ones.
    TowardZero,
}

/// What happens to a code outside `0 .. 2^W - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overflow {
    /// Clamp to the nearest end of the range.
    Saturate,
    /// Wrap modulo `2^W`, as two's-complement registers do.
    Wrap,
}

/// A quantised sample: the level, its code, and whether it overflowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// The quantised value.
    pub value: f64,
    /// Its integer code, `0 .. 2^W - 1`.
    pub code: u64,
    /// The unbounded code fell outside the range (saturated or wrapped).
    pub overflowed: bool,
}

/// A uniform quantiser of `W` bits over `[min, max)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantiser {
    bits: u32,
    min: f64,
    max: f64,
    step: f64,
    rounding: Rounding,
    overflow: Overflow,
}

impl Quantiser {
    /// Validates `1 <= bits <= 32`, finite `min < max` with a finite width
    /// and a normal step.
    pub fn new(
        bits: u32,
        min: f64,
        max: f64,
        rounding: Rounding,
        overflow: Overflow,
    ) -> Result<Self> {
        if !(1..=32).contains(&bits) {
            return Err(Error::invalid(
                "wordlength W",
                format!("must be between 1 and 32 bits, got {bits}"),
            ));
        }
        if !(min.is_finite() && max.is_finite() && min < max) {
            return Err(Error::invalid(
                "quantiser range",
                format!("needs finite min < max, got [{min}, {max}]"),
            ));
        }
        // Both ends finite is not enough: [-1e308, 1e308) has no finite
        // width, and a step that is subnormal loses the precision that the
        // codes' arithmetic needs.
        if !(max - min).is_finite() {
            return Err(Error::invalid(
                "quantiser range",
                format!("its width max - min overflows, got [{min:?}, {max:?}]"),
            ));
        }
        let step = (max - min) / 2f64.powi(bits as i32);
        if step < f64::MIN_POSITIVE {
            return Err(Error::invalid(
                "quantiser range",
                format!(
                    "its step (max - min) / 2^{bits} = {step:e} is too small to represent, got [{min:?}, {max:?}]"
                ),
            ));
        }
        Ok(Quantiser {
            bits,
            min,
            max,
            step,
            rounding,
            overflow,
        })
    }

    /// The step `q = (max - min) / 2^W`.
    pub fn step(&self) -> f64 {
        self.step
    }
    /// Wordlength in bits.
    pub fn bits(&self) -> u32 {
        self.bits
    }
    /// Bottom of the range (level 0).
    pub fn min(&self) -> f64 {
        self.min
    }
    /// Top of the range (excluded).
    pub fn max(&self) -> f64 {
        self.max
    }
    /// Variance of the quantisation error under the usual uniform model,
    /// `q^2 / 12` (for round-to-nearest; the other roundings add a bias).
    pub fn error_variance(&self) -> f64 {
        self.step * self.step / 12.0
    }
    /// The number of levels, `2^W`.
    pub fn levels(&self) -> u64 {
        1u64 << self.bits
    }

    /// The level of a code (codes above the range are wrapped).
    pub fn level(&self, code: u64) -> f64 {
        self.min + (code % self.levels()) as f64 * self.step
    }

    /// Quantises one value. A non-finite input is an error naming it.
    pub fn quantise(&self, x: f64) -> Result<Sample> {
        if x.is_infinite() {
            // An infinity is out of every range: the bottom or top level,
            // counted as an overflow. It has no residue to wrap, so it
            // saturates in either overflow mode.
            let code = if x > 0.0 { self.levels() - 1 } else { 0 };
            return Ok(Sample {
                value: self.level(code),
                code,
                overflowed: true,
            });
        }
        if x.is_nan() {
            return Err(Error::NonFinite {
                what: "quantiser input".to_string(),
                row: 0,
                col: 0,
                value: x,
            });
        }
        let t = (x - self.min) / self.step;
        let k = match self.rounding {
            Rounding::Nearest => (t + 0.5).floor(),
            Rounding::Floor => t.floor(),
            Rounding::TowardZero => {
                if x >= 0.0 {
                    t.floor()
                } else {
                    t.ceil()
                }
            }
        };
        let top = (self.levels() - 1) as f64;
        let overflowed = !(0.0..=top).contains(&k);
        let code = if !overflowed {
            k as u64
        } else {
            match self.overflow {
                Overflow::Saturate => k.clamp(0.0, top) as u64,
                // rem_euclid keeps the code in range for negative k; k is an
                // integer-valued float far below 2^53 for any finite input
                // that matters, and saturating casts keep the rest defined.
                Overflow::Wrap => k.rem_euclid(self.levels() as f64) as u64,
            }
        };
        Ok(Sample {
            value: self.level(code),
            code,
            overflowed,
        })
    }
}

/// Wordlength needed so that quantisation noise of variance
/// `(2^-W)^2 / 12` (a unit full-scale converter), amplified by a first-order
/// mode `lambda < 0` sampled at `h`, stays at state noise `sigma_x`:
/// `W = log2(1 / (sqrt(12) sigma_x sqrt(-(lambda h)^2 - 2 lambda h)))`.
/// (The study prints the radicand with the opposite sign.) The radicand is
/// positive only for `0 < -lambda h < 2`; faster sampling shrinks it and so
/// needs MORE bits.
pub fn wordlength_for(lambda: f64, h: f64, sigma_x: f64) -> Result<f64> {
    check_period("sampling period h", h)?;
    if !(lambda.is_finite() && lambda < 0.0) {
        return Err(Error::invalid(
            "mode lambda",
            format!("must be a finite negative real part, got {lambda}"),
        ));
    }
    if !(sigma_x.is_finite() && sigma_x > 0.0) {
        return Err(Error::invalid(
            "state noise sigma_x",
            format!("must be positive and finite, got {sigma_x}"),
        ));
    }
    let lh = lambda * h;
    let radicand = -(lh * lh) - 2.0 * lh;
    if radicand <= 0.0 {
        return Err(Error::invalid(
            "mode lambda and period h",
            format!(
                "-lambda h = {} must be below 2 for the relation to hold",
                -lh
            ),
        ));
    }
    Ok((1.0 / (12f64.sqrt() * sigma_x * radicand.sqrt())).log2())
}
