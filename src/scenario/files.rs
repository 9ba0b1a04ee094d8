//! Atomic file writes shared by every output, and the I/O error every output reports.

use crate::error::{Error, Result};
use std::path::Path;

/// The library's I/O error for `path` (exit code 1; the message names the file).
pub fn io_error(path: &Path, err: std::io::Error) -> Error {
    Error::Io {
        file: path.display().to_string(),
        err,
    }
}

/// Writes `contents` to `path` atomically: a temporary file in the same folder, then a rename, so a reader never
/// sees a half-written file. Creates the folder if needed.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    let io = io_error;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("out"),
        std::process::id()
    ));
    std::fs::write(&tmp, contents).map_err(|e| io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io(path, e))
}
