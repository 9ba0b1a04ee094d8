//! The `study` outputs: study.csv, one run_NNN.json per run and the study report, from the records of every run
//! (a single run or merged shards write through this one function, so their files are byte-identical). The
//! command line and the Python package both call it.

use super::files::write_new;
use crate::error::Result;
use crate::problem::Problem;
use crate::report::{truth, ReportInputs, WalkSeries};
use crate::study::shard::{self, RunRecord};
use crate::study::Run;
use std::path::{Path, PathBuf};

/// Writes study.csv and (unless `csv_only`) the per-run files and the report from the records of every run of
/// `runs` (index order) as the output set `out` (through [`super::staging`]). Returns the CSV.
pub fn write_outputs(pb: &Problem, runs: &[Run], records: &[RunRecord], out: &Path, csv_only: bool) -> Result<String> {
    let mut csv = String::new();
    super::staging::write_set(out, |stage| {
        let (text, files) = write_into(pb, runs, records, stage, csv_only)?;
        csv = text;
        Ok(files)
    })?;
    Ok(csv)
}

/// [`write_outputs`] into the folder `out` as it is (a staging folder). Returns the CSV and the files written.
pub fn write_into(
    pb: &Problem,
    runs: &[Run],
    records: &[RunRecord],
    out: &Path,
    csv_only: bool,
) -> Result<(String, Vec<PathBuf>)> {
    let csv = shard::csv_of(records);
    let mut files = vec![out.join("study.csv")];
    write_new(&files[0], csv.as_bytes())?;
    if !csv_only {
        let mut walks = Vec::new();
        let mut rises = Vec::new();
        let mut data_files = vec!["study.csv".to_string()];
        for r in records {
            let run = &runs[r.index];
            let name = format!("run_{:03}.json", r.index);
            files.push(out.join(&name));
            write_new(&out.join(&name), r.run_json.as_bytes())?;
            data_files.push(name);
            if let Some(w) = &r.walk {
                let rise = run.rise.unwrap_or(pb.spec.terrain.rise);
                let gain = truth::gain_name(run.gain);
                let label = match run.rise {
                    Some(h) => format!("{} posture, δh = {} m, {gain}", run.posture, truth::num(h)),
                    None => format!("{} posture, {gain}", run.posture),
                };
                let mut s = WalkSeries::from_record(&label, &run.posture, run.gain, rise, w, 0.0);
                s.health = serde_json::from_str::<serde_json::Value>(&r.run_json)
                    .ok()
                    .and_then(|v| v.get("summary").and_then(truth::Health::from_summary));
                if let Some(m) = &r.metrics {
                    s.drmsi_mean = Some(m.value.drmsi_mean);
                    s.drmsi_noise = Some(m.noise.drmsi_mean);
                    s.window_surface_mean = Some(m.value.drmsi_window_surface_mean);
                }
                if run.rise.is_some() && pb.spec.study.rises.len() > 1 {
                    rises.push(s);
                } else {
                    walks.push(s);
                }
            }
        }
        let inputs = ReportInputs {
            walks,
            rises,
            sweep: None,
            tables: super::study_table::claims_table(&csv)
                .into_iter()
                .chain([super::study_table::runs_table(runs, records)])
                .collect(),
            data_files,
            ..pb.report_inputs()
        };
        files.extend(crate::report::write_report(out, &inputs)?);
    }
    Ok((csv, files))
}
