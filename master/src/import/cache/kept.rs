//! Descriptions kept beside cache entries: the modelDescription.xml of an
//! entry, as this build read it, in binary form
//! ([`fmi2::description::codec`]), so that a later run loads it instead of
//! parsing the XML again.
//!
//! # Design
//!
//! - **Beside the entry, not in it.** `<entry>.desc` sits next to the
//!   entry's folder: the folder is read-only and checked against its
//!   manifest, and a description belongs to the build that read it, so
//!   another build (an upgrade) rewrites the file without touching the
//!   entry. It goes when its entry goes.
//! - **Only what this build would read.** The file starts with the
//!   reader's build identity (`DFC_READER_BUILD`, a hash of the reader's
//!   source and of Cargo.lock, made by `build.rs`) and the entry's full
//!   key; then the codec's own header (format and checksum). Anything
//!   else, a damaged file included, is not used: the XML is read as if
//!   the file were not there, and the file is written again.
//! - **Whole or absent.** It is written in a guarded staging folder of
//!   the cache (see `TempDir`) and renamed into place, so a reader sees
//!   the old file, the new one, or none.
//! - **Rules still apply.** What is kept is the description as read; a
//!   run still checks it against the FMI rules, as after parsing.

use std::io::Write;
use std::path::{Path, PathBuf};

use fmi2::description::codec;
use fmi2::ModelDescription;

use super::super::archive::read_limited_bytes;
use super::super::TempDir;
use super::Lease;

/// The reader's build identity, as `build.rs` computed it.
const BUILD: &str = env!("DFC_READER_BUILD");

/// The first line of a kept description.
const HEAD: &str = "dfc kept description 1";

/// The file that keeps the description of the entry in `dir`.
pub(super) fn path_of(dir: &Path) -> PathBuf {
    let mut p = dir.as_os_str().to_owned();
    p.push(".desc");
    PathBuf::from(p)
}

/// The header a kept description of the entry with `key` starts with.
fn header(key: &str) -> String {
    format!("{HEAD}\n{BUILD}\n{}\n{key}", key.len())
}

/// The description kept for the entry `lease` holds, if this build kept
/// it for this very entry and it is whole.
pub(crate) fn load(lease: &Lease) -> Option<ModelDescription> {
    let bytes = read_limited_bytes(&path_of(&lease.dir), LIMIT).ok()??;
    let body = bytes.strip_prefix(header(&lease.key).as_bytes())?;
    codec::decode(body)
}

/// The longest kept description read: an XML file's limit (a binary form
/// is not longer than the text it was read from; a longer file is not
/// ours, and falling back to the XML is always right).
const LIMIT: u64 = fmi2::limits::MAX_XML_BYTES;

/// Keeps `d`, read from the entry `lease` holds, for later runs. Best
/// effort: a cache that cannot be written is only slower.
pub(crate) fn store(lease: &Lease, d: &ModelDescription) {
    let Some(root) = lease.dir.parent() else {
        return;
    };
    let Ok(staging) = TempDir::new_in(root) else {
        return;
    };
    let file = staging.path().join("desc");
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&file)?;
        f.write_all(header(&lease.key).as_bytes())?;
        f.write_all(&codec::encode(d))?;
        Ok(())
    };
    if write().is_ok() {
        let _ = std::fs::rename(&file, path_of(&lease.dir));
    }
}

/// Removes what was kept for the entry in `dir` (the entry is gone).
pub(crate) fn forget(dir: &Path) {
    let _ = std::fs::remove_file(path_of(dir));
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn the_file_sits_beside_the_entry_and_names_build_and_key() {
        assert_eq!(
            path_of(Path::new("/c/0123456789abcdef")),
            Path::new("/c/0123456789abcdef.desc")
        );
        let h = header("dfc unpack cache 3\nplatform \"linux64\"\n");
        assert!(h.starts_with("dfc kept description 1\n"));
        assert!(h.contains(BUILD) && BUILD.len() == 16, "{h}");
        // The key's length is given: a key that is a prefix of another
        // cannot match it.
        assert!(!header("ab").starts_with(&header("a")));
    }

    #[test]
    fn a_file_longer_than_the_limit_is_not_read() {
        let dir = std::env::temp_dir().join(format!("dfc-kept-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("big.desc");
        // Sparse: claims a gigabyte beyond the limit, costs nothing; at
        // most the limit and one byte are read.
        let f = std::fs::File::create(&p).unwrap();
        f.set_len(4096 + (1 << 30)).unwrap();
        assert_eq!(read_limited_bytes(&p, 4096).unwrap(), None);
        std::fs::write(&p, b"12345").unwrap();
        assert_eq!(
            read_limited_bytes(&p, 5).unwrap().as_deref(),
            Some(&b"12345"[..])
        );
        assert_eq!(read_limited_bytes(&p, 4).unwrap(), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
