//! # fmu-controller: the MultirateController FMU
//!
//! The model runs in-process too, which is how a Rust test checks a law
//! without the C interface:
//!
//! ```
//! use fmi_export::Model;
//! use fmu_controller::config::ControllerConfig;
//! use fmu_controller::MultirateController;
//!
//! // The case-study law: u = v - H x, H1 every frame, H2 every 4 frames.
//! let cfg = ControllerConfig::default();
//! let (mut law, d) = MultirateController::new(&cfg, cfg.validate("<defaults>")?);
//! let vr = |n: &str| d.model_variables.iter().find(|v| v.name == n).map(|v| v.value_reference);
//! let (q, eta) = (vr("q").ok_or("q")?, vr("eta").ok_or("eta")?);
//! law.set_real(q, 1.0);
//! law.do_step(0.0, 0.0125)?;
//! // Both groups update at frame 0: eta = -(-0.12 - 0.034) q.
//! assert!((law.get_real(eta) - 0.154).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Design note
//!
//! The flight control computer (DADT) running a multirate state-feedback
//! law: groups at integer multiples of a base frame, each holding its
//! contribution `G_g v - H_g y` between updates, summed onto the outputs,
//! with an optional computational delay per group and output limits. The
//! same law in the numerical core (`sampled_data::multirate::MultirateLaw`)
//! gives the closed-loop model the co-simulation is checked against. Shape
//! as every FMU crate: [`config`] (defaults: the F-4E law), [`variables`],
//! [`model`], and the one export call in `export/`.

pub mod config;
pub mod model;
pub mod variables;

pub use model::MultirateController;
