//! One-dimensional searches the margins refine with: bisection on a sign
//! (or on any two-valued test) and golden-section search for a maximum.

use crate::Result;

/// The boundary in `[a, b]` between where `same(t)` holds (at `a`) and
/// where it does not (at `b`), to the last bit of `t`.
pub(crate) fn bisect_by(
    mut a: f64,
    mut b: f64,
    mut same: impl FnMut(f64) -> Result<bool>,
) -> Result<f64> {
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if same(m)? {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(0.5 * (a + b))
}

/// A root of `f` in `[a, b]` (a sign change), to the last bit.
pub(crate) fn bisect(a: f64, b: f64, f: impl Fn(f64) -> Result<f64>) -> Result<f64> {
    let fa = f(a)?;
    if fa == 0.0 {
        return Ok(a);
    }
    let negative = fa < 0.0;
    bisect_by(a, b, |t| {
        let v = f(t)?;
        Ok(v != 0.0 && (v < 0.0) == negative)
    })
}

/// The maximum of a unimodal `f` on `[a, b]` by golden-section search:
/// `(where, value)`.
pub(crate) fn golden_max(
    mut a: f64,
    mut b: f64,
    f: impl Fn(f64) -> Result<f64>,
) -> Result<(f64, f64)> {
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
