//! Private temporary folders that a killed process cannot leave behind
//! for long: each is guarded by a lock its process holds while it lives,
//! and the next process to make one removes those whose lock it can take.

use std::path::{Path, PathBuf};

/// A private temporary folder, removed on drop.
///
/// A process killed outright (SIGKILL, a power cut) runs no drop, so each
/// folder `dfc-fmu-<pid>-<n>-<nanos>` has a sibling `<folder>.lock` that
/// its process holds an exclusive lock on while it lives; the operating
/// system releases it however the process ends. The first folder a
/// process makes, it first removes every folder whose lock it can take:
/// their owners are gone. A lock works across users' and containers'
/// process-id spaces, where a process id alone could name a stranger.
#[derive(Debug)]
pub(crate) struct TempDir(pub(crate) PathBuf, Option<std::fs::File>);

/// The prefix of our folders in the temporary directory.
const TEMP_PREFIX: &str = "dfc-fmu-";

/// How old a lock file must be before another process takes it as a
/// leftover: long past the moment between its creation and its locking.
const LEFTOVER_AGE: std::time::Duration = std::time::Duration::from_secs(10);

impl TempDir {
    /// A new folder in the system's temporary directory (after removing
    /// the leftovers of dead processes there, once per process).
    pub(crate) fn new() -> std::io::Result<Self> {
        static SWEPT: std::sync::Once = std::sync::Once::new();
        let tmp = std::env::temp_dir();
        SWEPT.call_once(|| remove_leftovers(&tmp));
        Self::new_in(&tmp)
    }

    /// A new folder in `base`; sweeping `base` is the caller's concern.
    pub(crate) fn new_in(base: &Path) -> std::io::Result<Self> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let name = format!(
            "{TEMP_PREFIX}{}-{}-{nanos}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        );
        let dir = base.join(&name);
        // The lock first, so that a folder never exists unguarded.
        let lock_path = base.join(format!("{name}.lock"));
        let lock = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&lock_path)?;
        if let Err(e) = lock.try_lock() {
            let _ = std::fs::remove_file(&lock_path);
            return Err(std::io::Error::other(format!(
                "locking {}: {e}",
                lock_path.display()
            )));
        }
        if let Err(e) = std::fs::create_dir(&dir) {
            drop(lock);
            let _ = std::fs::remove_file(&lock_path);
            return Err(e);
        }
        Ok(TempDir(dir, Some(lock)))
    }

    /// The folder.
    pub(crate) fn path(&self) -> &Path {
        &self.0
    }
}

/// Removes the folders (and lock files) in `tmp` whose owning process is
/// gone: those whose lock can be taken. Errors are ignored: a folder that
/// cannot be removed (another user's) stays.
pub(crate) fn remove_leftovers(tmp: &Path) {
    let Ok(entries) = std::fs::read_dir(tmp) else {
        return;
    };
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(stem) = name
            .strip_prefix(TEMP_PREFIX)
            .and_then(|_| name.strip_suffix(".lock"))
        else {
            continue;
        };
        let lock_path = e.path();
        let old_enough = e
            .metadata()
            .ok()
            .filter(|m| m.is_file())
            .and_then(|m| m.modified().ok())
            .and_then(|t| t.elapsed().ok())
            .is_some_and(|age| age >= LEFTOVER_AGE);
        if !old_enough {
            continue;
        }
        let Ok(file) = std::fs::OpenOptions::new().write(true).open(&lock_path) else {
            continue;
        };
        if file.try_lock().is_err() {
            // Its process lives.
            continue;
        }
        let _ = std::fs::remove_dir_all(tmp.join(stem));
        drop(file);
        let _ = std::fs::remove_file(&lock_path);
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
        // The lock goes last: until the folder is gone, no other process
        // may take it for a leftover.
        if let Some(lock) = self.1.take() {
            drop(lock);
            let mut name = self.0.clone().into_os_string();
            name.push(".lock");
            let _ = std::fs::remove_file(name);
        }
    }
}
