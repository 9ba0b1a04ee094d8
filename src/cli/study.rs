//! `posture-opt study`: the grid of the file's `study` section, in parallel, one CSV row per run.

use crate::ProblemArgs;
use anyhow::Result;
use posture_opt::problem::Problem;
use posture_opt::report::{ReportInputs, SampleTable, WalkSeries};
use posture_opt::simulate::walk;
use posture_opt::study;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct StudyArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Worker threads, 0–256 (default 0: all cores). The CSV does not depend on it.
    #[arg(long, default_value_t = 0, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=256))]
    pub threads: usize,
    /// Output folder (default `out/<problem name>/study/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only the CSV (no per-run files, no figures): what the determinism check compares.
    #[arg(long)]
    pub csv_only: bool,
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: &StudyArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let runs = study::expand(&pb.spec.study, &pb.spec.simulation.gains);
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(runs.len() as u64);
        b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        b.set_message(format!("study {}", pb.spec.name));
        b
    };
    let tick = || bar.inc(1);
    let results = study::run_all(&args.problem.problem, &args.problem.set, &runs, args.threads, &tick)?;
    bar.finish_and_clear();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&pb.spec.name).join("study"));
    let csv = study::csv(&results);
    super::write_atomic(&out.join("study.csv"), csv.as_bytes())?;
    let mut text = csv.clone();
    if !args.csv_only {
        let mut walks = Vec::new();
        let mut rises = Vec::new();
        let mut data_files = vec!["study.csv".to_string()];
        for r in &results {
            let name = format!("run_{:03}.json", r.run.index);
            let body = match &r.outcome {
                Ok((m, w)) => {
                    serde_json::json!({"run": r.run, "overrides": r.run.overrides(), "metrics": m, "summary": w.summary})
                }
                Err(e) => serde_json::json!({"run": r.run, "overrides": r.run.overrides(), "error": e}),
            };
            super::write_atomic(&out.join(&name), serde_json::to_string_pretty(&body)?.as_bytes())?;
            data_files.push(name);
            if let Ok((_, w)) = &r.outcome {
                let feet: Vec<[u8; 2]> = w.meta.iter().map(|m| [m.states[0] as u8, m.states[1] as u8]).collect();
                let cts: Vec<Vec<_>> = w
                    .meta
                    .iter()
                    .map(|m| m.contacts.iter().flatten().copied().collect())
                    .collect();
                let table = SampleTable {
                    columns: &w.columns,
                    rows: &w.rows,
                    feet: &feet,
                    contacts: &cts,
                    snapshot_dt: 0.0,
                };
                let rise = r.run.rise.unwrap_or(pb.spec.terrain.rise);
                let label = match r.run.rise {
                    Some(h) => format!("{}, δh = {h} m, {}", r.run.posture, walk::gain_label(r.run.gain)),
                    None => format!("{}, {}", r.run.posture, walk::gain_label(r.run.gain)),
                };
                if let Ok(s) = WalkSeries::from_table(&label, &r.run.posture, r.run.gain, rise, &pb.model, &table) {
                    if r.run.rise.is_some() && pb.spec.study.rises.len() > 1 {
                        rises.push(s);
                    } else {
                        walks.push(s);
                    }
                }
            }
        }
        let inputs = ReportInputs {
            problem: &pb,
            postures: Vec::new(),
            history: Vec::new(),
            walks,
            rises,
            sweep: None,
            tables: vec![("Study".into(), csv.clone())],
            problem_json: pb.json.clone(),
            data_files,
        };
        posture_opt::report::write_report(&out, &inputs)?;
    }
    text.push_str(&format!(
        "{} runs on {} threads in {:.2} s; wrote {}\n",
        runs.len(),
        if args.threads == 0 {
            rayon::current_num_threads()
        } else {
            args.threads
        },
        t0.elapsed().as_secs_f64(),
        out.display()
    ));
    super::emit(&text)
}
