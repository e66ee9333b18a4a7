//! # fmi-export: one safe model, exported as FMI 2.0 and FMI 3.0
//!
//! An FMU crate implements [`Model`] (the equations, no `unsafe`, no
//! pointers) and calls [`export_fmu!`] once; its binary then carries both
//! standards' C functions, `fmi2*` and `fmi3*`, and the packager puts the
//! same binary in an FMI 2.0 and an FMI 3.0 archive. A master picks the
//! standard by the description it reads.
//!
//! ## Design note
//!
//! The two standards differ in names, signatures and a few rules, and
//! agree on almost everything an FMU does. So there is one framework, and
//! each standard is a thin layer over it:
//! - [`model`]: the [`Model`] trait and what it is given at instantiation;
//! - [`parts`]: the parts of a description our FMUs differ in, and the
//!   rest they share ([`Parts::build`]);
//! - `instance`, `vars`, `values`, `snapshot`, `me`, `clocks`,
//!   `scheduled`: one instance with the state machine, the variable
//!   table, value access, FMU states, Model Exchange, and FMI 3.0's
//!   clocks in Event Mode and Scheduled Execution, in neutral terms: an operation takes the calling function's
//!   name for its messages and returns a neutral [`Status`];
//! - [`fmi2`] and [`fmi3`]: the C functions of each standard as calls into
//!   the neutral operations, each with its export macro
//!   ([`export_fmi2!`], [`export_fmi3!`]). Everything one standard does
//!   differently is in its layer: FMI 2.0's `file:` URI, variadic logger,
//!   fmi2SetupExperiment and status functions; FMI 3.0's single value
//!   reference space with its independent variable, `nValues`, event
//!   mode and clocks in Co-Simulation, the early-return arguments of fmi3DoStep, the
//!   instantiation functions and the types FMI 2.0 does not have.
//!
//! Invariants: a rejected call (bad argument, wrong state) returns an
//! error with a log line and changes nothing; no panic crosses the ABI (a
//! panic makes the instance fatal); every `unsafe` block carries a
//! `// SAFETY:` comment. This crate and the master's importer are the
//! only ones with `unsafe`.

mod clocks;
pub mod fmi2;
pub mod fmi3;
mod instance;
mod me;
pub mod model;
pub mod parts;
mod scheduled;
mod snapshot;
mod values;
mod vars;

pub use clocks::{missed_instant, MAX_CLOCKS};
pub use instance::{Instance, Phase, Standard, Status};
pub use model::{config_path, InstantiateContext, Model};
pub use parts::{MeParts, Parts};

/// Exports FMI 2.0 and FMI 3.0 for a model type:
/// `fmi_export::export_fmu!(my_crate::MyModel);` (Co-Simulation), or
/// `fmi_export::export_fmu!(my_crate::MyModel, model_exchange);` for
/// Model Exchange beside it.
#[macro_export]
macro_rules! export_fmu {
    ($model:ty, model_exchange) => {
        $crate::export_fmi2!($model, model_exchange);
        $crate::export_fmi3!($model, model_exchange);
    };
    ($model:ty) => {
        $crate::export_fmi2!($model);
        $crate::export_fmi3!($model);
    };
}
