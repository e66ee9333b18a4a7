//! Where in an accepted step an event indicator changed its domain:
//! regula falsi on the step's interpolant with the Illinois modification,
//! over all indicators at once (the earliest crossing wins), to
//! [`Integrator::event_resolution`].

use ode::{Solver, Step};

use super::advance::{crossed, place};
use super::{Integrator, MeError};
use crate::import::Instance;

/// Iterations of the search, far more than regula falsi needs (each
/// Illinois pair at least halves the bracket in the worst case).
const MAX_ITERATIONS: usize = 200;

impl Integrator {
    /// The first time in `step` at which an indicator is in a domain
    /// other than at the step's start (`self.z`), given the indicators at
    /// its end (`self.z_work`); `None` when none changed. The FMU is left
    /// at some point inside the step.
    pub(super) fn locate(
        &mut self,
        inst: &mut Instance,
        solver: &Solver,
        step: Step,
    ) -> Result<Option<f64>, MeError> {
        let any = |a: &[f64], b: &[f64]| a.iter().zip(b).any(|(a, b)| crossed(*a, *b));
        if !any(&self.z, &self.z_work) {
            return Ok(None);
        }
        let (mut ta, mut tb) = (step.t0, step.t1);
        // The indicators at the ends; the secant weights (halved on the
        // side kept twice in a row, Illinois' rule).
        let mut za = self.z.clone();
        let mut zb = self.z_work.clone();
        let (mut wa, mut wb) = (za.clone(), zb.clone());
        let mut zm = vec![0.0; za.len()];
        let mut x = vec![0.0; self.states()];
        // Which end moved last: -1 the left, 1 the right.
        let mut last = 0;
        for _ in 0..MAX_ITERATIONS {
            let width = tb - ta;
            if width <= Self::event_resolution(tb) {
                break;
            }
            // The earliest secant root among the indicators that cross.
            let mut fraction: f64 = 1.0;
            for i in 0..za.len() {
                if crossed(za[i], zb[i]) {
                    let d = wa[i] - wb[i];
                    let f = if d != 0.0 { wa[i] / d } else { 0.5 };
                    fraction = fraction.min(if f.is_finite() { f } else { 0.5 });
                }
            }
            // Strictly inside, clear of the ends by a little.
            let fraction = fraction.clamp(0.01, 0.99);
            let tm = ta + fraction * width;
            solver.interpolate(tm, &mut x);
            place(inst, tm, &x)?;
            inst.get_event_indicators(&mut zm)?;
            if any(&za, &zm) {
                tb = tm;
                zb.copy_from_slice(&zm);
                wb.copy_from_slice(&zm);
                if last == 1 {
                    wa.iter_mut().for_each(|w| *w *= 0.5);
                }
                last = 1;
            } else {
                ta = tm;
                za.copy_from_slice(&zm);
                wa.copy_from_slice(&zm);
                if last == -1 {
                    wb.iter_mut().for_each(|w| *w *= 0.5);
                }
                last = -1;
            }
        }
        Ok(Some(tb))
    }
}
