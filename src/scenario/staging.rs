//! The output-set writer: every command that writes a folder (`solve`, `simulate`, `study`, `study merge`, a study
//! shard, and the Python package's `report`/`study`) writes it through [`OutputSet`].
//!
//! - **Lock.** [`OutputSet::acquire`] takes an OS file lock beside the folder ([`super::lock`]) for the whole run;
//!   a second run into the same folder is refused (exit 1). The kernel releases it when the process dies.
//! - **Staging.** The whole set is written into a staging folder beside the target, `.<name>.posture-opt-stage.<pid>`,
//!   whose `.manifest` says "being written" from its creation; at the end the manifest lists every file (size and
//!   FNV-1a hash), the staging folder takes the replaced folder's permissions and is swapped with the target by one
//!   atomic exchange (Linux `renameat2(RENAME_EXCHANGE)` through rustix; elsewhere two renames, the old set parked
//!   as `.<name>.posture-opt-old.<pid>` and put back by the next run if interrupted between them).
//! - **Ownership.** It replaces only an empty folder or one whose manifest accounts for every entry, unchanged
//!   ([`super::manifest::ownership`]). A folder holding anything else is refused with exit 1, before any work and
//!   again just before the swap, and left untouched. The replaced set is deleted file by file from its manifest.
//! - **Leftovers.** It deletes only leftovers of its own: beside the target, named as above and holding one of
//!   its manifests. Anything else, whatever its name, is left alone.

use super::files::{is_own_leftover, keep_mode, own_leftover, place, refused, write_new};
use super::lock::FileLock;
pub use super::manifest::{manifest, MANIFEST};
use super::manifest::{ownership, remove_listed, Ownership, HEADER_PARTIAL};
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// A locked output folder; dropping it releases the lock.
#[derive(Debug)]
pub struct OutputSet {
    /// The folder as the user named it (shown in messages and in the returned paths).
    shown: PathBuf,
    parent: PathBuf,
    name: String,
    _lock: FileLock,
}

/// Writes a whole output set into `out` with `write` (given the staging folder; it returns the files it wrote):
/// [`OutputSet::acquire`], then [`OutputSet::write`].
pub fn write_set(out: &Path, write: impl FnOnce(&Path) -> Result<Vec<PathBuf>>) -> Result<Vec<PathBuf>> {
    OutputSet::acquire(out)?.write(write)
}

impl OutputSet {
    /// Takes the folder's lock, deletes the leftovers of killed runs into it and checks that it may be replaced.
    pub fn acquire(out: &Path) -> Result<OutputSet> {
        let (parent, name) = place(out)?;
        let lock = FileLock::acquire(&parent, &name, out)?;
        let set = OutputSet {
            shown: out.to_path_buf(),
            parent,
            name,
            _lock: lock,
        };
        set.clean()?;
        set.check_replaceable()?;
        Ok(set)
    }

    fn target(&self) -> PathBuf {
        self.parent.join(&self.name)
    }

    /// Refuses (exit 1) a target that is not a folder, or a folder this writer cannot prove it wrote.
    fn check_replaceable(&self) -> Result<()> {
        let out = self.target();
        let m = match std::fs::symlink_metadata(&out) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(Error::io(&self.shown, e)),
            Ok(m) => m,
        };
        if !m.is_dir() {
            return Err(refused(&self.shown, "exists and is not a folder; nothing written"));
        }
        match ownership(&out)? {
            Ownership::Empty | Ownership::Ours => Ok(()),
            Ownership::Partial => Err(refused(&self.shown, "is a posture-opt staging folder; nothing written")),
            Ownership::Foreign(why) => Err(refused(
                &self.shown,
                format!(
                    "{why}; a run replaces its output folder as a whole, so nothing was written or deleted: choose \
                     another output folder, or move those files away"
                ),
            )),
        }
    }

    /// Deletes this output's staging folders left by killed runs; puts back a set parked by an interrupted
    /// two-rename swap. Only folders named as its own and holding one of its manifests are touched.
    fn clean(&self) -> Result<()> {
        let out = self.target();
        let rd = std::fs::read_dir(&self.parent).map_err(|e| Error::io(&self.parent, e))?;
        for entry in rd.flatten() {
            let n = entry.file_name().to_string_lossy().to_string();
            let (stage, old) = (
                is_own_leftover(&n, &self.name, "stage"),
                is_own_leftover(&n, &self.name, "old"),
            );
            if !(stage || old) || !entry.file_type().is_ok_and(|t| t.is_dir()) {
                continue;
            }
            let p = entry.path();
            match ownership(&p)? {
                Ownership::Ours if old && !out.exists() => std::fs::rename(&p, &out).map_err(|e| Error::io(&out, e))?,
                Ownership::Ours => remove_listed(&p)?,
                Ownership::Partial => std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?,
                Ownership::Empty => std::fs::remove_dir(&p).map_err(|e| Error::io(&p, e))?,
                Ownership::Foreign(_) => {}
            }
        }
        Ok(())
    }

    /// Writes the whole set with `write` into a staging folder, adds the manifest and swaps the set in. Returns
    /// the written paths as they are in the output folder. On any error the output folder is unchanged and the
    /// staging folder deleted.
    pub fn write(&self, write: impl FnOnce(&Path) -> Result<Vec<PathBuf>>) -> Result<Vec<PathBuf>> {
        self.check_replaceable()?;
        let stage = self.parent.join(own_leftover(&self.name, "stage"));
        if stage.exists() {
            std::fs::remove_dir_all(&stage).map_err(|e| Error::io(&stage, e))?;
        }
        std::fs::create_dir(&stage).map_err(|e| Error::io(&stage, e))?;
        let result = write_new(&stage.join(MANIFEST), format!("{HEADER_PARTIAL}\n").as_bytes())
            .and_then(|_| write(&stage))
            .and_then(|written| {
                let body = manifest(&stage)?;
                write_new(&stage.join(MANIFEST), body.as_bytes())?;
                keep_mode(&self.target(), &stage)?;
                self.check_replaceable()?;
                self.swap(&stage)?;
                Ok(written)
            });
        match &result {
            // `stage` now holds the replaced set (if any): ours, checked just before the swap.
            Ok(_) if stage.join(MANIFEST).exists() => remove_listed(&stage)?,
            Ok(_) => {
                let _ = std::fs::remove_dir(&stage);
            }
            Err(_) => {
                let _ = std::fs::remove_dir_all(&stage);
            }
        }
        Ok(result?
            .into_iter()
            .map(|p| match p.strip_prefix(&stage) {
                Ok(rel) => self.shown.join(rel),
                Err(_) => p,
            })
            .collect())
    }

    /// Puts `stage` at the target; afterwards `stage` holds the old set (if any).
    fn swap(&self, stage: &Path) -> Result<()> {
        let out = self.target();
        if !out.exists() {
            return std::fs::rename(stage, &out).map_err(|e| Error::io(&self.shown, e));
        }
        #[cfg(target_os = "linux")]
        {
            use rustix::fs::{renameat_with, RenameFlags, CWD};
            if renameat_with(CWD, stage, CWD, &out, RenameFlags::EXCHANGE).is_ok() {
                return Ok(());
            }
        }
        let old = self.parent.join(own_leftover(&self.name, "old"));
        std::fs::rename(&out, &old).map_err(|e| Error::io(&self.shown, e))?;
        if let Err(e) = std::fs::rename(stage, &out) {
            let _ = std::fs::rename(&old, &out);
            return Err(Error::io(&self.shown, e));
        }
        std::fs::rename(&old, stage).map_err(|e| Error::io(stage, e))
    }
}
