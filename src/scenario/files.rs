//! Single-file outputs (`export urdf|mjcf -o`, `import urdf -o`, `sweep --out`), where outputs are placed, and the
//! I/O error every output reports.
//!
//! A single file is written to a temporary file beside it (`.<name>.posture-opt-tmp.<pid>`) under the output's lock
//! ([`super::lock`]) and renamed over it (with the replaced file's permissions), so a reader never sees half of it;
//! leftovers of killed runs (that name, regular files) are deleted by the next write. An existing output that is not a regular file (a device such as
//! `/dev/null`, a FIFO, or a symbolic link to one) is written through: opened and written, never replaced. A
//! symbolic link to a regular file keeps pointing at it: the file it names is replaced.

use super::lock::{FileLock, MARKER};
use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Component, Path, PathBuf};

/// An I/O error on `path` with a message of ours (exit code 1).
pub fn refused(path: &Path, message: impl Into<String>) -> Error {
    Error::io(path, std::io::Error::other(message.into()))
}

/// Writes a new file inside a folder being built (a staging folder: nobody else reads it until it is swapped in).
pub fn write_new(path: &Path, contents: &[u8]) -> Result<()> {
    std::fs::write(path, contents).map_err(|e| Error::io(path, e))
}

/// Where the output `out` goes: its (canonical) parent folder, created if missing, and its name. A symbolic link
/// at `out` is followed to what it names. `..` after a folder that does not exist is refused (creating the
/// parents would leave that folder behind). Exit 2 for a path without a name (the root).
pub fn place(out: &Path) -> Result<(PathBuf, String)> {
    let abs = std::path::absolute(out).map_err(|e| Error::io(out, e))?;
    if std::fs::symlink_metadata(&abs).is_ok_and(|m| m.file_type().is_symlink()) {
        let real = std::fs::canonicalize(&abs)
            .map_err(|e| refused(out, format!("is a symbolic link to nothing that exists ({e})")))?;
        return split(out, &real);
    }
    if abs.file_name().is_none() {
        let real = std::fs::canonicalize(&abs).map_err(|e| Error::io(out, e))?;
        return split(out, &real);
    }
    let parent = abs.parent().unwrap_or(Path::new("/"));
    let mut existing = parent;
    while !existing.exists() {
        existing = existing.parent().unwrap_or(Path::new("/"));
    }
    if !existing.is_dir() {
        return Err(refused(
            existing,
            format!("is not a folder, so {} cannot be written inside it", out.display()),
        ));
    }
    let missing = parent.strip_prefix(existing).unwrap_or(Path::new(""));
    if missing.components().any(|c| !matches!(c, Component::Normal(_))) {
        return Err(Error::invalid(
            "(command line)",
            out.display(),
            format!(
                "`..` or `.` after {}, which does not exist",
                existing.join(missing).display()
            ),
        ));
    }
    std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    let parent = std::fs::canonicalize(parent).map_err(|e| Error::io(parent, e))?;
    split(out, &parent.join(abs.file_name().unwrap_or_default()))
}

fn split(out: &Path, abs: &Path) -> Result<(PathBuf, String)> {
    match (abs.parent(), abs.file_name().and_then(|n| n.to_str())) {
        (Some(p), Some(n)) => Ok((p.to_path_buf(), n.to_string())),
        _ => Err(Error::invalid(
            "(command line)",
            out.display(),
            "must name a file or folder that has a parent (not the root) and a UTF-8 name",
        )),
    }
}

/// Whether `file` is `.<name>.<MARKER>-<kind>.<digits>`: a name only the output writer gives.
pub fn is_own_leftover(file: &str, name: &str, kind: &str) -> bool {
    file.strip_prefix(&format!(".{name}.{MARKER}-{kind}."))
        .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
}

/// The name of this process's leftover of `kind` for the output `name`.
pub fn own_leftover(name: &str, kind: &str) -> String {
    format!(".{name}.{MARKER}-{kind}.{}", std::process::id())
}

/// Writes the single-file output `path` (see the module docs). Returns the path written.
pub fn write_file(path: &Path, contents: &[u8]) -> Result<PathBuf> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(refused(path, "is a folder; give a file name")),
        Ok(m) if !m.is_file() => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| Error::io(path, e))?;
            f.write_all(contents)
                .and_then(|_| f.flush())
                .map_err(|e| Error::io(path, e))?;
            Ok(path.to_path_buf())
        }
        _ => {
            let (parent, name) = place(path)?;
            let _lock = FileLock::acquire(&parent, &name, path)?;
            if let Ok(rd) = std::fs::read_dir(&parent) {
                for e in rd.flatten() {
                    let n = e.file_name().to_string_lossy().to_string();
                    if is_own_leftover(&n, &name, "tmp") && e.file_type().is_ok_and(|t| t.is_file()) {
                        let _ = std::fs::remove_file(e.path());
                    }
                }
            }
            let tmp = parent.join(own_leftover(&name, "tmp"));
            let target = parent.join(&name);
            let r = write_new(&tmp, contents)
                .and_then(|_| keep_mode(&target, &tmp))
                .and_then(|_| std::fs::rename(&tmp, &target).map_err(|e| Error::io(path, e)));
            if r.is_err() {
                let _ = std::fs::remove_file(&tmp);
            }
            r.map(|_| path.to_path_buf())
        }
    }
}

/// Gives `new` the permissions of `old`, when `old` exists (a replaced file or folder keeps its mode: a private
/// file stays private).
pub fn keep_mode(old: &Path, new: &Path) -> Result<()> {
    match std::fs::metadata(old) {
        Ok(m) => std::fs::set_permissions(new, m.permissions()).map_err(|e| Error::io(new, e)),
        Err(_) => Ok(()),
    }
}
