//! One-dimensional searches the margins refine with: a safeguarded regula
//! falsi on a bracket, and Brent's method for a maximum.

use crate::Result;

/// A point of a bracketed search: where, the signed value there, and
/// whatever the probe carries from it to the next probe.
#[derive(Debug, Clone)]
pub(crate) struct Probe<P> {
    pub t: f64,
    pub g: f64,
    pub at: P,
}

/// A zero of `g` between `a` and `b` (values of opposite signs), by
/// regula falsi with the Illinois modification (the end that stays has its
/// value halved, so neither end sticks), and a bisection whenever the
/// bracket fails to halve in three steps, so a poorly behaved `g` only
/// slows it down. `probe(t, from)` gives the point at `t`, starting from
/// what the nearer end carries, or `None` when there is none (the search
/// then stops). Ends when `|g| <= tol` or the bracket is down to the last
/// bits; returns the point of smallest `|g|` seen, ends included.
pub(crate) fn regula_falsi<P: Clone>(
    mut a: Probe<P>,
    mut b: Probe<P>,
    tol: f64,
    mut probe: impl FnMut(f64, &P) -> Result<Option<Probe<P>>>,
) -> Result<Probe<P>> {
    let mut best = if a.g.abs() <= b.g.abs() {
        a.clone()
    } else {
        b.clone()
    };
    let mut last = 0i8;
    let mut width = (b.t - a.t).abs();
    for step in 0..200 {
        let (lo, hi) = (a.t.min(b.t), a.t.max(b.t));
        if best.g.abs() <= tol || hi - lo <= 4.0 * f64::EPSILON * lo.abs().max(hi.abs()) {
            break;
        }
        let mut t = a.t + (b.t - a.t) * a.g / (a.g - b.g);
        if step % 3 == 2 {
            if hi - lo > 0.5 * width {
                t = 0.5 * (lo + hi);
            }
            width = hi - lo;
        }
        if !(t > lo && t < hi) {
            t = 0.5 * (lo + hi);
        }
        let from = if (t - a.t).abs() <= (t - b.t).abs() {
            &a.at
        } else {
            &b.at
        };
        let Some(p) = probe(t, from)? else {
            break;
        };
        if p.g.abs() < best.g.abs() {
            best = p.clone();
        }
        if (p.g < 0.0) == (a.g < 0.0) {
            a = p;
            if last == 1 {
                b.g *= 0.5;
            }
            last = 1;
        } else {
            b = p;
            if last == -1 {
                a.g *= 0.5;
            }
            last = -1;
        }
    }
    Ok(best)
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
