//! What the core's cross-check tests share: the Python interpreter with
//! numpy and scipy.

use std::path::{Path, PathBuf};

/// `DFC_PYTHON`, or the project's `.venv` that `cargo xtask test` made, so
/// that a plain `cargo test` works after the README's test command ran
/// once. Without either the test fails and says how to get one: a
/// cross-check that silently skips would prove nothing.
pub fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("DFC_PYTHON") {
        return PathBuf::from(p);
    }
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    if venv.exists() {
        return venv;
    }
    panic!(
        "no Python with numpy and scipy: run the README's test command (cargo xtask test) once, \
         which creates .venv, or set DFC_PYTHON to a python with numpy and scipy"
    )
}
