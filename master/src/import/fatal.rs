//! The fmi2Fatal flag of each loaded library: after one instance of an
//! FMU returns fmi2Fatal, FMI 2.0 allows no further call to any instance
//! of it, and the operating system loads a file once per process, so every
//! `Api` over the same file shares one flag.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Why nothing more is called on an FMU one of whose instances returned
/// fmi2Fatal.
pub(crate) const AFTER_FATAL: &str =
    "an instance of this FMU returned fmi2Fatal: FMI 2.0 allows no further call to any of its instances";

/// The fmi2Fatal flag of the library loaded from `binary`: one per file
/// while any `Api` over it lives (the operating system loads a file once
/// per process, so its instances share whatever a fatal error corrupted).
pub(crate) fn fatal_flag(binary: &Path) -> Arc<AtomicBool> {
    use std::collections::HashMap;
    use std::sync::{Mutex, Weak};
    static FLAGS: Mutex<Option<HashMap<LibraryId, Weak<AtomicBool>>>> = Mutex::new(None);
    let key = LibraryId::of(binary);
    let mut flags = FLAGS.lock().unwrap_or_else(|p| p.into_inner());
    let flags = flags.get_or_insert_with(HashMap::new);
    flags.retain(|_, w| w.strong_count() > 0);
    if let Some(f) = flags.get(&key).and_then(Weak::upgrade) {
        return f;
    }
    let f = Arc::new(AtomicBool::new(false));
    flags.insert(key, Arc::downgrade(&f));
    f
}

/// What names one loaded library: on Unix its file's device and inode,
/// which is how the loader itself tells a file already loaded (one
/// `stat`, where a canonical path costs a `readlink` per component);
/// elsewhere the canonical path.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum LibraryId {
    #[cfg(unix)]
    Inode(u64, u64),
    Path(PathBuf),
}

impl LibraryId {
    fn of(binary: &Path) -> LibraryId {
        #[cfg(unix)]
        if let Ok(m) = std::fs::metadata(binary) {
            use std::os::unix::fs::MetadataExt;
            return LibraryId::Inode(m.dev(), m.ino());
        }
        LibraryId::Path(
            binary
                .canonicalize()
                .unwrap_or_else(|_| binary.to_path_buf()),
        )
    }
}
