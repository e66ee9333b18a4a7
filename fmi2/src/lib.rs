//! # fmi2: FMI 2.0 Co-Simulation for Rust FMUs and masters
//!
//! ## Design note
//!
//! Three parts, each usable alone:
//! - [`types`]: the C types under their official names, `#[repr(C)]`;
//! - [`description`]: modelDescription.xml as data, with a deterministic
//!   writer (the GUID is a hash of its output), a reader that reports line
//!   and column, and [`description::guid_of`];
//! - [`check`]: the FMI 2.0 rules a description can break while being
//!   well-formed, as errors and warnings naming the variable;
//! - [`limits`]: the sizes every reader and FMU accepts, checked before
//!   anything of that size is allocated;
//! - [`slave`] with the [`export_fmu!`] macro: the layers between the C ABI
//!   and a safe [`slave::Model`] (export macro -> pointer checks and panic
//!   barrier -> state machine and variable table -> model).
//!
//! This crate and the master are the only ones allowed `unsafe`; every
//! block carries a `// SAFETY:` comment. FMU crates implement
//! [`slave::Model`] without any and call [`export_fmu!`] once.

pub mod check;
pub mod config;
pub mod description;
pub mod export;
pub mod functions;
pub mod limits;
pub mod slave;
pub mod types;
pub mod units;
pub mod xml;

pub use description::ModelDescription;
pub use slave::{InstantiateContext, Model};
