//! One-dimensional searches the margins refine with: a safeguarded regula
//! falsi for a crossing whose side and distance to the boundary are known,
//! and golden-section search for a maximum.

use crate::Result;

/// A crossing in `[a, b]`, where `probe(t)` says whether `t` is on `a`'s
/// side and how far the nearest locus is from the boundary there. The
/// side decides the bracket, so the crossing is never lost; the distance,
/// signed by the side, drives a regula falsi (Illinois variant), with a
/// bisection whenever the bracket fails to halve, so a misleading
/// distance (another locus near the boundary) only slows it down. Ends
/// when the distance is below `tol` or the bracket is down to the last
/// bit; returns the point of smallest distance seen and that distance.
pub(crate) fn crossing(
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tol: f64,
    mut probe: impl FnMut(f64) -> Result<(bool, f64)>,
) -> Result<f64> {
    // fa >= 0 on a's side, fb <= 0 on the other.
    fa = fa.abs();
    fb = -fb.abs();
    let mut best = if fa <= -fb { (a, fa) } else { (b, -fb) };
    let mut last = 0i8;
    let mut width = b - a;
    for step in 0..200 {
        if best.1 <= tol || b - a <= 4.0 * f64::EPSILON * a.abs().max(b.abs()) {
            break;
        }
        let mut t = a + (b - a) * fa / (fa - fb);
        // Every third step the bracket must have halved, or it is halved.
        if step % 3 == 2 {
            if b - a > 0.5 * width {
                t = 0.5 * (a + b);
            }
            width = b - a;
        }
        if !(t > a && t < b) {
            t = 0.5 * (a + b);
        }
        let (same, d) = probe(t)?;
        if d < best.1 {
            best = (t, d);
        }
        if same {
            a = t;
            fa = d;
            if last == 1 {
                fb *= 0.5;
            }
            last = 1;
        } else {
            b = t;
            fb = -d;
            if last == -1 {
                fa *= 0.5;
            }
            last = -1;
        }
    }
    Ok(best.0)
}

/// The maximum of a unimodal `f` on `[a, b]` by golden-section search:
/// `(where, value)`.
pub(crate) fn golden_max(
    mut a: f64,
    mut b: f64,
    tol: f64,
    mut f: impl FnMut(f64) -> Result<f64>,
) -> Result<(f64, f64)> {
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..200 {
        if (b - a).abs() <= tol * b.abs().max(1.0) {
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
