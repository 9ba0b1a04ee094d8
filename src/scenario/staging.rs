//! Output sets that are atomic as a whole. A run takes a lock beside the output folder (`.<name>.lock`, refusing a
//! second concurrent run into the same folder), writes its whole set into a staging folder beside it
//! (`.<name>.staging-<pid>`) and swaps it in at the end with one atomic exchange of the two folders (Linux
//! `renameat2(RENAME_EXCHANGE)`, through rustix's safe `renameat_with`; elsewhere two renames, undone by the next
//! run if interrupted between them). The staging folder (then holding the old set) is deleted last. A failed or
//! killed run leaves the output folder as it was; its leftovers are deleted by the next run into the same folder.
//! Every set carries a manifest (`.manifest`: each file's name, size and FNV-1a hash), written last into the
//! staging folder.

use super::files::io_error as io;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The manifest's file name inside an output folder.
pub const MANIFEST: &str = ".manifest";

/// The folder's parent and its own name (`out/ladder` → `out`, `ladder`).
fn split(out: &Path) -> Result<(PathBuf, String)> {
    let abs = std::path::absolute(out).map_err(|e| io(out, e))?;
    let abs = if abs.file_name().is_none() {
        std::fs::canonicalize(&abs).map_err(|e| io(out, e))?
    } else {
        abs
    };
    match (abs.parent(), abs.file_name().and_then(|n| n.to_str())) {
        (Some(p), Some(n)) => Ok((p.to_path_buf(), n.to_string())),
        _ => Err(Error::invalid(
            "--out",
            out.display(),
            "must name a folder that has a parent (not the root)",
        )),
    }
}

fn alive(pid: u32) -> bool {
    pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists()
}

/// The held lock on an output folder; dropping it releases the folder.
#[derive(Debug)]
pub struct OutputLock {
    out: PathBuf,
    parent: PathBuf,
    name: String,
    lock: PathBuf,
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.lock);
    }
}

impl OutputLock {
    /// Takes the folder's lock (a stale lock of a dead process is taken over) and deletes the leftovers of
    /// killed runs. Fails with a message naming the other run if one is writing the folder.
    pub fn acquire(out: &Path) -> Result<OutputLock> {
        let (parent, name) = split(out)?;
        std::fs::create_dir_all(&parent).map_err(|e| io(&parent, e))?;
        let lock = parent.join(format!(".{name}.lock"));
        for _ in 0..2 {
            match std::fs::OpenOptions::new().write(true).create_new(true).open(&lock) {
                Ok(mut f) => {
                    use std::io::Write;
                    write!(f, "{}", std::process::id()).map_err(|e| io(&lock, e))?;
                    let l = OutputLock {
                        out: out.to_path_buf(),
                        parent,
                        name,
                        lock,
                    };
                    l.clean()?;
                    l.check_replaceable()?;
                    return Ok(l);
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let pid = std::fs::read_to_string(&lock)
                        .ok()
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    match pid {
                        Some(p) if alive(p) => {
                            return Err(Error::Io {
                                file: out.display().to_string(),
                                err: std::io::Error::new(
                                    std::io::ErrorKind::WouldBlock,
                                    format!(
                                        "another posture-opt run (pid {p}) is writing this folder (lock {}); wait \
                                         for it to finish or choose another --out",
                                        lock.display()
                                    ),
                                ),
                            })
                        }
                        // A dead run's lock (or one being written this instant): take it over.
                        _ => {
                            let _ = std::fs::remove_file(&lock);
                        }
                    }
                }
                Err(e) => return Err(io(&lock, e)),
            }
        }
        Err(io(&lock, std::io::Error::other("could not take the lock")))
    }

    /// Refuses (before any work) to replace a folder that is not an earlier output set.
    fn check_replaceable(&self) -> Result<()> {
        let out = self.parent.join(&self.name);
        if out.exists() && !is_output_set(&out) {
            return Err(Error::invalid(
                "--out",
                self.out.display(),
                "exists and is not an output folder of posture-opt (no .manifest or summary.json); a run replaces \
                 its folder as a whole, so give a new, empty or earlier output folder",
            ));
        }
        Ok(())
    }

