//! The delay margin in the frequency domain, exactly: the smallest extra
//! transport delay of the plant input at which the sampled loop has a
//! pole on the unit circle.
//!
//! Write the delay `tau = q T + r`, `q` whole program periods and `0 <= r
//! < T`. The loop is periodic with period `T`, so whole periods are the
//! pure factor `Z^-q` on the lifted loop: `L_tau(Z) = Z^-q L_r(Z)`, with
//! `L_r` the reduced loop delayed by `r` ([`super::lifted`]). A pole
//! reaches the unit circle exactly where a locus of `L_r(e^{j theta})`
//! equals `-e^{j q theta}`: at a gain crossover `theta_c(r)` (a locus
//! `lambda` with `|lambda| = 1`) whose phase satisfies `arg lambda - q
//! theta_c = pi (mod 2 pi)`. Each crossover of the undelayed loop is
//! followed as `r` goes once round `[0, T]` (it comes back to itself,
//! `L_T = Z^-1 L_0`), and with it the number of whole periods its phase
//! needs, `w(r) = (arg lambda - pi) / theta_c` unwrapped. Where `w` passes
//! an integer `q >= 0` the loop with delay `q T + r` is critical; the
//! margin is the smallest such delay over all crossovers. It depends on
//! no horizon: a loop with a delay margin of hundreds of periods costs
//! what one with a fraction does. The delay is exact in time, not a Pade
//! approximation: `L_r` is the loop the plant sees with its input late by
//! `r`, the frame split into the parts held from two frames.
//!
//! What it assumes: the gain crossovers of the delayed loop are those of
//! the undelayed loop moved, not new ones. A pure delay changes the loci's
//! phase and not their size, and a loop sampled fast beside its dynamics
//! is close to that, so a crossover could appear only where a locus peaks
//! at almost exactly 1. The search measures how far the loop is from the
//! assumption: how much `|lambda|` changes at a crossover's frequency from
//! one step of delay to the next (the drift), and whether a crossover was
//! lost on the way round (a turning point, or a locus grazing the unit
//! circle). Past [`DRIFT_LIMIT`], or with a crossover lost, its answer is
//! [`Answer::Unsure`] and the caller checks it in the time domain
//! ([`super::BrokenLoop::delayed`]).

use super::lifted::{Basis, Evaluator, Scratch};
use super::search::{regula_falsi, Probe};
use super::C;
use crate::c2d::phi_psi;
use crate::{DMatrix, Result};
use std::f64::consts::PI;

/// The delayed loops the margin probes, over one broken loop.
pub(crate) struct DelayedLoops<'a> {
    basis: &'a Basis,
    a: &'a DMatrix<f64>,
    bj: DMatrix<f64>,
    psi_j: Vec<f64>,
    h: f64,
    scratch: Scratch,
    /// `G(h - d)` at the steps' fractions `d = j h / steps`, computed once
    /// for every crossover and frame.
    splits: Vec<Vec<f64>>,
    /// The largest change of `|lambda|` at a crossover's frequency from
    /// one step of delay to the next: how far the loop is from a pure
    /// delay's, which changes the phase alone.
    drift: f64,
    /// Whether a crossover was lost on the way round.
    lost: bool,
}

/// The answer of the frequency-domain search.
pub(crate) enum Answer {
    /// The margin (`None`: no crossover, no delay destabilises).
    Sure(Option<f64>),
    /// The loop is far from the assumption the search makes (a crossover
    /// lost, or the loci's size changing with a fraction of a frame of
    /// delay): the smallest critical delay found, for the caller to check
    /// in the time domain.
    Unsure(Option<f64>),
}

/// The drift of `|lambda|` per step beyond which the loop is not treated
/// as near a pure delay. The F-4E laws drift 0.0007 (5.2 ms) to 0.015
/// (25 ms); random plants sampled slowly beside their fastest modes drift
/// 0.3 and lose crossovers within a step.
const DRIFT_LIMIT: f64 = 0.05;

