//! The `simulate` output set: per walk `timeseries_<label>.csv` and `events_<label>.csv`, and one `summary.json`.
//! The command line and the Python package (`Simulation.write`) both write it through [`write`].

use super::files::write_new;
use crate::error::Result;
use crate::simulate::output;
use crate::simulate::walk::WalkResult;
use std::path::{Path, PathBuf};

/// Writes the files of `runs` and `summary` (summary.json's text) into the folder `dir` as it is (a staging
/// folder). Returns the files written.
pub fn write_into(dir: &Path, runs: &[WalkResult], summary: &str) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for r in runs {
        let (ts, ev) = output::file_names(r);
        write_new(&dir.join(&ts), output::timeseries_csv(r).as_bytes())?;
        write_new(&dir.join(&ev), output::events_csv(&r.events).as_bytes())?;
        files.extend([dir.join(ts), dir.join(ev)]);
    }
    write_new(&dir.join("summary.json"), summary.as_bytes())?;
    files.push(dir.join("summary.json"));
    Ok(files)
}

/// [`write_into`] as the output set `out` (through [`super::staging`]: locked, staged, swapped in whole).
pub fn write(out: &Path, runs: &[WalkResult], summary: &str) -> Result<Vec<PathBuf>> {
    super::staging::write_set(out, |stage| write_into(stage, runs, summary))
}