    /// Deletes leftover staging folders; restores a set moved away by an interrupted two-rename swap.
    fn clean(&self) -> Result<()> {
        let out = self.parent.join(&self.name);
        let rd = std::fs::read_dir(&self.parent).map_err(|e| io(&self.parent, e))?;
        for entry in rd.flatten() {
            let n = entry.file_name().to_string_lossy().to_string();
            let p = entry.path();
            if n.starts_with(&format!(".{}.old-", self.name)) && !out.exists() {
                std::fs::rename(&p, &out).map_err(|e| io(&out, e))?;
            } else if n.starts_with(&format!(".{}.staging-", self.name))
                || n.starts_with(&format!(".{}.old-", self.name))
            {
                std::fs::remove_dir_all(&p).map_err(|e| io(&p, e))?;
            }
        }
        Ok(())
    }

    /// Writes a whole output set with `write` into a staging folder, adds the manifest and swaps the set in.
    /// Returns the written paths as they are in the output folder. On any error the output folder is unchanged.
    pub fn write_set(&self, write: impl FnOnce(&Path) -> Result<Vec<PathBuf>>) -> Result<Vec<PathBuf>> {
        let out = self.parent.join(&self.name);
        self.check_replaceable()?;
        let stage = self
            .parent
            .join(format!(".{}.staging-{}", self.name, std::process::id()));
        let _ = std::fs::remove_dir_all(&stage);
        std::fs::create_dir(&stage).map_err(|e| io(&stage, e))?;
        let result = write(&stage).and_then(|written| {
            let body = manifest(&stage)?;
            super::files::write_atomic(&stage.join(MANIFEST), body.as_bytes())?;
            swap(&stage, &out, &self.parent, &self.name)?;
            Ok(written
                .into_iter()
                .map(|p| match p.strip_prefix(&stage) {
                    Ok(rel) => self.out.join(rel),
                    Err(_) => p,
                })
                .collect())
        });
        let _ = std::fs::remove_dir_all(&stage);
        result
    }
}

/// An empty folder, or one holding a set of an earlier run.
fn is_output_set(dir: &Path) -> bool {
    dir.join(MANIFEST).exists()
        || dir.join("summary.json").exists()
        || std::fs::read_dir(dir).map(|mut r| r.next().is_none()).unwrap_or(false)
}

/// Every regular file of `dir` (recursively, the manifest excepted) as `name\tbytes\tfnv1a64`, sorted.
pub fn manifest(dir: &Path) -> Result<String> {
    let mut lines = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).map_err(|e| io(&d, e))?.flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap_or(&p).display().to_string();
                if rel == MANIFEST {
                    continue;
                }
                let bytes = std::fs::read(&p).map_err(|e| io(&p, e))?;
                let mut h: u64 = 0xcbf29ce484222325;
                for b in &bytes {
                    h = (h ^ *b as u64).wrapping_mul(0x100000001b3);
                }
                lines.push(format!("{rel}\t{}\t{h:016x}", bytes.len()));
            }
        }
    }
    lines.sort();
    Ok(lines.join("\n") + "\n")
}

/// Puts `stage` at `out`; afterwards `stage` holds the old set (if any).
fn swap(stage: &Path, out: &Path, parent: &Path, name: &str) -> Result<()> {
    if !out.exists() {
        return std::fs::rename(stage, out).map_err(|e| io(out, e));
    }
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{renameat_with, RenameFlags, CWD};
        if renameat_with(CWD, stage, CWD, out, RenameFlags::EXCHANGE).is_ok() {
            return Ok(());
        }
    }
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    std::fs::rename(out, &old).map_err(|e| io(out, e))?;
    if let Err(e) = std::fs::rename(stage, out) {
        let _ = std::fs::rename(&old, out);
        return Err(io(out, e));
    }
    std::fs::rename(&old, stage).map_err(|e| io(stage, e))
}