/// A crossover followed in `r`: where it is, its locus, the whole periods
/// of delay its phase needs, unwrapped, and the slope of `|lambda|` in
/// `theta` there (`NaN` until known), the next search's first step.
#[derive(Debug, Clone, Copy)]
struct Point {
    r: f64,
    theta: f64,
    locus: C,
    w: f64,
    slope: f64,
}

/// How exactly `|lambda| = 1` is solved: loosely at the steps, which only
/// bracket, fully where the margin is refined.
const STEP_TOLERANCE: f64 = 1e-10;
const ROOT_TOLERANCE: f64 = 1e-14;

/// Steps per base frame at which each crossover is followed (at least
/// eight per program period): the crossover moves little in a step, and
/// `w` falls by about one per period, so a step brackets at most one
/// integer of it.
fn steps(frames: usize) -> usize {
    8usize.div_ceil(frames).max(2)
}

impl<'a> DelayedLoops<'a> {
    pub(crate) fn new(
        basis: &'a Basis,
        a: &'a DMatrix<f64>,
        bj: DMatrix<f64>,
        psi_j: Vec<f64>,
        h: f64,
    ) -> Self {
        DelayedLoops {
            basis,
            a,
            bj,
            psi_j,
            h,
            scratch: Scratch::default(),
            splits: Vec::new(),
            drift: 0.0,
            lost: false,
        }
    }

    fn period(&self) -> f64 {
        self.h * self.basis.frames() as f64
    }

    /// The reduced loop delayed by `r` (`0 <= r < T`).
    fn at(&self, r: f64) -> Result<Evaluator> {
        let rho = self.basis.frames();
        let m = ((r / self.h).floor() as usize).min(rho - 1);
        let d = (r - m as f64 * self.h).clamp(0.0, self.h);
        // A delay a rounding short of the period's end is all of the older
        // value; none of the frame is from the newer.
        let g_new = if d >= self.h {
            vec![0.0; self.psi_j.len()]
        } else if d > 0.0 {
            self.part_held(d)?
        } else {
            self.psi_j.clone()
        };
        Ok(self.split(m, &g_new))
    }

    /// `G(h - d)`: the part of a frame's input vector held from the newer
    /// of the two values a delay of `d` (plus whole frames) splits it into.
    fn part_held(&self, d: f64) -> Result<Vec<f64>> {
        Ok(phi_psi(self.a, &self.bj, self.h - d)?
            .1
            .iter()
            .copied()
            .collect())
    }

    /// The reduced loop with `m` whole frames of delay and `g_new` of the
    /// input vector from the newer value (the rest of `psi_j` from the
    /// older).
    fn split(&self, m: usize, g_new: &[f64]) -> Evaluator {
        let g_old: Vec<f64> = self.psi_j.iter().zip(g_new).map(|(p, g)| p - g).collect();
        self.basis.reduced(m, g_new, &g_old)
    }

