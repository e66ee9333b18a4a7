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

/// The maximum of `f` on `[a, b]` near `x` (whose value `fx` is known),
/// by Brent's method: parabolic steps through the three best points where
/// they are safe, golden-section steps where not, until the bracket is
/// `tol` (relative to `x`, at least `1e-12` absolute) either side of the
/// best point. Returns `(where, value)`, the best point seen, which is `x`
/// itself when nothing beats it (a maximum at an end of the bracket).
pub(crate) fn maximum(
    mut a: f64,
    mut b: f64,
    (x, fx): (f64, f64),
    tol: f64,
    mut f: impl FnMut(f64) -> Result<f64>,
) -> Result<(f64, f64)> {
    let golden = 0.5 * (3.0 - 5f64.sqrt());
    // The best point, the second best and the one before; minimising -f.
    let (mut x, mut gx) = (x, -fx);
    let (mut w, mut gw) = (x, gx);
    let (mut v, mut gv) = (x, gx);
    // The last two steps: parabolic steps must keep shrinking.
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (a + b);
        let tol1 = tol * x.abs() + 1e-12;
        if (x - mid).abs() <= 2.0 * tol1 - 0.5 * (b - a) {
            break;
        }
        let mut parabolic = false;
        if e.abs() > tol1 {
            let r = (x - w) * (gx - gv);
            let q = (x - v) * (gx - gw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                let u = x + d;
                if u - a < 2.0 * tol1 || b - u < 2.0 * tol1 {
                    d = tol1.copysign(mid - x);
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x < mid { b - x } else { a - x };
            d = golden * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let gu = -f(u)?;
        if gu <= gx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, gv) = (w, gw);
            (w, gw) = (x, gx);
            (x, gx) = (u, gu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if gu <= gw || w == x {
                (v, gv) = (w, gw);
                (w, gw) = (u, gu);
            } else if gu <= gv || v == x || v == w {
                (v, gv) = (u, gu);
            }
        }
    }
    Ok((x, -gx))
}
