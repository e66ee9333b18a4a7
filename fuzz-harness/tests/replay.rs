//! Every committed fuzz input replayed through the harness, on stable:
//! the seeds of each target (fuzz/corpus/TARGET) and every crash or
//! timeout the fuzzer ever found, minimised (fuzz/regressions/TARGET).
//! A crash found becomes a file there, and this test keeps it fixed.
//!
//! A file that cannot be read fails the test (replayed as empty input it
//! would prove nothing), and so does an input that runs past
//! [`HANG_LIMIT`]: a timeout regression that came back must fail, not
//! hang the suite.

#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::time::Duration;

/// Every target handles its inputs in well under a second (the fuzzer's
/// own timeout is 10 s); past this, the input is a hang.
const HANG_LIMIT: Duration = Duration::from_secs(20);

/// The files of `dir`, sorted; none when the folder does not exist (a
/// target with no regression yet), a failure when it cannot be read.
fn files(dir: &Path) -> Vec<PathBuf> {
    let entries = match std::fs::read_dir(dir) {
        Ok(d) => d,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Vec::new(),
        Err(e) => panic!("{}: {e}", dir.display()),
    };
    let mut v: Vec<PathBuf> = entries
        .map(|e| {
            e.unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
                .path()
        })
        .collect();
    v.sort();
    v
}

/// Runs `run` on `bytes` on a thread of its own, failing (naming the file)
/// when it does not return within [`HANG_LIMIT`] or panics.
fn replay(run: fn(&[u8]), bytes: Vec<u8>, path: &Path) {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let outcome = std::panic::catch_unwind(|| run(&bytes));
        let _ = tx.send(outcome.is_ok());
    });
    match rx.recv_timeout(HANG_LIMIT) {
        Ok(true) => {}
        Ok(false) | Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
            panic!("{}: the target panicked on this input", path.display())
        }
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => panic!(
            "{}: still running after {} s: a hang",
            path.display(),
            HANG_LIMIT.as_secs()
        ),
    }
}

#[test]
fn every_seed_and_every_regression_passes_its_target() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut count = 0;
    for (target, run) in fuzz_harness::TARGETS {
        let seeds = files(&root.join("corpus").join(target));
        assert!(!seeds.is_empty(), "target {target} has no committed seed");
        for p in seeds
            .iter()
            .chain(&files(&root.join("regressions").join(target)))
        {
            let bytes =
                std::fs::read(p).unwrap_or_else(|e| panic!("{}: cannot be read: {e}", p.display()));
            replay(*run, bytes, p);
            count += 1;
        }
    }
    assert!(count >= 30, "{count} inputs");
}

/// The replay itself fails as it must on a panic (a hang fails by the same
/// channel, after the limit).
#[test]
fn a_panicking_input_fails_the_replay() {
    fn panics(_: &[u8]) {
        panic!("found a crash");
    }
    let p = Path::new("x");
    let caught = std::panic::catch_unwind(|| replay(panics, Vec::new(), p));
    let message = caught.unwrap_err();
    let text = message
        .downcast_ref::<String>()
        .cloned()
        .unwrap_or_default();
    assert_eq!(text, "x: the target panicked on this input");
}

#[test]
fn the_targets_are_the_fuzz_crates() {
    // One fuzz_targets/NAME.rs per harness target, and no other.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/fuzz_targets");
    let mut on_disk: Vec<String> = files(&dir)
        .iter()
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    on_disk.sort();
    let mut ours: Vec<String> = fuzz_harness::TARGETS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    ours.sort();
    assert_eq!(on_disk, ours);
}
