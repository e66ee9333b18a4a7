//! # fmu-zoh-quantiser: the ADC/DAC FMU
//!
//! The model runs in-process too, which is how a Rust test checks a
//! converter without the C interface:
//!
//! ```
//! use fmi_export::Model;
//! use fmu_zoh_quantiser::config::ZohConfig;
//! use fmu_zoh_quantiser::ZohQuantiser;
//!
//! let cfg = ZohConfig::dac();
//! let (mut dac, d) = ZohQuantiser::new(&cfg, cfg.validate("<defaults>")?);
//! let vr = |n: &str| d.model_variables.iter().find(|v| v.name == n).map(|v| v.value_reference);
//! let (eta, out) = (vr("eta").ok_or("eta")?, vr("eta_out").ok_or("eta_out")?);
//! dac.set_real(eta, 0.1);
//! dac.do_step(0.0, 0.0125)?;
//! // 12 bits over [-0.5, 0.5): steps of 2^-12 rad, 0.1 rounded to one.
//! let step: f64 = 1.0 / 4096.0;
//! assert_eq!(dac.get_real(out), (0.1 / step).round() * step);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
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
