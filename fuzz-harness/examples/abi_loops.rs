//! Deterministic loops over the C ABI of every FMU for `cargo xtask
//! valgrind`: each committed seed of the ABI and state targets, then, per
//! FMU, instantiate / set up / initialise / step / get and set values /
//! get, serialise, deserialise and set FMU states / reset / free, many
//! times over. Memcheck then sees every path a master takes.

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus");
    let mut runs = 0;
    for (target, f) in [
        ("fmu_abi", fuzz_harness::abi::fmu_abi as fn(&[u8])),
        ("fmu_state", fuzz_harness::abi::fmu_state),
    ] {
        let mut files: Vec<_> = std::fs::read_dir(root.join(target))
            .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect())
            .unwrap_or_default();
        files.sort();
        for p in files {
            if let Ok(bytes) = std::fs::read(&p) {
                f(&bytes);
                runs += 1;
            }
        }
    }
    // Per FMU: initialise, 40 steps, states got, serialised, deserialised
    // and set, values read and written; 10 instances each.
    for model in 0..4u8 {
        for _ in 0..10 {
            let mut program = vec![
                model, 1, 0, 23, 40, 13, 16, 0, 1, 13, 17, 1, 0, 14, 1, 7, 3, 1, 2, 3, 8, 2, 1, 1,
                0, 2, 12, 1, 2, 3, 65, 66, 67, 15, 0, 20, 1, 2, 23, 8, 3,
            ];
            program.extend_from_slice(&[13, 16, 1, 1, 14, 0, 23, 4]);
            fuzz_harness::abi::fmu_abi(&program);
            fuzz_harness::abi::fmu_state(&program);
            runs += 2;
        }
    }
    println!("{runs} ABI programs run");
}
