//! Every committed fuzz input replayed through the harness, on stable:
//! the seeds of each target (fuzz/corpus/TARGET) and every crash or
//! timeout the fuzzer ever found, minimised (fuzz/regressions/TARGET).
//! A crash found becomes a file there, and this test keeps it fixed.

use std::path::Path;

fn files(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect())
        .unwrap_or_default();
    v.sort();
    v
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
            let bytes = std::fs::read(p).unwrap_or_default();
            run(&bytes);
            count += 1;
        }
    }
    assert!(count >= 30, "{count} inputs");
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
