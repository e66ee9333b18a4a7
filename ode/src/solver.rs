//! The integrator both methods share: state, limits, the error norm, the
//! initial step, step-size control and the interpolant of the last step.

use crate::{dopri5, rosenbrock, Error, Method, Rhs, Tolerances};

/// One accepted step, from `t0` to `t1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Where the step began.
    pub t0: f64,
    /// Where it ended (the solver's time now).
    pub t1: f64,
    /// Whether it ended on the limit it was given.
    pub at_limit: bool,
}

/// What the solver has done since it was made or restarted last.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected attempts.
    pub rejected: u64,
    /// Evaluations of the right-hand side.
    pub evaluations: u64,
    /// Jacobians formed (Rosenbrock only).
    pub jacobians: u64,
}

/// The work space of one method.
pub(crate) enum Work {
    Dopri5(dopri5::Work),
    Rosenbrock23(rosenbrock::Work),
}

/// An adaptive integrator of `dx = f(t, x)`, stepped by the caller.
pub struct Solver {
    pub(crate) tol: Tolerances,
    pub(crate) t: f64,
    pub(crate) x: Vec<f64>,
    /// `f(t, x)`, kept between steps (first same as last).
    pub(crate) f: Vec<f64>,
    /// The attempt's end state and its derivative.
    pub(crate) x_new: Vec<f64>,
    pub(crate) f_new: Vec<f64>,
    /// The next step size the controller proposes.
    h: f64,
    /// The last accepted step `[t0, t0 + h]`, valid after the first step.
    last: Option<(f64, f64)>,
    pub(crate) work: Work,
    pub(crate) stats: Stats,
}

/// Grows a step by at most this factor.
const GROW: f64 = 5.0;
/// Shrinks it by at most this factor.
const SHRINK: f64 = 0.2;
/// The controller's safety factor.
const SAFETY: f64 = 0.9;

impl Solver {
    /// A solver for `x0` at `t0`; evaluates `f` twice (the derivative at
    /// the start and one trial for the initial step, at a time no later
    /// than `limit`: an FMU may refuse a time past its stop time).
    pub fn new<R: Rhs>(
        method: Method,
        tol: Tolerances,
        t0: f64,
        x0: &[f64],
        limit: f64,
        rhs: &mut R,
    ) -> Result<Solver, Error<R::Error>> {
        let n = x0.len();
        if tol.atol.len() != n {
            return Err(Error::Input(format!(
                "{} absolute tolerances for {n} states",
                tol.atol.len()
            )));
        }
        let work = match method {
            Method::Dopri5 => Work::Dopri5(dopri5::Work::new(n)),
            Method::Rosenbrock23 => Work::Rosenbrock23(rosenbrock::Work::new(n)),
        };
        let mut s = Solver {
            tol,
            t: t0,
            x: x0.to_vec(),
            f: vec![0.0; n],
            x_new: vec![0.0; n],
            f_new: vec![0.0; n],
            h: 0.0,
            last: None,
            work,
            stats: Stats::default(),
        };
        s.restart(rhs, t0, x0, limit)?;
        Ok(s)
    }

