//! # sampled-data: the numerical core of the digital flight control suite
//!
//! ## Design note
//!
//! A digital flight control loop mixes a continuous aircraft (CACT), the
//! idealised sampled-data model designers work on (CADT), a finite-wordlength
//! computer (DADT) and held, quantised converter outputs (DACT). This crate
//! is the mathematics behind all four, with no FFI and no I/O, so that the
//! FMUs, the master, the CLI and the design tools share one implementation:
//!
//! - [`statespace`]: validated continuous and discrete quadruples, and the
//!   assembly of a plant from implicit subsystem equations;
//! - [`c2d`]: exact zero-order-hold discretisation from one augmented
//!   exponential (singular `A` is fine), non-synchronous outputs, and the
//!   checks that go with it (steady-state identity, eigenvalue map, Nyquist);
//! - [`multirate`]: schedules at integer multiples of a base period, the
//!   open-loop program-period model and the loop closed by a multirate
//!   state-feedback law, with computational delay;
//! - [`wplane`]: w and w' maps, both ways, transfer evaluation, and closing a
//!   loop there exactly and the study's way;
//! - [`analysis`]: discrete pole parameters and the z-plane margin rule;
//! - [`lyapunov`] and [`noise`]: Bartels-Stewart Lyapunov solvers, Van Loan
//!   discrete covariance, covariance histories (exact and the study's Euler);
//! - [`quantise`]: the uniform W-bit quantiser and the wordlength relation;
//! - [`design`]: the design tools: sampling-policy proposal from covariance
//!   divergence, period boundaries, wordlengths, and the two-parameter root
//!   locus with transfer-function factors in the z, w and w' planes.
//!
//! Conventions (they reproduce the source study; see ARCHITECTURE.md):
//! feedback is `u = v - H x`; matrices are `DMatrix<f64>` at the API, with
//! dimensions and finiteness checked at every entry point, and every failure
//! is an [`Error`] that names the matrix or argument at fault. Nothing here
//! panics on user input.
//!
//! ## Example
//!
//! Discretise the F-4E short-period pair at 12.5 ms and read its damping
//! back from the discrete poles:
//!
//! ```
//! use sampled_data::analysis::damping_and_frequency;
//! use sampled_data::c2d::{continuous_poles, eigenvalues, zoh};
//! use sampled_data::{Continuous, DMatrix};
//!
//! let a = DMatrix::from_row_slice(2, 2, &[-2.1, 375.0, -0.16, -2.2]);
//! let b = DMatrix::from_row_slice(2, 1, &[-77.0, -61.0]);
//! let plant = Continuous::with_state_output(a, b)?;
//! let d = zoh(&plant, 0.0125)?;
//! let s = continuous_poles(&eigenvalues(d.phi(), "Phi")?, d.period())?;
//! let (zeta, omega) = damping_and_frequency(s[0]);
//! assert!((zeta - 0.27).abs() < 0.01 && (omega - 8.04).abs() < 0.01);
//! # Ok::<(), sampled_data::Error>(())
//! ```

#![forbid(unsafe_code)]

pub mod analysis;
pub mod c2d;
pub mod design;
pub mod error;
pub mod linalg;
pub mod lyapunov;
pub mod margins;
pub mod multirate;
pub mod noise;
pub mod quantise;
pub mod statespace;
pub mod wplane;

pub use error::{Error, Result};
pub use nalgebra::{Complex, DMatrix, DVector};
pub use statespace::{Continuous, Discrete, Subsystems};