    /// The gain crossover of `ev` near `theta` whose locus is nearest
    /// `guess`, by the secant method on `|lambda| - 1` from a first step
    /// along `slope` (when known), to `tol`: `(theta, lambda, slope)`, or
    /// `None` when it is gone (merged with another or pushed past the half
    /// circle).
    fn crossover(
        &mut self,
        ev: &Evaluator,
        theta: f64,
        guess: C,
        slope: f64,
        tol: f64,
    ) -> Result<Option<(f64, C, f64)>> {
        let s = &mut self.scratch;
        let mut probe = |t: f64, near: C| -> Result<(f64, C)> {
            ev.loci(C::from_polar(1.0, t), s)?;
            let z = s
                .loci
                .iter()
                .copied()
                .min_by(|a, b| (a - near).norm_sqr().total_cmp(&(b - near).norm_sqr()))
                .unwrap_or(near);
            Ok((z.norm() - 1.0, z))
        };
        let clamp = |t: f64| t.clamp(1e-12, PI);
        let (mut t0, (mut f0, z0)) = (theta, probe(theta, guess)?);
        self.drift = self.drift.max(f0.abs());
        if f0.abs() <= tol {
            return Ok(Some((t0, z0, slope)));
        }
        let step = -f0 / slope;
        let mut t1 = if step.is_finite() && step.abs() < 0.1 {
            clamp(theta + step)
        } else {
            clamp(theta * (1.0 + 1e-6) + 1e-9)
        };
        if t1 == t0 {
            t1 = clamp(theta * (1.0 - 1e-6));
        }
        let (mut f1, mut z1) = probe(t1, z0)?;
        for _ in 0..40 {
            if f1 == f0 {
                return Ok(None);
            }
            let slope = (f1 - f0) / (t1 - t0);
            if f1.abs() <= tol {
                return Ok(Some((t1, z1, slope)));
            }
            let t2 = clamp(t1 - f1 / slope);
            if (t2 - t1).abs() > 0.5 {
                return Ok(None);
            }
            let (f2, z2) = probe(t2, z1)?;
            (t0, f0) = (t1, f1);
            (t1, f1, z1) = (t2, f2, z2);
        }
        Ok((f1.abs() <= 1e-10).then_some((t1, z1, f64::NAN)))
    }

    /// The crossover at `r`, followed from `from`: the phase unwrapped
    /// from the pure-delay prediction, so that `w` is continuous.
    fn follow(&mut self, from: &Point, r: f64, offset: f64) -> Result<Option<Point>> {
        let ev = self.at(r)?;
        self.follow_in(&ev, from, r, offset, ROOT_TOLERANCE)
    }

    /// [`DelayedLoops::follow`] in the loop `ev` delayed by `r`.
    fn follow_in(
        &mut self,
        ev: &Evaluator,
        from: &Point,
        r: f64,
        offset: f64,
        tol: f64,
    ) -> Result<Option<Point>> {
        let t = self.period();
        // A pure delay of r - from.r rotates the locus by -theta (r -
        // from.r) / T: the prediction the nearest locus is matched to.
        let lag = from.theta * (r - from.r) / t;
        let guess = from.locus * C::from_polar(1.0, -lag);
        let Some((theta, locus, slope)) = self.crossover(ev, from.theta, guess, from.slope, tol)?
        else {
            return Ok(None);
        };
        let predicted = from.w * from.theta - lag;
        let mut phase = locus.arg() - PI - offset;
        phase += 2.0 * PI * ((predicted - phase) / (2.0 * PI)).round();
        Ok(Some(Point {
            r,
            theta,
            locus,
            w: phase / theta,
            slope,
        }))
    }

    /// The smallest delay (s) at which the loop with gain crossovers
    /// `crossovers` (`theta`, locus) is critical; `None` without any.
    pub(crate) fn margin(&mut self, crossovers: &[(f64, C)]) -> Result<Answer> {
        let rho = self.basis.frames();
        let per_frame = steps(rho);
        if self.splits.is_empty() {
            self.splits = (0..per_frame)
                .map(|j| match j {
                    0 => Ok(self.psi_j.clone()),
                    j => self.part_held(self.h * j as f64 / per_frame as f64),
                })
                .collect::<Result<_>>()?;
        }
        let n = rho * per_frame;
        let t = self.period();
        let mut best: Option<f64> = None;
        for &(theta, locus) in crossovers {
            // w(0) in [0, 2 pi / theta): the fewest whole periods whose
            // phase lag takes this locus to -1.
            let raw = locus.arg() - PI;
            let offset = 2.0 * PI * (raw / (2.0 * PI)).floor();
            let start = Point {
                r: 0.0,
                theta,
                locus,
                w: (raw - offset) / theta,
                slope: f64::NAN,
            };
            // Forward from no delay. Where the crossover cannot be followed
            // (it merges with another, or with its mirror image at theta =
            // pi, as the delay grows), backward from a delay of one period,
            // where it is the same crossover a period later (`L_T = Z^-1
            // L_0`), as far as it goes. Between the two it does not exist,
            // so there is no critical delay of it there.
            let Some(reached) = self.sweep((0, start), 1..=n, offset, &mut best)? else {
                continue;
            };
            self.lost = true;
            let end = Point {
                r: t,
                theta,
                locus: locus * C::from_polar(1.0, -theta),
                w: start.w - 1.0,
                slope: f64::NAN,
            };
            self.sweep((n, end), (reached..n).rev(), offset, &mut best)?;
        }
        Ok(if self.lost || self.drift > DRIFT_LIMIT {
            Answer::Unsure(best)
        } else {
            Answer::Sure(best)
        })
    }

