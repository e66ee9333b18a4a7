//! # fmu-stimulus: the Stimulus FMU
//!
//! The model runs in-process too:
//!
//! ```
//! use fmi_export::Model;
//! use fmu_stimulus::config::StimulusConfig;
//! use fmu_stimulus::Stimulus;
//!
//! let cfg = StimulusConfig::pilot_step();
//! let ready = cfg.validate("<defaults>")?;
//! let (mut pilot, d) = Stimulus::new(&cfg, ready, "<defaults>");
//! let eta = d.model_variables.iter().find(|v| v.name == "eta_cmd").ok_or("eta_cmd")?;
//! pilot.do_step(0.0, 0.0125)?;
//! // The case study's pilot: a 0.1 rad elevator step from the start.
//! assert_eq!(pilot.get_real(eta.value_reference), 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Design note
//!
//! Test signals as a Co-Simulation FMU with outputs and no inputs, so that
//! a closed loop (a `pilot` component driving the law's commands) runs in
//! masters that have no system-level connectors (libcosim, ecos). Each
//! output is one signal of the configuration: constant, step, pulse,
//! doublet, ramp, sine, or a table (linear or held). Outputs are the exact
//! signal at the FMU's own time, which counts integer ticks as the
//! converters do, so a master's drifting float time cannot move a switch:
//! every switching instant is a whole number of ticks and is compared in
//! ticks; ramps, sines and linear tables are evaluated at the tick's time
//! in seconds. Shape as every FMU crate: [`config`] (defaults: the case
//! study's pilot doublet), [`variables`], [`model`], and the one export
//! call in `export/`.

pub mod config;
pub mod model;
pub mod variables;

pub use model::Stimulus;
