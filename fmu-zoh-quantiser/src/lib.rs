//! # fmu-zoh-quantiser: the ADC/DAC FMU
//!
//! ## Design note
//!
//! One FMU type for both converters of a digital loop: N channels, each a
//! sampler at its own period and offset, a W-bit quantiser from the
//! numerical core (the same function the analysis uses) and a zero-order
//! hold. Sample instants are integer ticks, never accumulated floating-point
//! time. Same shape as every FMU crate: [`config`] (defaults: the F-4E ADC
//! and DAC), [`variables`] (the one table), [`model`] (no FFI), and the one
//! export call in `export/` (the cdylib).

pub mod config;
pub mod model;
pub mod variables;

pub use model::ZohQuantiser;
