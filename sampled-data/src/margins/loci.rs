//! Gain, phase and disk margins from the characteristic loci of a loop
//! on the half unit circle `Z = e^{j theta}`, `0 <= theta <= pi`.
//!
//! The loci are the eigenvalues of `L(e^{j theta})`, given in no
//! particular order. A crossing (of the real axis for a gain margin, of
//! the unit circle for a phase margin) changes how many loci lie on one
//! side, so the grid brackets it by that count, and the count keeps the
//! bracket while the distance of the nearest locus to the boundary drives
//! the refinement ([`regula_falsi`]): no locus has to be followed from one
//! point to the next.

use std::f64::consts::PI;

use super::search::{maximum, regula_falsi, Probe};
use super::{DiskMargin, C};
use crate::Result;

/// Equal steps of the grid on the half circle. The crossings are refined
/// to the last bit; the grid only has to separate them, and loops whose
/// loci cross the same boundary twice within `pi / GRID` (1.4 deg of
/// `theta`) of each other are beyond any margin a designer would accept.
const GRID: usize = 128;

/// Below the first step the grid halves towards `theta = 0`, this many
/// times, so that the low-frequency crossovers of a loop sampled fast
/// beside its slow modes (the F-4E thrust loop's phugoid crossover is at
/// `theta = 0.011` at 50 ms) are separated too.
const OCTAVES: i32 = 10;

/// The grid: 0, the octaves below `pi / GRID`, then the equal steps.
fn grid_points() -> Vec<f64> {
    let step = PI / GRID as f64;
    std::iter::once(0.0)
        .chain((1..=OCTAVES).rev().map(|j| step * 2f64.powi(-j)))
        .chain((1..=GRID).map(|k| step * k as f64))
        .collect()
}

/// Loci smaller than this are zero to the margins.
const NEGLIGIBLE: f64 = 1e-9;

/// The margins the loci give (the delay margin is the loop's own).
pub(crate) struct LociMargins {
    pub upper_gain: Option<(f64, f64)>,
    pub lower_gain: Option<(f64, f64)>,
    pub phase: Option<(f64, f64)>,
    pub disk: DiskMargin,
    /// Every gain crossover: `theta` and the locus on the unit circle there.
    pub crossovers: Vec<(f64, C)>,
}

/// How close to its boundary a crossing's locus is refined: relative to
/// the locus for the real axis, absolute for the unit circle.
const TOLERANCE: f64 = 1e-13;

/// Loci above the real axis (the ones at the origin left out).
fn above(l: &[C]) -> usize {
    l.iter()
        .filter(|z| z.im > 0.0 && z.norm_sqr() > NEGLIGIBLE * NEGLIGIBLE)
        .count()
}

/// Loci outside the unit circle.
fn outside(l: &[C]) -> usize {
    l.iter().filter(|z| z.norm_sqr() > 1.0).count()
}

/// The locus nearest the real axis and its distance from it, relative.
fn nearest_axis(l: &[C]) -> Option<(C, f64)> {
    l.iter()
        .filter(|z| z.norm() > NEGLIGIBLE)
        .map(|&z| (z, z.im.abs() / z.norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The locus nearest the unit circle and its distance from it.
pub(crate) fn nearest_circle(l: &[C]) -> Option<(C, f64)> {
    l.iter()
        .map(|&z| (z, (z.norm() - 1.0).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Where the count changes between grid points `(a, la)` and `(b, lb)`:
/// the point and the locus at the boundary there.
fn refine(
    loci: &mut impl FnMut(f64) -> Result<Vec<C>>,
    (a, la): (f64, &[C]),
    (b, lb): (f64, &[C]),
    count: fn(&[C]) -> usize,
    nearest: fn(&[C]) -> Option<(C, f64)>,
) -> Result<Option<(f64, C)>> {
    let side = count(la);
    let dist = |l: &[C]| nearest(l).map_or(f64::INFINITY, |(_, d)| d);
    // The distance signed by the side: the count keeps the bracket, the
    // distance drives the steps.
    let end = |t: f64, g: f64| Probe { t, g, at: () };
    let found = regula_falsi(end(a, dist(la)), end(b, -dist(lb)), TOLERANCE, |t, _| {
        let l = loci(t)?;
        let d = dist(&l);
        Ok(Some(end(t, if count(&l) == side { d } else { -d })))
    })?;
    let t = found.t;
    Ok(nearest(&loci(t)?).map(|(z, _)| (t, z)))
}

/// The margins of a loop of period `period` whose loci at `theta` are
/// `loci(theta)`; `ends` are the loci at `Z = 1` and `Z = -1`, computed
/// from the real `L` there so that the real loci are exactly real.
pub(crate) fn margins(
    mut loci: impl FnMut(f64) -> Result<Vec<C>>,
    ends: [Vec<C>; 2],
    period: f64,
) -> Result<LociMargins> {
    let thetas = grid_points();
    let theta = |k: usize| thetas[k];
    let last = thetas.len() - 1;
    let mut grid: Vec<Vec<C>> = Vec::with_capacity(last + 1);
    for k in 0..=last {
        grid.push(match k {
            0 => ends[0].clone(),
            k if k == last => ends[1].clone(),
            k => loci(theta(k))?,
        });
    }
    // Loci at the origin carry no crossing (a gain above 10^9 would be
    // needed to reach -1 from there), and a lifted loop can have them;
    // their rounding-level imaginary parts would flip the count at every
    // grid point, so the counts leave them out.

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
    for k in 0..last {
        if above(&grid[k]) != above(&grid[k + 1]) {
            let ends = ((theta(k), &grid[k][..]), (theta(k + 1), &grid[k + 1][..]));
            if let Some((t, z)) = refine(&mut loci, ends.0, ends.1, above, nearest_axis)? {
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
    let mut crossovers = Vec::new();
    for k in 0..last {
        if outside(&grid[k]) != outside(&grid[k + 1]) {
            let ends = ((theta(k), &grid[k][..]), (theta(k + 1), &grid[k + 1][..]));
            let Some((t, z)) = refine(&mut loci, ends.0, ends.1, outside, nearest_circle)? else {
                continue;
            };
            crossovers.push((t, z));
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
    // maximum refined around the grid's largest value (to 1e-9 relative in
    // theta: the peak value is then exact to rounding, its error being
    // quadratic in the distance from the maximum). The grid's ends come
    // from the real L, and the search starts from the grid's best point,
    // so a maximum at Z = +-1 keeps its exact value.
    let one = C::new(1.0, 0.0);
    let worst = |l: &[C]| {
        l.iter()
            .map(|z| (one - z).norm_sqr() / (one + z).norm_sqr())
            .fold(0.0, f64::max)
            .sqrt()
    };
    let (kmax, vmax) = grid.iter().enumerate().map(|(k, l)| (k, worst(l))).fold(
        (0, f64::NEG_INFINITY),
        |acc, (k, v)| if v > acc.1 { (k, v) } else { acc },
    );
    let (lo, hi) = (theta(kmax.saturating_sub(1)), theta((kmax + 1).min(last)));
    let (t_disk, peak) = maximum(lo, hi, (theta(kmax), vmax), 1e-9, |t| Ok(worst(&loci(t)?)))?;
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
        crossovers,
    })
}
