//! Shampine and Reichelt's Rosenbrock method of order 2 with a
//! third-order error estimate (The MATLAB ODE Suite, SIAM J. Sci. Comput.
//! 18, 1997), L-stable, with its own second-order interpolant. Each step
//! forms a finite-difference Jacobian `J` and time derivative `T` at the
//! step's start, factors `W = I - h d J` once and solves three times; a
//! rejected attempt keeps `J` and `T` and factors again for the shorter
//! step. Evaluations per step: the system's size plus three.

use nalgebra::{DMatrix, DVector};

use crate::solver::{evaluate, Solver, Which};
use crate::{Error, Rhs};

/// `d = 1 / (2 + sqrt 2)`.
const D: f64 = 0.292_893_218_813_452_5;
/// `e32 = 6 + sqrt 2`.
const E32: f64 = 7.414_213_562_373_095;

/// The Jacobian, the stages and the interpolant of the last step.
pub(crate) struct Work {
    jac: DMatrix<f64>,
    /// `df/dt` at the step's start.
    dfdt: Vec<f64>,
    /// Whether `jac` and `dfdt` are those of the solver's current point.
    pub(crate) jacobian_current: bool,
    k1: DVector<f64>,
    k2: DVector<f64>,
    k3: DVector<f64>,
    f1: Vec<f64>,
    y: Vec<f64>,
    e: Vec<f64>,
    /// The last step's start state and stages, for the interpolant.
    y0: Vec<f64>,
    d1: Vec<f64>,
    d2: Vec<f64>,
}

impl Work {
    pub(crate) fn new(n: usize) -> Work {
        Work {
            jac: DMatrix::zeros(n, n),
            dfdt: vec![0.0; n],
            jacobian_current: false,
            k1: DVector::zeros(n),
            k2: DVector::zeros(n),
            k3: DVector::zeros(n),
            f1: vec![0.0; n],
            y: vec![0.0; n],
            e: vec![0.0; n],
            y0: vec![0.0; n],
            d1: vec![0.0; n],
            d2: vec![0.0; n],
        }
    }

    /// `J` by forward differences, one column per state, and `T` by a
    /// forward difference in time no longer than the step (so that no
    /// evaluation falls past the step's end).
    fn jacobian<R: Rhs>(
        &mut self,
        s: &mut Solver,
        rhs: &mut R,
        h: f64,
    ) -> Result<(), Error<R::Error>> {
        let n = s.x.len();
        let sqrt_eps = f64::EPSILON.sqrt();
        self.y.copy_from_slice(&s.x);
        for j in 0..n {
            // Scaled by the state's size, or by the size the tolerances
            // say is significant for it.
            let scale = s.x[j].abs().max(s.tol.atol()[j] / s.tol.rtol());
            let mut delta = sqrt_eps * scale.max(f64::MIN_POSITIVE.sqrt());
            // The difference actually represented.
            let moved = s.x[j] + delta;
            delta = moved - s.x[j];
            self.y[j] = moved;
            evaluate(&mut s.stats, rhs, s.t, &self.y, &mut self.f1)?;
            self.y[j] = s.x[j];
            for i in 0..n {
                self.jac[(i, j)] = (self.f1[i] - s.f[i]) / delta;
            }
        }
        let dt = (sqrt_eps * s.t.abs().max(h)).min(h);
        let dt = (s.t + dt) - s.t;
        evaluate(&mut s.stats, rhs, s.t + dt, &s.x, &mut self.f1)?;
        for i in 0..n {
            self.dfdt[i] = (self.f1[i] - s.f[i]) / dt;
        }
        s.stats.jacobians += 1;
        self.jacobian_current = true;
        Ok(())
    }

    /// One attempt of length `h` from the solver's state; an infinite
    /// error when `W` is singular (the step is then retried shorter).
    pub(crate) fn attempt<R: Rhs>(
        &mut self,
        s: &mut Solver,
        rhs: &mut R,
        h: f64,
    ) -> Result<f64, Error<R::Error>> {
        let n = s.x.len();
        if !self.jacobian_current {
            self.jacobian(s, rhs, h)?;
        }
        let w = DMatrix::<f64>::identity(n, n) - &self.jac * (h * D);
        let lu = w.lu();
        let hd = h * D;
        // k1 = W \ (F0 + h d T)
        for i in 0..n {
            self.k1[i] = s.f[i] + hd * self.dfdt[i];
        }
        if !lu.solve_mut(&mut self.k1) {
            return Ok(f64::INFINITY);
        }
        // F1 = f(t + h/2, y + h/2 k1)
        for i in 0..n {
            self.y[i] = s.x[i] + 0.5 * h * self.k1[i];
        }
        evaluate(&mut s.stats, rhs, s.t + 0.5 * h, &self.y, &mut self.f1)?;
        // k2 = W \ (F1 - k1) + k1
        for i in 0..n {
            self.k2[i] = self.f1[i] - self.k1[i];
        }
        lu.solve_mut(&mut self.k2);
        self.k2 += &self.k1;
        // y_new = y + h k2, F2 = f(t + h, y_new)
        for i in 0..n {
            s.x_new[i] = s.x[i] + h * self.k2[i];
        }
        s.eval(rhs, s.t + h, Which::New)?;
        // k3 = W \ (F2 - e32 (k2 - F1) - 2 (k1 - F0) + h d T)
        for i in 0..n {
            self.k3[i] = s.f_new[i] - E32 * (self.k2[i] - self.f1[i]) - 2.0 * (self.k1[i] - s.f[i])
                + hd * self.dfdt[i];
        }
        lu.solve_mut(&mut self.k3);
        for i in 0..n {
            self.e[i] = h / 6.0 * (self.k1[i] - 2.0 * self.k2[i] + self.k3[i]);
        }
        Ok(s.norm(&self.e))
    }

    /// Keeps what the interpolant of the step just accepted needs (`x`,
    /// its start state, and the stages).
    pub(crate) fn keep_dense(&mut self, x: &[f64]) {
        self.y0.copy_from_slice(x);
        self.d1.copy_from_slice(self.k1.as_slice());
        self.d2.copy_from_slice(self.k2.as_slice());
    }

    /// The state at fraction `theta` of the last step of length `h`:
    /// `y0 + h (theta (1 - theta) k1 + theta (theta - 2 d) k2) / (1 - 2 d)`.
    pub(crate) fn interpolate(&self, h: f64, theta: f64, out: &mut [f64]) {
        let a = theta * (1.0 - theta) / (1.0 - 2.0 * D);
        let b = theta * (theta - 2.0 * D) / (1.0 - 2.0 * D);
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.y0[i] + h * (a * self.d1[i] + b * self.d2[i]);
        }
    }
}
