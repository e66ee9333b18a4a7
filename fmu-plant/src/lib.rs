//! # fmu-plant: the Aircraft FMU
//!
//! ## Design note
//!
//! The basic aircraft (CACT) as an FMI 2.0 Co-Simulation FMU: a linear
//! time-invariant plant with physical states, advanced exactly for the
//! input held over each communication step, optionally with seeded process
//! noise of the exact discrete covariance. The crate follows the shape of
//! every FMU crate here:
//! - [`config`]: the configuration file type; defaults are the F-4E;
//! - [`variables`]: the one variable table, source of the XML and of the
//!   get/set dispatch;
//! - [`model`]: the equations, no FFI;
//! - `export/`: the cdylib, whose lib.rs is the one export call.
//!
//! The binary reads `resources/config.toml` at fmi2Instantiate, rebuilds the
//! description from it and checks the master's GUID against its hash, so a
//! binary and a description from different configurations never run
//! together.

pub mod config;
pub mod model;
pub mod variables;

pub use model::Aircraft;
