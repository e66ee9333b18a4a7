//! Dormand and Prince's explicit Runge-Kutta pair of orders 5 and 4
//! (1980), propagating the fifth-order solution, with the continuous
//! extension of order 4 given by Hairer, Norsett and Wanner (Solving
//! Ordinary Differential Equations I, II.6). Seven stages, the last one
//! the next step's first (first same as last): six evaluations a step.

use crate::solver::{evaluate, Solver, Which};
use crate::{Error, Rhs};

// The Butcher tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// The fifth-order weights (the seventh stage's row).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth-order minus fourth-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// The continuous extension's fifth coefficient.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Stages, the error vector and the interpolant of the last step.
pub(crate) struct Work {
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    k5: Vec<f64>,
    k6: Vec<f64>,
    y: Vec<f64>,
    e: Vec<f64>,
    /// The interpolant's five coefficient vectors, one after another.
    dense: Vec<f64>,
}

impl Work {
    pub(crate) fn new(n: usize) -> Work {
        Work {
            k2: vec![0.0; n],
            k3: vec![0.0; n],
            k4: vec![0.0; n],
            k5: vec![0.0; n],
            k6: vec![0.0; n],
            y: vec![0.0; n],
            e: vec![0.0; n],
            dense: vec![0.0; 5 * n],
        }
    }

    /// One attempt of length `h` from the solver's state.
    pub(crate) fn attempt<R: Rhs>(
        &mut self,
        s: &mut Solver,
        rhs: &mut R,
        h: f64,
    ) -> Result<f64, Error<R::Error>> {
        let n = s.x.len();
        let t = s.t;
        let (x, k1) = (&s.x, &s.f);
        for i in 0..n {
            self.y[i] = x[i] + h * A21 * k1[i];
        }
        evaluate(&mut s.stats, rhs, t + C2 * h, &self.y, &mut self.k2)?;
        let (x, k1) = (&s.x, &s.f);
        for i in 0..n {
            self.y[i] = x[i] + h * (A31 * k1[i] + A32 * self.k2[i]);
        }
        evaluate(&mut s.stats, rhs, t + C3 * h, &self.y, &mut self.k3)?;
        let (x, k1) = (&s.x, &s.f);
        for i in 0..n {
            self.y[i] = x[i] + h * (A41 * k1[i] + A42 * self.k2[i] + A43 * self.k3[i]);
        }
        evaluate(&mut s.stats, rhs, t + C4 * h, &self.y, &mut self.k4)?;
        let (x, k1) = (&s.x, &s.f);
        for i in 0..n {
            self.y[i] =
                x[i] + h * (A51 * k1[i] + A52 * self.k2[i] + A53 * self.k3[i] + A54 * self.k4[i]);
        }
        evaluate(&mut s.stats, rhs, t + C5 * h, &self.y, &mut self.k5)?;
        let (x, k1) = (&s.x, &s.f);
        for i in 0..n {
            self.y[i] = x[i]
                + h * (A61 * k1[i]
                    + A62 * self.k2[i]
                    + A63 * self.k3[i]
                    + A64 * self.k4[i]
                    + A65 * self.k5[i]);
        }
        evaluate(&mut s.stats, rhs, t + h, &self.y, &mut self.k6)?;
        for i in 0..n {
            s.x_new[i] = s.x[i]
                + h * (B1 * s.f[i]
                    + B3 * self.k3[i]
                    + B4 * self.k4[i]
                    + B5 * self.k5[i]
                    + B6 * self.k6[i]);
        }
        s.eval(rhs, t + h, Which::New)?;
        for i in 0..n {
            self.e[i] = h
                * (E1 * s.f[i]
                    + E3 * self.k3[i]
                    + E4 * self.k4[i]
                    + E5 * self.k5[i]
                    + E6 * self.k6[i]
                    + E7 * s.f_new[i]);
        }
        Ok(s.norm(&self.e))
    }

    /// Keeps the interpolant of the step just accepted (`x` to `x_new`,
    /// derivatives `f` and `f_new`, length `h`); the stages are still the
    /// step's.
    pub(crate) fn keep_dense(
        &mut self,
        x: &[f64],
        x_new: &[f64],
        f: &[f64],
        f_new: &[f64],
        h: f64,
    ) {
        let n = x.len();
        let (r1, rest) = self.dense.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let (r4, r5) = rest.split_at_mut(n);
        for i in 0..n {
            let diff = x_new[i] - x[i];
            let bspl = h * f[i] - diff;
            r1[i] = x[i];
            r2[i] = diff;
            r3[i] = bspl;
            r4[i] = diff - h * f_new[i] - bspl;
            r5[i] = h
                * (D1 * f[i]
                    + D3 * self.k3[i]
                    + D4 * self.k4[i]
                    + D5 * self.k5[i]
                    + D6 * self.k6[i]
                    + D7 * f_new[i]);
        }
    }

    /// The state at fraction `theta` of the last step.
    pub(crate) fn interpolate(&self, theta: f64, out: &mut [f64]) {
        let n = out.len();
        let r = |j: usize, i: usize| self.dense[j * n + i];
        let theta1 = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            *o = r(0, i)
                + theta * (r(1, i) + theta1 * (r(2, i) + theta * (r(3, i) + theta1 * r(4, i))));
        }
    }
}