    /// Starts again from `x` at `t` (after an event changed the states or
    /// the equations): the derivative is evaluated anew and the step size
    /// chosen again (its trial evaluation no later than `limit`); the last
    /// step's interpolant is gone.
    pub fn restart<R: Rhs>(
        &mut self,
        rhs: &mut R,
        t: f64,
        x: &[f64],
        limit: f64,
    ) -> Result<(), Error<R::Error>> {
        if x.len() != self.x.len() {
            return Err(Error::Input(format!(
                "{} states given to a solver of {}",
                x.len(),
                self.x.len()
            )));
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::Input(format!("state {i} is {v} at t = {t} s")));
        }
        if !t.is_finite() {
            return Err(Error::Input(format!("the start time {t} is not finite")));
        }
        self.t = t;
        self.x.copy_from_slice(x);
        self.last = None;
        self.eval(rhs, t, Which::Start)?;
        self.h = self.initial_step(rhs, limit)?;
        if let Work::Rosenbrock23(w) = &mut self.work {
            w.jacobian_current = false;
        }
        Ok(())
    }

    /// Evaluates the derivative at the solver's point again, keeping the
    /// step size: for a right-hand side that changed there (inputs held
    /// piecewise constant jump at communication points). The last step's
    /// interpolant is gone.
    pub fn refresh<R: Rhs>(&mut self, rhs: &mut R) -> Result<(), Error<R::Error>> {
        self.last = None;
        let t = self.t;
        self.eval(rhs, t, Which::Start)?;
        if let Work::Rosenbrock23(w) = &mut self.work {
            w.jacobian_current = false;
        }
        Ok(())
    }

    /// The solver's time: the end of the last accepted step.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The state at [`Solver::t`].
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The derivative at [`Solver::t`].
    pub fn derivative(&self) -> &[f64] {
        &self.f
    }

    /// The step size the controller would try next.
    pub fn next_step_size(&self) -> f64 {
        self.h
    }

    /// What the solver has done.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The last accepted step as `(t0, t1)`, over which
    /// [`Solver::interpolate`] answers; `None` before the first step and
    /// after a restart.
    pub fn last_step(&self) -> Option<(f64, f64)> {
        self.last.map(|(t0, h)| (t0, self.t.max(t0 + h)))
    }

    /// The state at `t` inside the last accepted step, from the method's
    /// interpolant, into `out`. Outside the step (or before any step) it
    /// answers the nearest end's value.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let Some((t0, h)) = self.last else {
            out.copy_from_slice(&self.x);
            return;
        };
        if t >= self.t {
            out.copy_from_slice(&self.x);
            return;
        }
        let theta = ((t - t0) / h).clamp(0.0, 1.0);
        match &self.work {
            Work::Dopri5(w) => w.interpolate(theta, out),
            Work::Rosenbrock23(w) => w.interpolate(h, theta, out),
        }
    }

    /// One accepted step from [`Solver::t`], never past `limit` (a step
    /// that would end just short of it is stretched or halved so that no
    /// sliver is left). Rejected attempts are retried with a smaller step.
    pub fn step<R: Rhs>(&mut self, rhs: &mut R, limit: f64) -> Result<Step, Error<R::Error>> {
        let remaining = limit - self.t;
        if remaining.is_nan() || remaining <= 0.0 {
            return Err(Error::Input(format!(
                "the step limit {limit} s is not after the solver's time {} s",
                self.t
            )));
        }
        let sliver = 16.0 * f64::EPSILON * self.t.abs().max(f64::MIN_POSITIVE);
        if remaining <= sliver {
            // A limit a few units in the last place away (two sums of the
            // same times rounded differently): one explicit Euler step,
            // exact to rounding, and no interpolant for it.
            let t0 = self.t;
            for (x, f) in self.x.iter_mut().zip(&self.f) {
                *x += remaining * f;
            }
            self.t = limit;
            self.last = None;
            self.stats.steps += 1;
            return Ok(Step {
                t0,
                t1: limit,
                at_limit: true,
            });
        }
        let mut h = self.h;
        let mut rejected = false;
        loop {
            let mut at_limit = false;
            if h >= remaining * (1.0 - 1e-9) {
                h = remaining;
                at_limit = true;
            } else if h > 0.5 * remaining {
                // Two even steps rather than a long one and a sliver.
                h = 0.5 * remaining;
            }
            let min = 16.0 * f64::EPSILON * self.t.abs().max(h.abs()).max(f64::MIN_POSITIVE);
            if h < min || !h.is_finite() {
                return Err(Error::StepTooSmall { t: self.t, h });
            }
            let t1 = if at_limit { limit } else { self.t + h };
            let err = self.attempt(rhs, t1 - self.t)?;
            let order = self.order();
            if err <= 1.0 {
                let factor = if err == 0.0 {
                    GROW
                } else {
                    (SAFETY * err.powf(-1.0 / (order + 1.0))).clamp(SHRINK, GROW)
                };
                // After a rejection the step does not grow at once.
                let factor = if rejected { factor.min(1.0) } else { factor };
                let t0 = self.t;
                let taken = t1 - t0;
                self.accept(t1, taken);
                self.stats.steps += 1;
                // A step clipped to the limit does not shrink the proposal.
                self.h = if at_limit && self.h > taken {
                    self.h.max(taken * factor)
                } else {
                    taken * factor
                };
                return Ok(Step { t0, t1, at_limit });
            }
            self.stats.rejected += 1;
            rejected = true;
            h = if err.is_finite() {
                (t1 - self.t) * (SAFETY * err.powf(-1.0 / (order + 1.0))).clamp(SHRINK, 1.0)
            } else {
                // A non-finite value in the attempt: try a much shorter step.
                (t1 - self.t) * SHRINK * SHRINK
            };
        }
    }

    /// The order of the solution the controller steers.
    fn order(&self) -> f64 {
        match self.work {
            Work::Dopri5(_) => 4.0,
            Work::Rosenbrock23(_) => 2.0,
        }
    }

    /// One attempt of length `h`: the end state into `x_new`, its
    /// derivative into `f_new`, and the scaled error norm (infinite when
    /// any value is not finite).
    fn attempt<R: Rhs>(&mut self, rhs: &mut R, h: f64) -> Result<f64, Error<R::Error>> {
        let mut work = std::mem::replace(&mut self.work, Work::Dopri5(dopri5::Work::new(0)));
        let r = match &mut work {
            Work::Dopri5(w) => w.attempt(self, rhs, h),
            Work::Rosenbrock23(w) => w.attempt(self, rhs, h),
        };
        self.work = work;
        r
    }

    /// Makes the attempt the solver's state.
    fn accept(&mut self, t1: f64, h: f64) {
        match &mut self.work {
            Work::Dopri5(w) => w.keep_dense(&self.x, &self.x_new, &self.f, &self.f_new, h),
            Work::Rosenbrock23(w) => w.keep_dense(&self.x),
        }
        self.last = Some((self.t, h));
        self.t = t1;
        std::mem::swap(&mut self.x, &mut self.x_new);
        std::mem::swap(&mut self.f, &mut self.f_new);
        if let Work::Rosenbrock23(w) = &mut self.work {
            w.jacobian_current = false;
        }
    }

    /// The weighted root-mean-square norm of `e` against the scale of
    /// `x` and `x_new`; infinite for a non-finite entry.
    pub(crate) fn norm(&self, e: &[f64]) -> f64 {
        let n = e.len().max(1) as f64;
        let mut sum = 0.0;
        for (i, e) in e.iter().enumerate() {
            let scale = self.tol.atol[i] + self.tol.rtol * self.x[i].abs().max(self.x_new[i].abs());
            let r = e / scale;
            sum += r * r;
        }
        let v = (sum / n).sqrt();
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    }

    /// Evaluates `f` at `t` and the state named by `which`, counted.
    pub(crate) fn eval<R: Rhs>(
        &mut self,
        rhs: &mut R,
        t: f64,
        which: Which,
    ) -> Result<(), Error<R::Error>> {
        match which {
            Which::Start => evaluate(&mut self.stats, rhs, t, &self.x, &mut self.f),
            Which::New => evaluate(&mut self.stats, rhs, t, &self.x_new, &mut self.f_new),
        }
    }

    /// Hairer, Norsett and Wanner's starting step: a first guess from the
    /// sizes of the state and its derivative, checked by one explicit Euler
    /// step's change of derivative.
    fn initial_step<R: Rhs>(&mut self, rhs: &mut R, limit: f64) -> Result<f64, Error<R::Error>> {
        let n = self.x.len();
        if n == 0 {
            return Ok(f64::INFINITY);
        }
        let scale = |s: &Solver, i: usize| s.tol.atol[i] + s.tol.rtol * s.x[i].abs();
        let rms = |s: &Solver, v: &dyn Fn(usize) -> f64| {
            ((0..n).map(|i| (v(i) / scale(s, i)).powi(2)).sum::<f64>() / n as f64).sqrt()
        };
        let d0 = rms(self, &|i| self.x[i]);
        let d1 = rms(self, &|i| self.f[i]);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        // Never evaluated past the limit.
        let room = limit - self.t;
        if room.is_nan() || room <= 0.0 {
            // Nowhere to try: the first step's own control takes over.
            return Ok(h0);
        }
        let h0 = h0.min(room);
        for i in 0..n {
            self.x_new[i] = self.x[i] + h0 * self.f[i];
        }
        let t = self.t;
        self.eval(rhs, t + h0, Which::New)?;
        let d2 = rms(self, &|i| self.f_new[i] - self.f[i]) / h0;
        let order = self.order() + 1.0;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / order)
        };
        let h = (100.0 * h0).min(h1);
        Ok(if h.is_finite() && h > 0.0 { h } else { 1e-6 })
    }
}

/// Evaluates `rhs` at `t` and `y` into `k`, counted in `stats`: every
/// evaluation either method makes goes through here.
pub(crate) fn evaluate<R: Rhs>(
    stats: &mut Stats,
    rhs: &mut R,
    t: f64,
    y: &[f64],
    k: &mut [f64],
) -> Result<(), Error<R::Error>> {
    stats.evaluations += 1;
    rhs.eval(t, y, k).map_err(Error::Rhs)
}

/// Which state an evaluation reads.
#[derive(Clone, Copy)]
pub(crate) enum Which {
    /// The accepted state `x`, into `f`.
    Start,
    /// The attempt's `x_new`, into `f_new`.
    New,
}
