//! Studies in shards: run a deterministic slice of the grid per job (a batch scheduler's array task, or one
//! GNU parallel job each), then merge the shard outputs into exactly the files a single run writes.
//!
//! Exactness by construction: a single run and a merge write their outputs from the same [`RunRecord`]s, and a
//! record survives its shard file bit for bit (texts as strings, samples as `f64::to_bits`, so NaN is safe too).
//!
//! Slices are contiguous blocks of run indices: shard I of N (1-based) holds runs
//! `⌊(I−1)·T/N⌋ .. ⌊I·T/N⌋` of the T runs of the grid in [`super::expand`]'s order. Contiguous blocks keep the
//! runs that share a posture (gains vary fastest) in one shard, so each optimum is solved once per shard.

use super::{csv, Run, RunResult};
use crate::error::{Error, Result};
use crate::simulate::record::WalkRecord;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::Path;

/// Shard I of N, I 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I, 1-based.
    pub index: usize,
    /// N.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (1 ≤ I ≤ N). `what` names the source in errors (`--shard`, an environment variable).
    pub fn parse(text: &str, what: &str) -> Result<Shard> {
        let bad = || Error::invalid(what, "shard", format!("expected I/N with 1 ≤ I ≤ N (got {text:?})"));
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The shard of a Slurm job-array task: `SLURM_ARRAY_TASK_ID` offset by `SLURM_ARRAY_TASK_MIN` (0 if unset)
    /// is the 0-based shard number, and `SLURM_ARRAY_TASK_COUNT` the number of shards; so `--array=0-9` and
    /// `--array=1-10` both give shards 1/10 … 10/10. `None` when the variables are not set.
    pub fn from_env(get: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>> {
        let (Some(id), Some(count)) = (get("SLURM_ARRAY_TASK_ID"), get("SLURM_ARRAY_TASK_COUNT")) else {
            return Ok(None);
        };
        let num = |name: &str, v: &str| {
            v.trim()
                .parse::<usize>()
                .map_err(|_| Error::invalid(name, "value", format!("expected a non-negative integer (got {v:?})")))
        };
        let id = num("SLURM_ARRAY_TASK_ID", &id)?;
        let count = num("SLURM_ARRAY_TASK_COUNT", &count)?;
        let min = match get("SLURM_ARRAY_TASK_MIN") {
            Some(m) => num("SLURM_ARRAY_TASK_MIN", &m)?,
            None => 0,
        };
        if id < min || id - min >= count {
            return Err(Error::invalid(
                "SLURM_ARRAY_TASK_ID",
                "value",
                format!(
                    "{id} is outside the array {min}..{} (SLURM_ARRAY_TASK_MIN, _COUNT)",
                    min + count
                ),
            ));
        }
        Ok(Some(Shard {
            index: id - min + 1,
            count,
        }))
    }

    /// Run indices of this shard among `total` runs.
    pub fn range(&self, total: usize) -> Range<usize> {
        (self.index - 1) * total / self.count..self.index * total / self.count
    }
}

/// Everything the study outputs need from one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The run's index in the grid.
    pub index: usize,
    /// The CSV header line and this run's row, as [`csv()`](super::csv) writes them.
    pub csv_header: String,
    /// This run's CSV row (with its line end).
    pub csv_row: String,
    /// The text of the per-run file `run_<index>.json` (the walk summary without its machine-dependent
    /// `wall_time` and `real_time_factor`).
    pub run_json: String,
    /// The walk's samples (`None` if the run failed); its numbers survive the shard file bit for bit.
    pub walk: Option<WalkRecord>,
    /// The walk's metrics and their dt-vs-dt/2 noise (`None` if the run failed).
    pub metrics: Option<crate::simulate::metrics::Measured>,
}

impl RunRecord {
    /// The record of a finished run.
    pub fn of(r: &RunResult) -> RunRecord {
        let text = csv(std::slice::from_ref(r));
        let (header, row) = text.split_at(text.find('\n').map_or(text.len(), |k| k + 1));
        let body = match &r.outcome {
            Ok((m, w)) => {
                // The walk's wall time (and the real-time factor from it) would make two runs of the same study
                // differ; the per-run files keep only what the run determines.
                let mut summary = serde_json::to_value(&w.summary).unwrap_or_default();
                if let Some(o) = summary.as_object_mut() {
                    o.remove("wall_time");
                    o.remove("real_time_factor");
                }
                serde_json::json!({"run": r.run, "overrides": r.run.overrides(), "metrics": m, "summary": summary})
            }
            Err(e) => serde_json::json!({"run": r.run, "overrides": r.run.overrides(), "error": e}),
        };
        let walk = r.outcome.as_ref().ok().map(|(_, w)| w.record.clone());
        RunRecord {
            index: r.run.index,
            csv_header: header.to_string(),
            csv_row: row.to_string(),
            run_json: serde_json::to_string_pretty(&body).unwrap_or_default(),
            walk,
            metrics: r.outcome.as_ref().ok().map(|(m, _)| m.walk),
        }
    }
}

