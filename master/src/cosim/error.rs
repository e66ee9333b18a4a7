//! The errors of building and running a system: each names the component,
//! variable or connection at fault, and the time when there is one.

use thiserror::Error;

use super::time_text;
use crate::import::{CallError, ImportError};

/// Why a system could not be built or run.
#[derive(Debug, Error)]
pub enum SystemError {
    /// An FMU could not be opened or instantiated.
    #[error("component '{component}': {source}")]
    Import {
        /// The component.
        component: String,
        /// Why.
        source: ImportError,
    },
    /// A connection names something that does not exist or does not fit.
    #[error("connection {from} -> {to}: {reason}")]
    Connection {
        /// Source `component.variable`.
        from: String,
        /// Destination `component.variable`.
        to: String,
        /// What is wrong.
        reason: String,
    },
    /// A variable named for a value, an input or a record does not fit.
    #[error("{what}: {reason}")]
    Variable {
        /// The name as given.
        what: String,
        /// What is wrong.
        reason: String,
    },
    /// An input that nothing feeds and that declares no start value.
    #[error("input '{input}' is not connected, not set and has no start value")]
    Unfed {
        /// `component.variable`.
        input: String,
    },
    /// Direct feedthrough forms a cycle.
    #[error("algebraic loop: the outputs of {members} depend directly on each other's inputs")]
    AlgebraicLoop {
        /// The components in the cycle, comma-separated.
        members: String,
    },
    /// The communication grid cannot hold what the FMUs declare.
    #[error("communication grid: {0}")]
    Grid(String),
    /// An FMU returned Discard, Error or Fatal.
    #[error("component '{component}' at t = {}: {source}", time_text(*.time))]
    Call {
        /// The component.
        component: String,
        /// Communication point.
        time: f64,
        /// The failed call with its status and log lines.
        source: CallError,
    },
    /// A Model Exchange component could not be integrated (an event
    /// iteration that does not converge, chattering, a non-finite
    /// derivative, a step below what time resolves).
    #[error("component '{component}': {reason}")]
    ModelExchange {
        /// The component.
        component: String,
        /// What happened, with the time.
        reason: String,
    },
    /// A Model Exchange component stepped by hand ([`System::step`](super::System::step))
    /// asked to terminate the simulation (a run ends normally there, with
    /// [`RunReport::terminated_by`](super::RunReport::terminated_by)).
    #[error("component '{component}' asked to terminate the simulation at t = {}", time_text(*.time))]
    Terminated {
        /// The component.
        component: String,
        /// When.
        time: f64,
    },
    /// An FMU gave an output that is not a finite number: the run stops
    /// there (the rows so far are kept) unless the system allows it
    /// ([`System::set_allow_non_finite`](super::System::set_allow_non_finite)).
    #[error("component '{component}' at t = {}: the output '{variable}' is {value}; the run stops here (--allow-non-finite records it and goes on)", time_text(*.time))]
    NonFinite {
        /// The component.
        component: String,
        /// The output.
        variable: String,
        /// Its value (NaN or an infinity).
        value: f64,
        /// Communication point.
        time: f64,
    },
    /// The results could not be written.
    #[error("writing results: {0}")]
    Output(String),
    /// The run was asked to stop ([`StopRequest`](super::StopRequest), a signal in `dfc`) and
    /// stopped at `time`, the sink finished and every instance terminated.
    #[error("stopped at t = {} ({rows} rows written)", time_text(*.time))]
    Stopped {
        /// The last communication point reached.
        time: f64,
        /// What the requester gave as the reason (a signal number in `dfc`).
        code: usize,
        /// Rows written to the sink.
        rows: u64,
    },
    /// A call in the wrong phase (stepping before initialisation...).
    #[error("{0}")]
    Usage(String),
}
