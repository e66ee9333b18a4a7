//! Helpers shared by this example's program and its test: where the
//! packaged FMUs are, and the F-4E numbers the theory side uses (written
//! out here, as a user's own test would hold them, not read from the FMU).

use std::path::PathBuf;

use sampled_data::{Continuous, DMatrix};

/// The folder of the packaged FMUs: `DFC_FMU_DIR`, or `target/fmu` of the
/// repository (`cargo xtask fmu` writes them there).
pub fn fmu_dir() -> PathBuf {
    std::env::var_os("DFC_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/fmu"))
}

/// The F-4E longitudinal model at Mach 1.1, sea level: states u, w, q,
/// theta; inputs elevator eta (rad) and thrust (N).
pub fn f4e() -> Result<Continuous, sampled_data::Error> {
    Continuous::with_state_output(
        DMatrix::from_row_slice(
            4,
            4,
            &[
                -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0,
                0.0, 1.0, 0.0,
            ],
        ),
        DMatrix::from_row_slice(4, 2, &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0]),
    )
}
