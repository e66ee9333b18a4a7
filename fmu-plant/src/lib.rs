//! # fmu-plant: the Aircraft FMU
//!
//! The crate is also a library: the model runs in-process, without the C
//! interface, which is how a Rust test exercises it directly.
//!
//! ```
//! use fmi_export::Model;
//! use fmu_plant::config::PlantConfig;
//! use fmu_plant::Aircraft;
//!
//! let plant = PlantConfig::default().validate("<defaults>")?;
//! let (mut aircraft, description) = Aircraft::new(&plant);
//! let vr = |name: &str| {
//!     description.model_variables.iter().find(|v| v.name == name).map(|v| v.value_reference)
//! };
//! let (eta, q) = (vr("eta").ok_or("eta")?, vr("q").ok_or("q")?);
//! aircraft.set_real(eta, 0.01);
//! aircraft.do_step(0.0, 0.0125)?;
//! // From rest, one held step is the sampled model's Psi u exactly.
//! let psi = sampled_data::c2d::zoh(&plant.system, 0.0125)?.psi().clone();
//! assert!((aircraft.get_real(q) - psi[(2, 0)] * 0.01).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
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
