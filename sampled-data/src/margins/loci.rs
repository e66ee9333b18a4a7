//! Gain, phase and disk margins from the characteristic loci of a loop
//! on the half unit circle `Z = e^{j theta}`, `0 <= theta <= pi`.
//!
//! The loci are the eigenvalues of `L(e^{j theta})`, given in no
//! particular order. A crossing (of the real axis for a gain margin, of
//! the unit circle for a phase margin) changes how many loci lie on one
//! side, so the grid brackets it by that count and bisection on the count
//! refines it: no locus has to be followed from one point to the next.

use std::f64::consts::PI;

use super::search::{bisect_by, golden_max};
use super::{DiskMargin, C};
use crate::Result;

/// Grid points on the half circle. The crossings are refined to the last
/// bit; the grid only has to separate them, and loops whose loci cross
/// twice within `pi / GRID` of each other are beyond any margin a designer
/// would accept.
const GRID: usize = 256;

/// Loci smaller than this are zero to the margins.
const NEGLIGIBLE: f64 = 1e-9;

/// The margins the loci give (the delay margin is the loop's own).
pub(crate) struct LociMargins {
    pub upper_gain: Option<(f64, f64)>,
    pub lower_gain: Option<(f64, f64)>,
    pub phase: Option<(f64, f64)>,
    pub disk: DiskMargin,
}

/// The margins of a loop of period `period` whose loci at `theta` are
/// `loci(theta)`; `ends` are the loci at `Z = 1` and `Z = -1`, computed
/// from the real `L` there so that the real loci are exactly real.
pub(crate) fn margins(
    loci: impl Fn(f64) -> Result<Vec<C>>,
    ends: [Vec<C>; 2],
    period: f64,
) -> Result<LociMargins> {
    let theta = |k: usize| PI * k as f64 / GRID as f64;
    let grid: Vec<Vec<C>> = (0..=GRID)
        .map(|k| match k {
            0 => Ok(ends[0].clone()),
            k if k == GRID => Ok(ends[1].clone()),
            k => loci(theta(k)),
        })
        .collect::<Result<_>>()?;
    // Loci at the origin carry no crossing (a gain above 10^9 would be
    // needed to reach -1 from there), and a lifted loop has them wherever
    // an input holds over several frames; their rounding-level imaginary
    // parts would flip the count at every grid point.
    let above = |l: &[C]| {
        l.iter()
            .filter(|z| z.im > 0.0 && z.norm() > NEGLIGIBLE)
            .count()
    };
    let outside = |l: &[C]| l.iter().filter(|z| z.norm() > 1.0).count();

    // Real-axis crossings, `-1/k` on a locus: the ends' real loci, then
    // every change of the count above the axis.
    let mut crossings: Vec<(f64, f64)> = Vec::new();
    for (t, l) in [(0.0, &ends[0]), (PI, &ends[1])] {
        crossings.extend(
            l.iter()
                .filter(|z| z.im == 0.0 && z.norm() > NEGLIGIBLE)
                .map(|z| (t, z.re)),
        );
    }
    for k in 0..GRID {
        let count = above(&grid[k]);
        if above(&grid[k + 1]) != count {
            let t = bisect_by(theta(k), theta(k + 1), |t| Ok(above(&loci(t)?) == count))?;
            let l = loci(t)?;
            if let Some(z) = l.iter().min_by(|a, b| a.im.abs().total_cmp(&b.im.abs())) {
                crossings.push((t, z.re));
            }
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
            upper = Some((k, t / period));
        }
        if k > 0.0 && k < 1.0 && lower.is_none_or(|(u, _)| k > u) {
            lower = Some((k, t / period));
        }
    }

    // Gain crossovers: a locus crosses the unit circle.
    let mut phase: Option<(f64, f64)> = None;
    for k in 0..GRID {
        let count = outside(&grid[k]);
        if outside(&grid[k + 1]) != count {
            let t = bisect_by(theta(k), theta(k + 1), |t| Ok(outside(&loci(t)?) == count))?;
            let l = loci(t)?;
            let Some(z) = l
                .iter()
                .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()))
            else {
                continue;
            };
            // 180 deg + arg lambda, wrapped into (-180, 180].
            let mut pm = (z.arg() + PI).to_degrees();
            while pm > 180.0 {
                pm -= 360.0;
            }
            while pm <= -180.0 {
                pm += 360.0;
            }
            if phase.is_none_or(|(p, _)| pm.abs() < p.abs()) {
                phase = Some((pm, t / period));
            }
        }
    }

    // The symmetric disk margin: 2 / max |(1 - lambda)/(1 + lambda)|, the
    // maximum refined around the grid's largest value.
    let one = C::new(1.0, 0.0);
    let worst = |l: &[C]| {
        l.iter()
            .map(|z| ((one - z) / (one + z)).norm())
            .fold(0.0, f64::max)
    };
    let (kmax, _) = grid.iter().enumerate().map(|(k, l)| (k, worst(l))).fold(
        (0, f64::NEG_INFINITY),
        |acc, (k, v)| if v > acc.1 { (k, v) } else { acc },
    );
    let (lo, hi) = (theta(kmax.saturating_sub(1)), theta((kmax + 1).min(GRID)));
    let at = |t: f64| -> Result<f64> {
        // The ends' loci come from the real L, which the complex one
        // reproduces only to rounding.
        if t <= 0.0 {
            Ok(worst(&ends[0]))
        } else if t >= PI {
            Ok(worst(&ends[1]))
        } else {
            Ok(worst(&loci(t)?))
        }
    };
    let (t_disk, peak) = golden_max(lo, hi, at)?;
    let alpha = 2.0 / peak;
    let disk = DiskMargin {
        alpha,
        frequency: t_disk / period,
        gains: if alpha < 2.0 {
            ((2.0 - alpha) / (2.0 + alpha), (2.0 + alpha) / (2.0 - alpha))
        } else {
            (0.0, f64::INFINITY)
        },
        phase_deg: (2.0 * (alpha / 2.0).atan()).to_degrees(),
    };
    let db = |(k, w): (f64, f64)| (20.0 * k.log10(), w);
    Ok(LociMargins {
        upper_gain: upper.map(db),
        lower_gain: lower.map(db),
        phase,
        disk,
    })
}
