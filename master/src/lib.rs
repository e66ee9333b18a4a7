//! # master: step FMI 2.0 FMUs from Rust, alone or as a system
//!
//! The FMI 2.0 importer and co-simulation master of the digital flight
//! control suite, as a library for anyone who drives FMUs from Rust: their
//! own integration tests, a test rig, an optimiser. It runs any FMI 2.0
//! Co-Simulation FMU (ours, a colleague's, a supplier's) and knows nothing
//! of flight control.
//!
//! - [`import`]: open an `.fmu` ([`import::Fmu::open`]), look variables up
//!   by name, instantiate ([`import::Instance`]), set parameters and inputs,
//!   initialise, step, read outputs, save and restore the FMU state, with
//!   every call returning a `Result` that carries the FMU's status and its
//!   log lines;
//! - [`cosim`]: a [`cosim::System`] of instances, built in code or from an
//!   SSP file, with connections, system inputs and start values, stepped
//!   on one communication grid (Gauss-Seidel or Jacobi) into a
//!   [`cosim::Sink`]: a [`cosim::Recording`] in memory or a CSV file;
//! - [`ssp`]: read (and write) System Structure and Parameterization files
//!   and open them as a ready [`cosim::System`];
//! - [`table`] and [`csv`]: input tables in, results out.
//!
//! No `unsafe` is needed to use it: the C API is wrapped here, each
//! `unsafe` block with a `// SAFETY:` comment. The application (the `dfc`
//! command line, design, case study, plots, sweeps) is the `dfc` crate
//! above this one.
//!
//! ## Step one FMU
//!
//! ```no_run
//! use master::import::Fmu;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let fmu = Fmu::open("target/fmu/Aircraft.fmu".as_ref())?;
//! let (eta, q) = (fmu.value_reference("eta")?, fmu.value_reference("q")?);
//! let mut aircraft = fmu.instantiate("aircraft", false)?;
//! aircraft.setup_experiment(0.0, None)?;
//! aircraft.enter_initialization_mode()?;
//! aircraft.exit_initialization_mode()?;
//! aircraft.set_real(&[eta], &[0.01])?;
//! let mut out = [0.0];
//! for k in 0..80 {
//!     aircraft.do_step(k as f64 * 0.0125, 0.0125)?;
//!     aircraft.get_real(&[q], &mut out)?;
//! }
//! println!("q after 1 s: {} rad/s", out[0]);
//! # Ok(()) }
//! ```
//!
//! ## Run a system
//!
//! ```no_run
//! use master::cosim::{Initial, Mode, Recording, RunOptions};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut opened = master::ssp::open("target/fmu/CaseStudyStep.ssp".as_ref())?;
//! let mut rec = Recording::default();
//! let opts = RunOptions {
//!     start: 0.0,
//!     stop: 2.0,
//!     step: Some(0.0125),
//!     interval: None,
//!     mode: Mode::GaussSeidel,
//!     record: vec!["plant.q".to_string()],
//!     initial: Initial::default(),
//! };
//! opened.system.run(&opts, &mut |_, _| {}, &mut rec)?;
//! let q = rec.column("plant.q").ok_or("no q")?;
//! # let _ = q;
//! # Ok(()) }
//! ```
//!
//! A system built in code is the same: [`cosim::System::new`], then
//! [`cosim::System::add`] for each component, [`cosim::System::connect`]
//! (`"adc.q_out"` to `"controller.q"`), [`cosim::System::set_start`] for
//! parameters, and [`cosim::System::run`]. The examples crate
//! (`examples/rust-user` in the repository) does both in a user's test
//! and checks the responses against the `sampled-data` theory.
//!
//! ## Design note
//!
//! [`import`] unzips the archive into a private temporary folder (removed
//! when the last [`import::Fmu`] handle and its instances are dropped),
//! reads modelDescription.xml with the fmi2 crate's reader, loads
//! the binary of the platform it was built for
//! (`binaries/linux64/<modelIdentifier>.so`, `win64/...dll` on Windows,
//! [`import::HOST_PLATFORM`]), resolves all the functions and
//! checks the description against the FMI 2.0 rules a run relies on.
//! [`cosim`] owns the instances of a system and the one communication grid
//! (times are counted in steps, never accumulated, so a million steps end
//! on the stop time).

pub mod array_literal;
pub mod cosim;
pub mod csv;
pub mod import;
pub mod me;
pub mod nearest;
pub mod ssp;
pub mod table;

/// An error chain as one line, each cause said once: our errors carry
/// their source in their own text (`file: line 3: reason`), so a layer
/// whose text the line already holds is left out instead of repeated.
pub fn say_once(chain: impl Iterator<Item = String>) -> String {
    let mut line = String::new();
    for layer in chain {
        if line.contains(&layer) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&layer);
    }
    line
}
