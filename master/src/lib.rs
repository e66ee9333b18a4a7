//! # master: the FMI 2.0 importer (and, to come, master and CLI)
//!
//! ## Design note
//!
//! [`import`] opens any FMI 2.0 Co-Simulation `.fmu`: it unzips the archive
//! into a private temporary folder (removed when the [`import::Fmu`] is
//! dropped), reads modelDescription.xml with the fmi2 crate's reader, loads
//! `binaries/linux64/<modelIdentifier>.so`, resolves all 34 functions, and
//! wraps the C API in [`import::Instance`], whose calls return `Result`s
//! carrying the FMU's status and its log lines. This crate and fmi2 are the
//! only ones with `unsafe`; each block has a `// SAFETY:` comment.

pub mod case_study;
pub mod cosim;
pub mod csv;
pub mod design;
pub mod import;
pub mod plot;
pub mod simulate;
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
