//! Our errors as Python exceptions. The classes are defined in Python
//! (`dfc/errors.py`), so that an argument error can be both a
//! `dfc.DfcError` and a `ValueError`; this module looks them up when it
//! raises.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyType;

/// Which class of `dfc.errors` an error belongs to.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// A bad argument (a name, a value, a shape): `ArgumentError`.
    Argument,
    /// An FMU or the system failed, or a file could not be read:
    /// `SimulationError`.
    Simulation,
    /// A study file is wrong: `StudyError`.
    Study,
    /// The numerical core refused its input: `NumericsError`.
    Numerics,
}

impl Kind {
    fn class(self) -> &'static str {
        match self {
            Kind::Argument => "ArgumentError",
            Kind::Simulation => "SimulationError",
            Kind::Study => "StudyError",
            Kind::Numerics => "NumericsError",
        }
    }
}

/// The exception of `kind` with `message`.
pub fn error(kind: Kind, message: impl Into<String>) -> PyErr {
    let message = message.into();
    Python::attach(|py| {
        let class = py
            .import("dfc.errors")
            .and_then(|m| m.getattr(kind.class()))
            .and_then(|c| c.cast_into::<PyType>().map_err(PyErr::from));
        match class {
            Ok(c) => PyErr::from_type(c, message),
            // The package is broken (the module imported alone): still an
            // error with the message.
            Err(_) => PyRuntimeError::new_err(message),
        }
    })
}

/// A numerical core error.
pub fn numerics(e: sampled_data::Error) -> PyErr {
    error(Kind::Numerics, e.to_string())
}
