//! The loop of a [`MultirateLaw`] stepped symbolically over one program
//! period: every quantity is a linear map of a column space the caller
//! chooses (the state at the start of the period, the commands, and
//! whatever else the caller injects), so one stepper serves the closed
//! loop ([`ClosedLoopProgram`]) and the loops broken or delayed at one
//! input that the margins need ([`crate::margins`]).

use nalgebra::DMatrix;

use super::MultirateLaw;
use crate::c2d::phi_psi;
use crate::error::Result;
use crate::statespace::Continuous;

/// The law's side of the loop, frame by frame, over a column space of
/// `cols` columns.
pub(crate) struct Frames<'a> {
    law: &'a MultirateLaw,
    cols: usize,
    /// Column of `v(0)` when the commands are part of the space: `v(k)`
    /// then occupies the `p` columns from `at + k p`.
    commands_at: Option<usize>,
}

/// What the stepper ends a program period with.
pub(crate) struct PeriodEnd {
    /// The plant state after the last frame.
    pub x: DMatrix<f64>,
    /// The inputs computed but not yet applied, `u(rho - d) .. u(rho - 1)`,
    /// the pending slots of the next period in order.
    pub pending: Vec<DMatrix<f64>>,
}

impl<'a> Frames<'a> {
    pub(crate) fn new(law: &'a MultirateLaw, cols: usize, commands_at: Option<usize>) -> Self {
        Frames {
            law,
            cols,
            commands_at,
        }
    }

    /// Steps one program period from the plant state `x0` and the pending
    /// inputs `pending` (`u(-d) .. u(-1)`, `d` the law's delay), all maps
    /// of the column space. `advance(k, x, dac)` returns the plant state
    /// after frame `k` from the state at its start and the converter
    /// outputs held during it (inputs x cols), which is where a caller
    /// breaks or delays an input.
    pub(crate) fn run(
        &self,
        x0: DMatrix<f64>,
        pending: &[DMatrix<f64>],
        mut advance: impl FnMut(usize, &DMatrix<f64>, &DMatrix<f64>) -> Result<DMatrix<f64>>,
    ) -> Result<PeriodEnd> {
        let law = self.law;
        let (m, p, cols) = (law.inputs, law.commands, self.cols);
        let (rho, d) = (law.frames, law.delay_frames);
        let mut x = x0;
        let mut held = vec![DMatrix::<f64>::zeros(m, cols); law.groups.len()];
        let mut computed: Vec<DMatrix<f64>> = Vec::with_capacity(rho);
        let mut dac = DMatrix::<f64>::zeros(m, cols);
        let applied = |k: usize, computed: &[DMatrix<f64>]| -> DMatrix<f64> {
            if k >= d {
                computed[k - d].clone()
            } else {
                pending[k].clone()
            }
        };
        for k in 0..rho {
            for (g, group) in law.groups.iter().enumerate() {
                if k % group.multiple == 0 {
                    let mut c = -&group.gain * &x;
                    if let Some(at) = self.commands_at {
                        let mut block = c.view_mut((0, at + k * p), (m, p));
                        block += &group.mixing;
                    }
                    held[g] = c;
                }
            }
            let u = held.iter().fold(DMatrix::zeros(m, cols), |acc, c| acc + c);
            computed.push(u);
            let now = applied(k, &computed);
            // Converter hold: input i follows the law only at its own
            // frames. Every input updates at frame 0, so nothing is carried
            // across program periods.
            for i in 0..m {
                if k % law.hold[i] == 0 {
                    dac.row_mut(i).copy_from(&now.row(i));
                }
            }
            x = advance(k, &x, &dac)?;
        }
        let pending = (0..d).map(|j| applied(rho + j, &computed)).collect();
        Ok(PeriodEnd { x, pending })
    }
}

/// The loop closed by a [`MultirateLaw`] over one program period:
/// `z(rho) = Phi_cl z(0) + Gamma_cl [v(0); v(1); ...; v(rho-1)]`, where
/// `z = [x; u(-d); ...; u(-1)]` holds the plant state followed by the
/// inputs already computed but not yet applied (none without delay), and
/// `v(k)` is the command at base frame `k`; a group reads `v(k)` only at
/// its own update frames.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoopProgram {
    /// Closed-loop transition over one program period.
    pub phi_cl: DMatrix<f64>,
    /// Stacked commands to the state at the end of the program period.
    pub gamma_cl: DMatrix<f64>,
    /// Base frames per program period.
    pub frames: usize,
    /// Program period in seconds.
    pub period: f64,
}

/// The unit maps of `z(0) = [x; u(-d); ...; u(-1)]` in a column space
/// that starts with it: the plant state and the pending slots.
pub(crate) fn unit_start(law: &MultirateLaw, cols: usize) -> (DMatrix<f64>, Vec<DMatrix<f64>>) {
    let (n, m) = (law.states, law.inputs);
    let mut x0 = DMatrix::zeros(n, cols);
    x0.view_mut((0, 0), (n, n)).fill_with_identity();
    let pending = (0..law.delay_frames)
        .map(|j| {
            let mut slot = DMatrix::zeros(m, cols);
            slot.view_mut((0, n + j * m), (m, m)).fill_with_identity();
            slot
        })
        .collect();
    (x0, pending)
}

/// Stacks a period's end into the rows of `z`: the plant state, then the
/// pending slots.
pub(crate) fn stack_end(end: &PeriodEnd, rows: usize) -> DMatrix<f64> {
    let (n, cols) = end.x.shape();
    let mut z = DMatrix::zeros(rows, cols);
    z.view_mut((0, 0), (n, cols)).copy_from(&end.x);
    let mut r = n;
    for slot in &end.pending {
        z.view_mut((r, 0), slot.shape()).copy_from(slot);
        r += slot.nrows();
    }
    z
}

impl ClosedLoopProgram {
    /// Builds the closed-loop program model of `plant` under `law`.
    pub fn new(plant: &Continuous, law: &MultirateLaw) -> Result<Self> {
        law.check_plant(plant)?;
        let (phi, psi) = phi_psi(plant.a(), plant.b(), law.base_period)?;
        let (n, m, p) = (law.states, law.inputs, law.commands);
        let (rho, d) = (law.frames, law.delay_frames);
        let nz = n + d * m;
        let nv = rho * p;
        let (x0, pending) = unit_start(law, nz + nv);
        let end = Frames::new(law, nz + nv, Some(nz))
            .run(x0, &pending, |_, x, dac| Ok(&phi * x + &psi * dac))?;
        let all = stack_end(&end, nz);
        Ok(ClosedLoopProgram {
            phi_cl: all.columns(0, nz).into_owned(),
            gamma_cl: all.columns(nz, nv).into_owned(),
            frames: rho,
            period: rho as f64 * law.base_period,
        })
    }
}