    /// Step `k` of `0..=n` round one period: the delay and the loop
    /// delayed by it. Step `n` is a whole period, the frame's input all from
    /// the value a period old.
    fn step(&self, k: usize) -> (f64, Evaluator) {
        let rho = self.basis.frames();
        let per_frame = self.splits.len();
        let (m, j) = if k == rho * per_frame {
            (rho - 1, per_frame)
        } else {
            (k / per_frame, k % per_frame)
        };
        let r = self.h * (m as f64 + j as f64 / per_frame as f64);
        let ev = match self.splits.get(j) {
            Some(g) => self.split(m, g),
            None => self.split(m, &vec![0.0; self.psi_j.len()]),
        };
        (r, ev)
    }

    /// Follows a crossover from `from` (at step `start`) through the steps
    /// `ks`, collecting the critical delays between them into `best`:
    /// `None` when it got through, else the last step reached (where the
    /// crossover was lost).
    fn sweep(
        &mut self,
        (start, from): (usize, Point),
        ks: impl Iterator<Item = usize>,
        offset: f64,
        best: &mut Option<f64>,
    ) -> Result<Option<usize>> {
        let mut prev = from;
        let mut reached = start;
        for k in ks {
            let (r, ev) = self.step(k);
            let Some(next) = self.follow_in(&ev, &prev, r, offset, STEP_TOLERANCE)? else {
                return Ok(Some(reached));
            };
            self.solutions(&prev, &next, offset, best)?;
            prev = next;
            reached = k;
        }
        Ok(None)
    }

    /// Every whole number of periods `q >= 0` that `w` (or `w` one phase
    /// turn either way) passes between two followed points: the critical
    /// delays there, refined in `r`, the smallest kept in `best`.
    fn solutions(
        &mut self,
        a: &Point,
        b: &Point,
        offset: f64,
        best: &mut Option<f64>,
    ) -> Result<()> {
        let t = self.period();
        for turn in [-1.0, 0.0, 1.0] {
            let fa = a.w - turn * 2.0 * PI / a.theta;
            let fb = b.w - turn * 2.0 * PI / b.theta;
            let (lo, hi) = (fa.min(fb), fa.max(fb));
            let first = lo.ceil().max(0.0);
            let mut q = first;
            while q <= hi {
                let tau = q * t;
                if best.is_some_and(|b| tau >= b) {
                    break;
                }
                let r = self.root((a, b), offset, turn, q)?;
                let tau = q * t + r;
                if best.is_none_or(|b| tau < b) {
                    *best = Some(tau);
                }
                q += 1.0;
            }
        }
        Ok(())
    }

    /// The `r` in `[a.r, b.r]` where `w - turn 2 pi / theta = q`, by
    /// regula falsi from the bracket, each probe following the crossover
    /// from the nearer end.
    fn root(&mut self, (a, b): (&Point, &Point), offset: f64, turn: f64, q: f64) -> Result<f64> {
        let g = |p: &Point| p.w - turn * 2.0 * PI / p.theta - q;
        let end = |p: &Point| Probe {
            t: p.r,
            g: g(p),
            at: *p,
        };
        let found = regula_falsi(end(a), end(b), 1e-12 * q.max(1.0), |r, from| {
            Ok(self.follow(from, r, offset)?.map(|p| end(&p)))
        })?;
        Ok(found.t)
    }
}
