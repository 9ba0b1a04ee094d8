//! `study.csv`: one row per run, written and read with the `csv` crate (a failed run's message is quoted where
//! it must be, so a comma in it does not shift the columns).

use super::RunResult;
use crate::simulate::metrics::{Measured, WalkMetrics, FIELDS};
use crate::simulate::output::{csv_text, Shortest};
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;
use std::collections::HashMap;

/// Decimals of a metric's value in the CSV.
const VALUE_DECIMALS: usize = 9;
/// Significant digits − 1 of a metric's noise in the CSV (`{:.3e}`).
const NOISE_DIGITS: usize = 3;
/// Decimals of the posture's static DRMSI.
const POSTURE_DRMSI_DECIMALS: usize = 6;

/// One row of the study CSV: the run, then its outcome (or the failure and empty cells).
struct CsvRow<'a>(&'a RunResult);

impl Serialize for CsvRow<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let (run, outcome) = (&self.0.run, &self.0.outcome);
        let mut seq = s.serialize_seq(None)?;
        seq.serialize_element(&run.index)?;
        seq.serialize_element(&run.posture)?;
        for g in run.gain {
            seq.serialize_element(&Shortest(g))?;
        }
        seq.serialize_element(&run.rise.map(Shortest))?;
        for (_, v) in &run.fields {
            seq.serialize_element(&Shortest(*v))?;
        }
        match outcome {
            Ok((m, _)) => {
                seq.serialize_element("ok")?;
                seq.serialize_element(&m.steps_completed)?;
                seq.serialize_element(&m.steps_planned)?;
                seq.serialize_element(&m.fell)?;
                let (v, n) = (m.walk.value.values(), m.walk.noise.values());
                for k in 0..FIELDS.len() {
                    seq.serialize_element(&format!("{:.p$}", v[k], p = VALUE_DECIMALS))?;
                    seq.serialize_element(&format!("{:.p$e}", n[k], p = NOISE_DIGITS))?;
                }
                seq.serialize_element(&format!("{:.p$}", m.posture_drmsi, p = POSTURE_DRMSI_DECIMALS))?;
            }
            Err(e) => {
                seq.serialize_element(&format!("failed: {e}"))?;
                // steps_completed, steps_planned, fell, every metric and its noise, posture_drmsi.
                for _ in 0..3 + 2 * FIELDS.len() + 1 {
                    seq.serialize_element("")?;
                }
            }
        }
        seq.end()
    }
}

/// The study CSV: one row per run, in index order, fixed formatting (byte-identical for identical results).
pub fn csv(results: &[RunResult]) -> String {
    let mut header: Vec<String> = ["index", "posture", "k_x", "k_y", "k_z", "rise"]
        .map(String::from)
        .to_vec();
    if let Some(r) = results.first() {
        header.extend(r.run.fields.iter().map(|f| f.0.clone()));
    }
    header.extend(["status", "steps_completed", "steps_planned", "fell"].map(String::from));
    for (name, _) in FIELDS {
        header.push(name.to_string());
        header.push(format!("{name}_noise"));
    }
    header.push("posture_drmsi".into());
    csv_text(&header, results.iter().map(CsvRow), 512 * (results.len() + 1))
}

/// A parsed study CSV row (for the README table).
#[derive(Clone, Debug)]
pub struct Row {
    /// `nominal` or `optimal`.
    pub posture: String,
    /// Visual-lifting gain K_p = diag[k_x, k_y, k_z], N/m.
    pub gain: [f64; 3],
    /// Ladder rise of the run, m (None: the file's terrain).
    pub rise: Option<f64>,
    /// Whether the run walked (status `ok`).
    pub ok: bool,
    /// Steps completed.
    pub steps_completed: usize,
    /// Whether the robot fell.
    pub fell: bool,
    /// The walk's metrics and their noise.
    pub walk: Measured,
}

/// Reads the rows written by [`csv()`], by header name (other columns, such as the study's field columns, are
/// ignored; rows that do not parse are skipped).
pub fn parse_csv(text: &str) -> Vec<Row> {
    let mut reader = csv::ReaderBuilder::new().flexible(true).from_reader(text.as_bytes());
    reader
        .deserialize::<HashMap<String, String>>()
        .filter_map(|r| r.ok())
        .map(|r| {
            let g = |name: &str| r.get(name).map(String::as_str).unwrap_or("");
            let f = |name: &str| g(name).parse::<f64>().unwrap_or(f64::NAN);
            let metrics = |suffix: &str| {
                WalkMetrics::from_values(std::array::from_fn(|k| f(&format!("{}{suffix}", FIELDS[k].0))))
            };
            Row {
                posture: g("posture").to_string(),
                gain: [f("k_x"), f("k_y"), f("k_z")],
                rise: g("rise").parse().ok(),
                ok: g("status") == "ok",
                steps_completed: g("steps_completed").parse().unwrap_or(0),
                fell: g("fell") == "true",
                walk: Measured {
                    value: metrics(""),
                    noise: metrics("_noise"),
                },
            }
        })
        .collect()
}
