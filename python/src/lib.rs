//! # dfc-python: the `dfc._native` extension module
//!
//! ## Design note
//!
//! The Python package `dfc` is a thin layer of Python (argument shapes,
//! DataFrames, Dask) over this module, and this module is a thin layer over
//! the `dfc` application crate and the numerical core: every run, sweep
//! and computation is the same Rust code the command line runs, so the
//! two give the same numbers and the same error messages. The conversions
//! live here: numpy arrays in and out (`convert.rs`), our errors as the
//! Python exception classes of `dfc.errors` (`errors.rs`). A run steps with
//! the GIL released and looks for Ctrl-C every tenth of a second
//! (`run.rs`); the sweep's runners are kept per process, so a Dask worker
//! unpacks each FMU once (`sweep.rs`).

use pyo3::prelude::*;

mod convert;
mod core;
mod errors;
mod run;
mod sweep;

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    run::register(m)?;
    core::register(m)?;
    sweep::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
