//! Shared helpers of the integration tests: where the packaged FMUs and
//! binaries are (set by `cargo xtask test`), a private scratch folder, and
//! running the project's Python scripts with the test environment.
//!
//! Every helper fails with a message saying how to get what is missing:
//! an integration test that silently skipped would prove nothing.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn env_path(var: &str) -> PathBuf {
    match std::env::var_os(var) {
        Some(p) => PathBuf::from(p),
        None => panic!("{var} is not set: run the README's test command (cargo xtask test), which builds and packages the FMUs and sets it"),
    }
}

/// The folder with the packaged default FMUs (`Aircraft.fmu`, ...).
pub fn fmu_dir() -> PathBuf {
    env_path("DFC_FMU_DIR")
}

/// The folder with the release cdylibs (`libfmu_plant_export.so`, ...).
pub fn binary_dir() -> PathBuf {
    env_path("DFC_BINARY_DIR")
}

/// The Python interpreter of the test environment (numpy, scipy, fmpy).
pub fn python() -> PathBuf {
    env_path("DFC_PYTHON")
}

/// A scratch folder unique to one test, emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dfc-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `tests/python/<script>` with arguments; returns stdout, panicking
/// with stderr on failure.
pub fn run_python(script: &str, args: &[&str]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("python")
        .join(script);
    let out = Command::new(python())
        .arg(&path)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{} failed ({}):\n{}\n{}",
        path.display(),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The test doublet on the elevator: +0.1 rad on [0.5, 1) s, -0.1 rad on
/// [1, 1.5) s, zero elsewhere (right-continuous at the switches).
pub fn doublet(t: f64) -> f64 {
    if (0.5..1.0).contains(&t) {
        0.1
    } else if (1.0..1.5).contains(&t) {
        -0.1
    } else {
        0.0
    }
}

/// The case-study law in the core: stability augmentation (H1) every
/// 12.5 ms frame with no command mixing, decoupling (H2) every 4 frames
/// carrying the commands, the DAC holding the elevator every frame and the
/// thrust every 4, with `delay` frames of computational delay. The gains
/// are written out here, independently of the controller FMU's defaults.
pub fn f4e_core_law(delay: usize) -> sampled_data::multirate::MultirateLaw {
    use sampled_data::multirate::{FeedbackGroup, MultirateLaw};
    use sampled_data::DMatrix;
    let h1 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let h2 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.034, -1.27, 0.23, 0.0, 0.0, 0.0]);
    MultirateLaw::new(
        0.0125,
        vec![
            FeedbackGroup {
                multiple: 1,
                gain: h1,
                mixing: DMatrix::zeros(2, 2),
            },
            FeedbackGroup {
                multiple: 4,
                gain: h2,
                mixing: DMatrix::identity(2, 2),
            },
        ],
        delay,
    )
    .and_then(|l| l.with_input_hold(vec![1, 4]))
    .unwrap()
}

/// The loop tests' commands at base frame `k`: a 0.1 rad elevator command
/// from the start, a 200 N thrust command from frame 40.
pub fn f4e_command(frame: usize) -> [f64; 2] {
    [0.1, if frame >= 40 { 200.0 } else { 0.0 }]
}
