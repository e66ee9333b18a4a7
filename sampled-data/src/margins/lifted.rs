//! The broken loop as the searches evaluate it: the lifted return ratio
//! reduced to the values the loop signal really takes, with any extra
//! delay of less than a program period folded in, evaluated at one point
//! without allocating.
//!
//! **Reduction.** The law's output for the broken input is held by its
//! converter over `hold` frames, so the `rho x rho` lifted loop repeats
//! each row `hold` times: `L = E R L`, with `E` repeating and `R` taking
//! the first row of each hold. Its nonzero eigenvalues are those of the
//! `p x p` loop `R L E` (`p = rho / hold`), whose input is one value per
//! hold: the characteristic loci, the gains that close `det(I + k L)`
//! and everything the margins measure are the same, and a held input
//! (the F-4E thrust, held 4 frames) becomes a scalar loop.
//!
//! **Delay.** An extra transport delay `r = m h + d` (`m` whole base
//! frames, `0 <= d < h`, `r` less than a program period) makes the plant
//! see in frame `k` the value of frame `k - m - 1` for `d` seconds and
//! that of frame `k - m` for `h - d`. The plant's response to a value fed
//! in a frame is linear in the vector it enters the state with, so the
//! lifted realisation is built once per basis vector `e_i` of the plant
//! state (`B_i`, `D_i`), and the delayed loop is `L_r = (sum g_i L_i) S_m
//! + (sum g'_i L_i) S_{m+1}`, where `g = G(h - d)` and `g' = psi_j - g`
//! split the frame's input vector and `S_m` shifts the frames by `m`
//! (`Z^-1` where the shift crosses into the previous period). So
//! `L_r(Z) = C (Z I - A)^-1 (B0 + B1 / Z) + D0 + D1 / Z`, with no state
//! added: the values from the previous period are what `1 / Z` stands for.

use nalgebra::DMatrix;

use super::small;
use super::C;
use crate::{Error, Result};

/// `L(Z) = C (Z I - A)^-1 (B0 + B1 / Z) + D0 + D1 / Z`, `p x p`, real
/// row-major parts.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Evaluator {
    nz: usize,
    p: usize,
    a: Vec<f64>,
    b0: Vec<f64>,
    b1: Vec<f64>,
    c: Vec<f64>,
    d0: Vec<f64>,
    d1: Vec<f64>,
}

/// Buffers one evaluation works in.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    m: Vec<C>,
    x: Vec<C>,
    l: Vec<C>,
    /// The loci of the last [`Evaluator::loci`] call.
    pub loci: Vec<C>,
    /// Those of the call before, the next one's hints.
    hints: Vec<C>,
}

/// The lifted loop's realisation per basis vector of the plant state, from
/// which every delayed (and the undelayed) reduced loop is assembled.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Basis {
    /// The period's transition, `nz x nz`.
    pub a: DMatrix<f64>,
    /// Per plant state `i`: the period's end state for a unit value fed
    /// along `e_i` in each frame, `nz x rho`.
    pub b: Vec<DMatrix<f64>>,
    /// The law's output for the input per frame, from the period's start
    /// state (`rho x nz`, sign of the return ratio).
    pub c: DMatrix<f64>,
    /// As `b`, to the law's outputs, `rho x rho`.
    pub d: Vec<DMatrix<f64>>,
    /// Frames the broken input's converter holds its value.
    pub hold: usize,
}

impl Basis {
    /// Frames per period.
    pub fn frames(&self) -> usize {
        self.c.nrows()
    }

    /// The reduced loop with the frame's input vector split into `g_new`
    /// (the value of `m` frames ago) and `g_old` (that of `m + 1` frames
    /// ago), `m < rho`; `g_new = psi_j`, `g_old = 0`, `m = 0` is the loop
    /// itself.
    pub fn reduced(&self, m: usize, g_new: &[f64], g_old: &[f64]) -> Evaluator {
        let rho = self.frames();
        let nz = self.a.nrows();
        let hold = self.hold;
        let p = rho / hold;
        let mut e = Evaluator {
            nz,
            p,
            a: (0..nz * nz).map(|k| self.a[(k / nz, k % nz)]).collect(),
            b0: vec![0.0; nz * p],
            b1: vec![0.0; nz * p],
            c: (0..p * nz)
                .map(|k| self.c[((k / nz) * hold, k % nz)])
                .collect(),
            d0: vec![0.0; p * p],
            d1: vec![0.0; p * p],
        };
        for (g, shift) in [(g_new, m), (g_old, m + 1)] {
            for (i, &gi) in g.iter().enumerate() {
                if gi == 0.0 {
                    continue;
                }
                let (bi, di) = (&self.b[i], &self.d[i]);
                // Frame l of the loop signal (block l / hold) feeds frame
                // l + shift, in this period or, past its end, the next.
                for l in 0..rho {
                    let block = l / hold;
                    let (k, late) = if l + shift < rho {
                        (l + shift, false)
                    } else {
                        (l + shift - rho, true)
                    };
                    let (bt, dt) = if late {
                        (&mut e.b1, &mut e.d1)
                    } else {
                        (&mut e.b0, &mut e.d0)
                    };
                    for r in 0..nz {
                        bt[r * p + block] += gi * bi[(r, k)];
                    }
                    for r in 0..p {
                        dt[r * p + block] += gi * di[(r * hold, k)];
                    }
                }
            }
        }
        e
    }
}

impl Evaluator {
    /// `L(z)` into `s.l` (`p x p`, row-major).
    fn at(&self, z: C, s: &mut Scratch) -> Result<()> {
        let (nz, p) = (self.nz, self.p);
        s.m.clear();
        s.m.extend(self.a.iter().map(|&v| C::new(-v, 0.0)));
        for i in 0..nz {
            s.m[i * nz + i] += z;
        }
        let zi = C::new(1.0, 0.0) / z;
        s.x.clear();
        s.x.extend(
            self.b0
                .iter()
                .zip(&self.b1)
                .map(|(&u, &v)| C::new(u, 0.0) + zi * v),
        );
        small::solve(nz, &mut s.m, p, &mut s.x)
            .ok_or_else(|| Error::invalid("frequency response", format!("a pole lies at {z}")))?;
        s.l.clear();
        for i in 0..p {
            for j in 0..p {
                let mut v = C::new(self.d0[i * p + j], 0.0) + zi * self.d1[i * p + j];
                for k in 0..nz {
                    v += s.x[k * p + j] * self.c[i * nz + k];
                }
                s.l.push(v);
            }
        }
        Ok(())
    }

    /// The loci at `z` into `s.loci`.
    pub fn loci(&self, z: C, s: &mut Scratch) -> Result<()> {
        self.at(z, s)?;
        std::mem::swap(&mut s.loci, &mut s.hints);
        small::eigenvalues(self.p, &mut s.l, &s.hints, &mut s.loci)
    }

    /// The loci at `z` where `L` is real (`z = +-1`): a real locus comes
    /// out exactly real, as the crossing counts need.
    pub fn real_loci(&self, z: f64, s: &mut Scratch) -> Result<Vec<C>> {
        self.at(C::new(z, 0.0), s)?;
        let p = self.p;
        let l = DMatrix::from_fn(p, p, |i, j| s.l[i * p + j].re);
        crate::c2d::eigenvalues(&l, "L(+-1)")
    }
}