/// The study CSV of records in index order: the same bytes as [`csv()`](super::csv) of their results.
pub fn csv_of(records: &[RunRecord]) -> String {
    match records.first() {
        None => csv(&[]),
        Some(first) => {
            let mut s = first.csv_header.clone();
            records.iter().for_each(|r| s.push_str(&r.csv_row));
            s
        }
    }
}

/// A shard's output file, `shard.json` in the shard's folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardFile {
    /// The problem file as given on the command line (merge reloads it from there) and the `--set` overrides.
    pub problem: String,
    /// The `--set` overrides of the study.
    pub set: Vec<String>,
    /// FNV-1a hash of the problem JSON after overrides: a merge refuses shards of a changed problem.
    pub problem_hash: String,
    /// Which shard this is.
    pub shard: Shard,
    /// Runs of the whole grid.
    pub total_runs: usize,
    /// The records of this shard's runs, in index order.
    pub records: Vec<RunRecord>,
}

/// FNV-1a (64 bit) of the problem JSON after overrides, hex.
pub fn problem_hash(json: &serde_json::Value) -> String {
    let text = serde_json::to_string(json).unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Largest shard file read, bytes (1 GiB: a shard holds every walk of its runs).
pub const MAX_SHARD_BYTES: u64 = 1 << 30;

/// Reads `dir/shard.json` (a regular file of at most [`MAX_SHARD_BYTES`]).
pub fn read_shard(dir: &Path) -> Result<ShardFile> {
    let path = dir.join("shard.json");
    let file = path.display().to_string();
    let text = crate::error::read_text_max(&path, "a shard file", MAX_SHARD_BYTES)?;
    crate::error::from_json_str(&file, &text)
}

/// Checks that `shards` (file name, content) are the N shards of one study, each once, together holding every
/// run once; returns the first shard's header fields and all records in index order.
pub fn merge(shards: Vec<(String, ShardFile)>) -> Result<(ShardFile, Vec<RunRecord>)> {
    let Some((_, first)) = shards.first() else {
        return Err(Error::invalid("study merge", "DIR", "name at least one shard folder"));
    };
    let first = ShardFile {
        records: Vec::new(),
        ..first.clone()
    };
    let mut seen = vec![None; first.shard.count];
    let mut slots: Vec<Option<RunRecord>> = vec![None; first.total_runs];
    for (name, s) in shards {
        let same = |field: &str, ok: bool, what: String| {
            if ok {
                Ok(())
            } else {
                Err(Error::invalid(
                    &name,
                    field,
                    format!("differs from the first shard's ({what})"),
                ))
            }
        };
        same("problem", s.problem == first.problem, first.problem.clone())?;
        same("set", s.set == first.set, format!("{:?}", first.set))?;
        same(
            "problem_hash",
            s.problem_hash == first.problem_hash,
            first.problem_hash.clone(),
        )?;
        same(
            "shard.count",
            s.shard.count == first.shard.count,
            first.shard.count.to_string(),
        )?;
        same(
            "total_runs",
            s.total_runs == first.total_runs,
            first.total_runs.to_string(),
        )?;
        if s.shard.index == 0 || s.shard.index > s.shard.count {
            return Err(Error::invalid(
                &name,
                "shard.index",
                format!("must be in 1..={}", s.shard.count),
            ));
        }
        if let Some(other) = seen[s.shard.index - 1].replace(name.clone()) {
            return Err(Error::invalid(
                &name,
                "shard.index",
                format!("shard {} also in {other}", s.shard.index),
            ));
        }
        let range = s.shard.range(s.total_runs);
        let indices: Vec<usize> = s.records.iter().map(|r| r.index).collect();
        if !indices.iter().copied().eq(range.clone()) {
            return Err(Error::invalid(
                &name,
                "records",
                format!("expected runs {range:?}, found {indices:?}"),
            ));
        }
        for r in s.records {
            let k = r.index;
            slots[k] = Some(r);
        }
    }
    let missing: Vec<String> = (1..=first.shard.count)
        .filter(|i| seen[i - 1].is_none())
        .map(|i| format!("{i}/{}", first.shard.count))
        .collect();
    if !missing.is_empty() {
        return Err(Error::invalid(
            "study merge",
            "DIR",
            format!("missing shards {}", missing.join(", ")),
        ));
    }
    let records = slots.into_iter().flatten().collect();
    Ok((first, records))
}

/// The runs of `runs` (the full grid, index order) that `shard` holds.
pub fn select(runs: &[Run], shard: Shard) -> &[Run] {
    &runs[shard.range(runs.len())]
}
