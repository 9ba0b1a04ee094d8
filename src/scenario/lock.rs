//! The lock of an output (a folder or a single file): an OS file lock (`flock`, through rustix) on a lock file
//! beside it, `.<name>.posture-opt.lock`. The kernel releases it when the process ends, however it ends (a
//! `kill -9` included), so a stale lock never blocks the output and no process id is guessed. The lock file is
//! deleted on release while still locked; a run that opened it meanwhile sees that the path no longer names its
//! file and opens the new one. Elsewhere than on Linux the lock file is created but not locked.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The suffix of every name the output writer gives to its own files beside an output (`.<name>.posture-opt…`).
pub const MARKER: &str = "posture-opt";

/// A held lock; dropping it deletes the lock file and releases the lock.
#[derive(Debug)]
pub struct FileLock {
    path: PathBuf,
    // Closed (and the lock released) after `drop` has deleted the path.
    _file: std::fs::File,
}

impl Drop for FileLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The lock file of the output `name` in `parent`.
pub fn lock_path(parent: &Path, name: &str) -> PathBuf {
    parent.join(format!(".{name}.{MARKER}.lock"))
}

impl FileLock {
    /// Takes the lock of the output `name` in `parent` without waiting. Another run holding it is an I/O error
    /// (exit 1) naming `shown` (the output as the user gave it) and the lock file.
    pub fn acquire(parent: &Path, name: &str, shown: &Path) -> Result<FileLock> {
        let path = lock_path(parent, name);
        for _ in 0..64 {
            if let Ok(m) = std::fs::symlink_metadata(&path) {
                if !m.is_file() {
                    return Err(Error::io(
                        &path,
                        std::io::Error::other("exists and is not a lock file of posture-opt; move it away"),
                    ));
                }
            }
            let file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| Error::io(&path, e))?;
            if !try_lock(&file).map_err(|e| Error::io(&path, e))? {
                return Err(Error::Io {
                    file: shown.display().to_string(),
                    err: std::io::Error::new(
                        std::io::ErrorKind::WouldBlock,
                        format!(
                            "another posture-opt run is writing this output (it holds the lock {}); wait for it \
                             to finish or choose another output",
                            path.display()
                        ),
                    ),
                });
            }
            if same_file(&path, &file) {
                return Ok(FileLock { path, _file: file });
            }
        }
        Err(Error::io(&path, std::io::Error::other("could not take the lock")))
    }
}

/// Whether `path` still names the open `file` (a run releasing the lock deletes the path).
fn same_file(path: &Path, file: &std::fs::File) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::symlink_metadata(path), file.metadata()) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

/// An exclusive `flock` without waiting: `Ok(false)` when another process holds it.
#[cfg(target_os = "linux")]
fn try_lock(file: &std::fs::File) -> std::io::Result<bool> {
    use rustix::fs::{flock, FlockOperation};
    match flock(file, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(true),
        Err(e) if e == rustix::io::Errno::WOULDBLOCK => Ok(false),
        Err(e) => Err(e.into()),
    }
}

#[cfg(not(target_os = "linux"))]
fn try_lock(_file: &std::fs::File) -> std::io::Result<bool> {
    Ok(true)
}
