//! # master: the FMI 2.0 importer, the co-simulation master and SSP
//!
//! ## Design note
//!
//! This crate runs FMUs and knows nothing of flight control: [`import`]
//! opens an FMU, [`cosim`] connects instances into a system and steps it
//! on one communication grid, [`ssp`] reads and writes the system files,
//! [`table`] and [`csv`] read input tables and write results. The
//! application (the `dfc` command line, design, case study, plots,
//! sweeps) is the `dfc` crate above it.
//!
//! [`import`] opens any FMI 2.0 Co-Simulation `.fmu`: it unzips the archive
//! into a private temporary folder (removed when the [`import::Fmu`] is
//! dropped), reads modelDescription.xml with the fmi2 crate's reader, loads
//! `binaries/linux64/<modelIdentifier>.so`, resolves all 34 functions, and
//! wraps the C API in [`import::Instance`], whose calls return `Result`s
//! carrying the FMU's status and its log lines. This crate and fmi2 are the
//! only ones with `unsafe`; each block has a `// SAFETY:` comment.

pub mod cosim;
pub mod csv;
pub mod import;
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
