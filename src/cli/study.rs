//! `posture-opt study`: the grid of the file's `study` section, in parallel, one CSV row per run; `--shard I/N`
//! runs one slice of it and `study merge` joins the slices into the same files.

use crate::ProblemArgs;
use anyhow::Result;
use posture_opt::problem::Problem;
use posture_opt::scenario::files::write_new;
use posture_opt::scenario::staging::OutputSet;
use posture_opt::study::shard::{self, RunRecord, Shard, ShardFile};
use posture_opt::study::{self, Run};
use std::path::{Path, PathBuf};

/// Arguments of `posture-opt study`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct StudyArgs {
    /// `merge`, or none to run the grid.
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    /// The problem (absent only with `merge`).
    #[command(flatten)]
    pub problem: Option<ProblemArgs>,
    /// Run only shard I of N (1-based) of the grid, a contiguous block of run indices, and write
    /// `shard.json` for `study merge` (default folder `out/<problem name>/shards/shard-I-of-N/`). Without it,
    /// a Slurm array task's `SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` (0-based) and `SLURM_ARRAY_TASK_COUNT`
    /// are used when set.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Worker threads, 0–256 (default 0: all cores). The CSV does not depend on it.
    #[arg(long, default_value_t = 0, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(0..=256))]
    pub threads: usize,
    /// Output folder (default `out/<problem name>/study/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only the CSV (no per-run files, no figures): what the determinism check compares.
    #[arg(long)]
    pub csv_only: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Subcommands of `posture-opt study`.
#[derive(clap::Subcommand, Debug)]
pub enum StudyCommand {
    /// Join the `shard.json` of every shard folder into the study.csv, per-run files and figures of a single
    /// run (byte-identical). Run it from the directory the shards were started in (it reloads the problem file).
    Merge(MergeArgs),
}

/// Arguments of `posture-opt study merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Shard folders, in any order.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder (default `out/<problem name>/study/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only the CSV.
    #[arg(long)]
    pub csv_only: bool,
}

/// Runs the study grid (or one shard of it), or merges shards.
pub fn run(args: &StudyArgs) -> Result<()> {
    let problem = match (&args.command, &args.problem) {
        (Some(StudyCommand::Merge(m)), _) => return merge(m),
        (None, Some(p)) => p,
        (None, None) => anyhow::bail!("study: name a problem file, or `study merge DIR...`"),
    };
    let t0 = std::time::Instant::now();
    let pb = Problem::load_with(&problem.problem, &problem.set)?;
    let all_runs = study::expand(&pb.spec.study, &pb.spec.simulation.gains);
    let shard = match &args.shard {
        Some(s) => Some(Shard::parse(s, "--shard")?),
        None => Shard::from_env(|k| std::env::var(k).ok())?,
    };
    let runs = match shard {
        Some(s) => shard::select(&all_runs, s),
        None => &all_runs[..],
    };
    let study_dir = Path::new("out").join(&pb.spec.name).join("study");
    let out = match (&args.out, shard) {
        (Some(o), _) => o.clone(),
        (None, Some(s)) => Path::new("out")
            .join(&pb.spec.name)
            .join("shards")
            .join(format!("shard-{}-of-{}", s.index, s.count)),
        (None, None) => study_dir,
    };
    // The folder is locked for the whole run; the set is written beside it and swapped in whole.
    let set = OutputSet::acquire(&out)?;
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::new(runs.len() as u64);
        b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        b.set_message(format!("study {}", pb.spec.name));
        b
    };
    let tick = || bar.inc(1);
    let results = study::run_all(runs, args.threads, &tick, &|ov, which| {
        Problem::study_point(&problem.problem, &problem.set, ov, which)
    })?;
    bar.finish_and_clear();
    if !results.is_empty() && results.iter().all(|r| r.outcome.is_err()) {
        // Every run failed: if the problem itself has no nominal (e.g. an unreachable head target), that is the
        // error, with the exit code every other command gives it (3 for infeasible).
        posture_opt::optimize::nominal(&pb.optimize_inputs())?;
    }
    let records: Vec<RunRecord> = results.iter().map(RunRecord::of).collect();
    let threads = if args.threads == 0 {
        rayon::current_num_threads()
    } else {
        args.threads
    };
    if let Some(s) = shard {
        let file = ShardFile {
            problem: problem.problem.display().to_string(),
            set: problem.set.clone(),
            problem_hash: shard::problem_hash(&pb.json),
            shard: s,
            total_runs: all_runs.len(),
            records,
        };
        let body = serde_json::to_string(&file)?;
        set.write(|stage| {
            write_new(&stage.join("shard.json"), body.as_bytes())?;
            Ok(vec![stage.join("shard.json")])
        })?;
        return super::emit(&format!(
            "shard {}/{}: runs {:?} of {} on {threads} threads in {:.2} s; wrote {}\n",
            s.index,
            s.count,
            s.range(all_runs.len()),
            all_runs.len(),
            t0.elapsed().as_secs_f64(),
            out.join("shard.json").display()
        ));
    }
    let mut text = write_outputs(&set, &pb, &all_runs, &records, args.csv_only)?;
    text.push_str(&format!(
        "{} runs on {threads} threads in {:.2} s; wrote {}\n",
        runs.len(),
        t0.elapsed().as_secs_f64(),
        out.display()
    ));
    super::emit(&text)
}

fn merge(m: &MergeArgs) -> Result<()> {
    if let Some(out) = &m.out {
        // Refused before reading a shard if the folder is busy or not ours.
        drop(OutputSet::acquire(out)?);
    }
    let mut shards = Vec::new();
    for d in &m.dirs {
        shards.push((d.join("shard.json").display().to_string(), shard::read_shard(d)?));
    }
    let (head, records) = shard::merge(shards)?;
    let pb = Problem::load_with(Path::new(&head.problem), &head.set)?;
    if shard::problem_hash(&pb.json) != head.problem_hash {
        anyhow::bail!(
            "{}: the problem changed since the shards ran (hash {} ≠ the shards' {}); rerun them",
            head.problem,
            shard::problem_hash(&pb.json),
            head.problem_hash
        );
    }
    let all_runs = study::expand(&pb.spec.study, &pb.spec.simulation.gains);
    let out = m
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&pb.spec.name).join("study"));
    let set = OutputSet::acquire(&out)?;
    let mut text = write_outputs(&set, &pb, &all_runs, &records, m.csv_only)?;
    text.push_str(&format!(
        "merged {} shards, {} runs; wrote {}\n",
        head.shard.count,
        records.len(),
        out.display()
    ));
    super::emit(&text)
}

/// Writes study.csv, the per-run files and the report as the set `set`; returns the CSV.
fn write_outputs(set: &OutputSet, pb: &Problem, runs: &[Run], records: &[RunRecord], csv_only: bool) -> Result<String> {
    let mut csv = String::new();
    set.write(|stage| {
        let (text, files) = posture_opt::scenario::study::write_into(pb, runs, records, stage, csv_only)?;
        csv = text;
        Ok(files)
    })?;
    Ok(csv)
}
