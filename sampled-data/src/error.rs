//! The one error type of the numerical core.
//!
//! Every public function that can meet bad input returns [`Result`]. Each
//! variant names the thing at fault (`what`) so a caller several layers up,
//! an FMU reading a config file or the CLI, can pass the message on as it
//! is without having to add context that only this crate knows.

use thiserror::Error;

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// What went wrong, with enough detail to find the offending input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A matrix does not have the shape its role requires.
    #[error("{what} must be {expected}, but is {rows}x{cols}")]
    Dimension {
        /// The matrix at fault, e.g. `"B"`.
        what: String,
        /// The shape it should have, in words, e.g. `"4x2 (states x inputs)"`.
        expected: String,
        /// Rows it has.
        rows: usize,
        /// Columns it has.
        cols: usize,
    },
    /// A matrix or scalar holds NaN or an infinity.
    #[error("{what}[{row},{col}] is not finite ({value})")]
    NonFinite {
        /// The matrix at fault.
        what: String,
        /// 0-based row of the first bad entry.
        row: usize,
        /// 0-based column of the first bad entry.
        col: usize,
        /// The entry itself.
        value: f64,
    },
    /// A matrix that must be inverted is singular to working precision.
    #[error("{what} is singular to working precision{detail}")]
    Singular {
        /// The matrix that could not be inverted, e.g. `"I + Phi"`.
        what: String,
        /// Why that matters here (may be empty), starting with `": "`.
        detail: String,
    },
    /// An iterative algorithm stopped before converging.
    #[error("{what} did not converge within {iterations} iterations")]
    NoConvergence {
        /// The algorithm, e.g. `"real Schur decomposition of A"`.
        what: String,
        /// The iteration limit that was reached.
        iterations: usize,
    },
    /// A period or time step is zero, negative or not finite.
    #[error("{what} must be a positive finite number of seconds, got {value}")]
    NonPositivePeriod {
        /// The period at fault, e.g. `"sampling period h"`.
        what: String,
        /// The value given.
        value: f64,
    },
    /// A period is not an integer multiple of the base period.
    #[error("{what} = {period} s is not a positive integer multiple of the base period {base} s (ratio {ratio})")]
    NonIntegerRatio {
        /// The period at fault.
        what: String,
        /// The period given.
        period: f64,
        /// The base period it should be a multiple of.
        base: f64,
        /// The ratio period / base that is not an integer.
        ratio: f64,
    },
    /// A continuous pole cannot be recovered from its discrete image
    /// because sampling folded it onto another one.
    #[error("{what}: {reason}")]
    NyquistAmbiguity {
        /// The pole or matrix concerned.
        what: String,
        /// Why the inverse map is not unique.
        reason: String,
    },
    /// Any other argument outside its domain (a wordlength of 0 bits, an
    /// empty schedule, a range with min >= max, ...).
    #[error("{what}: {reason}")]
    InvalidArgument {
        /// The argument at fault.
        what: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl Error {
    /// Builds an [`Error::InvalidArgument`].
    pub fn invalid(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidArgument {
            what: what.into(),
            reason: reason.into(),
        }
    }

    /// Builds an [`Error::Singular`] with an explanation of why it matters.
    pub fn singular(what: impl Into<String>, detail: impl Into<String>) -> Self {
        let detail = detail.into();
        Error::Singular {
            what: what.into(),
            detail: if detail.is_empty() {
                detail
            } else {
                format!(": {detail}")
            },
        }
    }
}
