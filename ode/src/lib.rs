//! # ode: adaptive integrators with dense output
//!
//! ## Design note
//!
//! The master runs a Model Exchange FMU by integrating the state
//! derivatives the FMU reports. What that needs from an integrator is
//! narrower than a general ODE library offers, and more exact about some
//! things:
//!
//! - **one step at a time**, never past a limit the caller gives (the next
//!   time event, the stop time, the next communication point when inputs
//!   change there), so that the caller can call
//!   `fmi2CompletedIntegratorStep` and read the event indicators after
//!   every accepted step;
//! - **dense output** over the last accepted step, to locate where an
//!   event indicator changed sign and to give values at communication
//!   points the step passed over;
//! - **a restart** from new states after an event;
//! - a right-hand side that is a **fallible, mutable** callback (it calls
//!   into the FMU: `fmi2SetTime`, `fmi2SetContinuousStates`,
//!   `fmi2GetDerivatives`), whose error comes back unchanged.
//!
//! Two methods, both with error control per component (`atol_i + rtol
//! |x_i|`) and the root-mean-square norm:
//!
//! - [`Method::Dopri5`]: Dormand and Prince's explicit 5(4) pair with
//!   first-same-as-last, local extrapolation and Hairer's fourth-order
//!   continuous extension (six evaluations a step). The default: accurate
//!   and cheap on the non-stiff systems flight dynamics gives.
//! - [`Method::Rosenbrock23`]: Shampine and Reichelt's L-stable
//!   Rosenbrock (W-)method of order 2 with a third-order error estimate
//!   and its own interpolant, over a finite-difference Jacobian (the FMU
//!   need not give directional derivatives) and an LU factorisation
//!   (nalgebra). For stiff systems, where the explicit pair's step is
//!   bounded by stability rather than accuracy.
//!
//! The step-size controller, the norm, the initial step and the limits are
//! shared ([`Solver`]); each method is one attempted step and its
//! interpolant (`dopri5.rs`, `rosenbrock.rs`).
//!
//! Nothing here panics on the caller's input: dimensions and tolerances
//! are checked in [`Solver::new`], non-finite values from the right-hand
//! side reject the step, and a step that shrinks below the resolution of
//! time is [`Error::StepTooSmall`].
//!
//! ## Example
//!
//! ```
//! use ode::{Method, Solver, Tolerances};
//!
//! // x' = -x from x(0) = 1, to t = 1.
//! let mut rhs = |_t: f64, x: &[f64], dx: &mut [f64]| -> Result<(), ()> {
//!     dx[0] = -x[0];
//!     Ok(())
//! };
//! let tol = Tolerances::new(1e-10, vec![1e-12]).unwrap();
//! let mut s = Solver::new(Method::Dopri5, tol, 0.0, &[1.0], 1.0, &mut rhs).unwrap();
//! while s.t() < 1.0 {
//!     s.step(&mut rhs, 1.0).unwrap();
//! }
//! assert!((s.x()[0] - (-1.0f64).exp()).abs() < 1e-9);
//! ```

#![forbid(unsafe_code)]

mod dopri5;
mod rosenbrock;
mod solver;

pub use solver::{Solver, Stats, Step};

use thiserror::Error;

/// The right-hand side `dx = f(t, x)`: writes the derivatives for time
/// `t` and state `x` into `dx` (both of the system's length), or fails
/// with the caller's error, which the solver returns unchanged.
pub trait Rhs {
    /// The caller's error.
    type Error;
    /// Evaluates `f(t, x)` into `dx`.
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), Self::Error>;
}

impl<E, F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>> Rhs for F {
    type Error = E;
    fn eval(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), E> {
        self(t, x, dx)
    }
}

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Dormand-Prince 5(4), explicit, with a fourth-order interpolant.
    #[default]
    Dopri5,
    /// Shampine-Reichelt Rosenbrock 2(3), L-stable, for stiff systems.
    Rosenbrock23,
}

impl Method {
    /// The name a user gives: `dopri5` or `rosenbrock23`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Rosenbrock23 => "rosenbrock23",
        }
    }

    /// The method called `name`, as [`Method::name`] spells it.
    pub fn from_name(name: &str) -> Option<Method> {
        [Method::Dopri5, Method::Rosenbrock23]
            .into_iter()
            .find(|m| m.name() == name)
    }
}

/// Error tolerances: a relative one for every component and an absolute
/// one per component.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    rtol: f64,
    atol: Vec<f64>,
}

impl Tolerances {
    /// `rtol` in (0, 1) and one `atol` per state, each finite and
    /// positive.
    pub fn new(rtol: f64, atol: Vec<f64>) -> Result<Tolerances, ToleranceError> {
        if !(rtol > 0.0 && rtol < 1.0) {
            return Err(ToleranceError(format!(
                "the relative tolerance {rtol} must be in (0, 1)"
            )));
        }
        if let Some((i, a)) = atol
            .iter()
            .enumerate()
            .find(|(_, a)| !(a.is_finite() && **a > 0.0))
        {
            return Err(ToleranceError(format!(
                "the absolute tolerance of state {i} is {a}; it must be finite and positive"
            )));
        }
        Ok(Tolerances { rtol, atol })
    }

    /// The relative tolerance.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    /// The absolute tolerances, one per state.
    pub fn atol(&self) -> &[f64] {
        &self.atol
    }
}

/// Tolerances that cannot steer a solver, and why.
#[derive(Debug, Error, PartialEq)]
#[error("{0}")]
pub struct ToleranceError(pub String);

/// Why the solver stopped.
#[derive(Debug, Error, PartialEq)]
pub enum Error<E> {
    /// The right-hand side failed; its error, unchanged.
    #[error("the right-hand side failed")]
    Rhs(E),
    /// The state and the tolerances disagree in length, or the initial
    /// state is not finite.
    #[error("{0}")]
    Input(String),
    /// The step needed for the tolerance fell below what time resolves.
    #[error(
        "the step size fell to {h:e} s at t = {t} s, below what time resolves there: \
         the system is singular, discontinuous or too stiff for this method"
    )]
    StepTooSmall {
        /// Where.
        t: f64,
        /// The step tried last.
        h: f64,
    },
}
