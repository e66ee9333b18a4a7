//! Gives the crate `DFC_READER_BUILD`: a hash of the source of everything
//! that turns a modelDescription.xml into the description a run uses (the
//! `fmi2` and `fmi3` crates, this crate's import module, and the
//! versions in Cargo.lock). The unpack
//! cache keeps each FMU's description as read, in binary form, under this
//! identity: a build whose reader differs in any byte reads the XML again
//! instead of trusting what another build made of it.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        if p.is_dir() {
            files(&p, out)?;
        } else {
            out.push(p);
        }
    }
    Ok(())
}

fn main() {
    let here = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let dirs = [
        here.join("../fmi2/src"),
        here.join("../fmi3/src"),
        here.join("src/import"),
    ];
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(std::env::var("CARGO_PKG_VERSION")
        .unwrap_or_default()
        .as_bytes());
    // The versions of the libraries the reader uses (quick-xml's above all).
    let lock = here.join("../Cargo.lock");
    println!("cargo:rerun-if-changed={}", lock.display());
    eat(&std::fs::read(&lock).unwrap_or_default());
    for dir in &dirs {
        println!("cargo:rerun-if-changed={}", dir.display());
        let mut list = Vec::new();
        if files(dir, &mut list).is_err() {
            // Outside this workspace: an identity no other build has, so
            // that nothing cached by another build is used.
            let now = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos());
            eat(now.to_string().as_bytes());
            continue;
        }
        list.sort();
        for f in list {
            eat(f
                .strip_prefix(dir)
                .unwrap_or(&f)
                .to_string_lossy()
                .as_bytes());
            eat(&std::fs::read(&f).unwrap_or_default());
        }
    }
    println!("cargo:rustc-env=DFC_READER_BUILD={h:016x}");
}
