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
//!
//! ## The sampling policy as FMI 3.0 clocks
//!
//! The study's sampling policy gives each signal a period, an integer
//! multiple `N_g` of the base frame `h_b`, chosen from how fast the
//! state's variance grows between samples (`dfc design policy`): for the
//! F-4E, w, q and the elevator every `h_b = 12.5 ms`, u, theta and the
//! thrust every `4 h_b = 50 ms`. The law's rate groups are those
//! periods: group `g` recomputes `c_g = G_g v - H_g y_g` at the frames
//! `n` with `n mod N_g = 0`, holds it, and after `d_g` frames of
//! computational delay adds it to the outputs.
//!
//! Under FMI 3.0 each distinct period is a periodic input clock
//! (`intervalVariability="constant"`, `intervalDecimal = N_g h_b`, no
//! shift): `stability_augmentation.clock` every 12.5 ms and
//! `decoupling.clock` every 50 ms (groups of one period share a clock,
//! named after all of them). Priorities are rate-monotonic, the faster
//! clock 0. A measurement is clocked by the clocks of the groups that read
//! it; the commands and the outputs by every clock, since every group
//! mixes the commands and adds to every output. The converters' clocks
//! are the same periods (one per distinct period and offset of their
//! channels), so the ADC's sample, the law's frame and the DAC's hold
//! tick together, as the policy says.
//!
//! Three ways to run the frames, one result:
//! - **without event mode** (FMI 2.0, or FMI 3.0 with `eventModeUsed`
//!   false), each step commits every frame it passes, with the inputs set
//!   at its start; an output read at a frame instant before the step
//!   shows that frame's law (direct feedthrough);
//! - **clocked Co-Simulation**: the importer enters Event Mode at a
//!   frame, activates the clocks that tick there (all of them: a frame
//!   runs its groups together, so one left out is refused), sets the
//!   inputs and calls fmi3UpdateDiscreteStates, which commits the frame;
//!   steps then commit only frames no clock ticks at (where only delays
//!   move);
//! - **Scheduled Execution**: each clock is a model partition;
//!   fmi3ActivateModelPartition at a tick recomputes the groups of that
//!   clock, and the frame closes (the delays move) when a partition of a
//!   later frame is activated. A law with a delayed group and no group
//!   every frame is refused there, since no activation would move the
//!   delay between ticks.
//!
//! In each the outputs equal, bit for bit, the ones the others give
//! (tested on every case-study run).

pub mod config;
pub mod model;
pub mod variables;

pub use model::MultirateController;
