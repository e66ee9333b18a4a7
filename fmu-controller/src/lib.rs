//! # fmu-controller: the MultirateController FMU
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
