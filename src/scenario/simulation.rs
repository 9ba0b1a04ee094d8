//! The `simulate` output set: per walk `timeseries_<name>.csv` and `events_<name>.csv`, `columns.json` and one
//! `summary.json`.
//! The command line and the Python package (`Simulation.write`) both write it through [`write`].

use super::files::write_new;
use crate::error::Result;
use crate::simulate::output;
use crate::simulate::walk::WalkResult;
use std::path::{Path, PathBuf};

/// Writes one walk's files into `dir` (a staging folder): `timeseries_<name>.csv` and `events_<name>.csv`
/// ([`output::file_names`]). `solve`, `simulate` and Python write every walk through this function, so the same
/// walk has the same files and columns whatever wrote it. Returns the files written.
pub fn write_walk(dir: &Path, posture: &str, r: &WalkResult) -> Result<Vec<PathBuf>> {
    let (ts, ev) = output::file_names(posture, r);
    write_new(&dir.join(&ts), output::timeseries_csv(r).as_bytes())?;
    write_new(&dir.join(&ev), output::events_csv(&r.events).as_bytes())?;
    Ok(vec![dir.join(ts), dir.join(ev)])
}

/// Writes `columns.json` for the walks `runs` into `dir` (nothing when there are none). Returns the files written.
pub fn write_columns(dir: &Path, runs: &[&WalkResult]) -> Result<Vec<PathBuf>> {
    let Some(r) = runs.first() else {
        return Ok(Vec::new());
    };
    let p = dir.join("columns.json");
    write_new(&p, crate::simulate::columns::walk_columns_json(&r.record).as_bytes())?;
    Ok(vec![p])
}

/// Writes the files of `runs` (walked from `posture`), `columns.json` and `summary` (summary.json's text) into
/// the folder `dir` as it is (a staging folder). Returns the files written.
pub fn write_into(dir: &Path, posture: &str, runs: &[WalkResult], summary: &str) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for r in runs {
        files.extend(write_walk(dir, posture, r)?);
    }
    files.extend(write_columns(dir, &runs.iter().collect::<Vec<_>>())?);
    write_new(&dir.join("summary.json"), summary.as_bytes())?;
    files.push(dir.join("summary.json"));
    Ok(files)
}

/// [`write_into`] as the output set `out` (through [`super::staging`]: locked, staged, swapped in whole).
pub fn write(out: &Path, posture: &str, runs: &[WalkResult], summary: &str) -> Result<Vec<PathBuf>> {
    super::staging::write_set(out, |stage| write_into(stage, posture, runs, summary))
}
