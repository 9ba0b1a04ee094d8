//! `posture-opt solve` and `posture-opt sweep`.

use super::progress::Progress;
use crate::ProblemArgs;
use anyhow::Result;
use posture_opt::optimize::Method;
use posture_opt::problem::Problem;
use posture_opt::simulate::output::{csv_text, Shortest};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `posture-opt solve`.
#[derive(clap::Args, Debug)]
pub struct SolveArgs {
    /// The problem file and its overrides.
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Output folder (default `out/<problem name>/solve/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the file's solver: `sqp` or `nelder_mead`.
    #[arg(long, value_parser = <Method as std::str::FromStr>::from_str)]
    pub method: Option<Method>,
    /// No progress indicator.
    #[arg(long)]
    pub quiet: bool,
    /// Embed the figures in report.html as data URIs (by default it links the files beside it).
    #[arg(long)]
    pub embed_images: bool,
}

/// Arguments of `posture-opt sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The problem file and its overrides.
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The fixed variable: `waist_height` or a joint name.
    #[arg(long)]
    pub var: String,
    /// First value (default: the free optimum's value − 0.04 m for the waist height, − 0.2 rad for a joint).
    #[arg(long)]
    pub from: Option<f64>,
    /// Last value (default: the free optimum's value + 0.04 m, or + 0.2 rad).
    #[arg(long)]
    pub to: Option<f64>,
    /// Number of evenly spaced values (≥ 2, default 9); the free optimum's own value is added when inside.
    #[arg(long)]
    pub steps: Option<usize>,
    /// CSV file (default `out/<problem name>/sweep_<var>.csv`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the file's solver: `sqp` or `nelder_mead`.
    #[arg(long, value_parser = <Method as std::str::FromStr>::from_str)]
    pub method: Option<Method>,
    /// No progress indicator.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs the solve pipeline and swaps its output set into the output folder.
pub fn solve(args: &SolveArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| Path::new("out").join(&pb.spec.name).join("solve"));
    // The folder is locked for the whole run; the set is written beside it and swapped in whole.
    let set = posture_opt::scenario::staging::OutputSet::acquire(&out)?;
    let mut progress: Option<Progress> = None;
    let solved = posture_opt::scenario::solve::solve(&pb, args.method, &mut |stage| {
        if let Some(p) = progress.take() {
            p.finish();
        }
        progress = Some(Progress::start(stage, args.quiet));
    });
    if let Some(p) = progress.take() {
        p.finish();
    }
    let solved = solved?;
    // Everything is computed before anything is written: a failure leaves the folder as it was.
    let files = set.write(|stage| solved.write_with(&pb, stage, args.embed_images))?;
    let mut text = solved.text.clone();
    let _ = writeln!(
        text,
        "wrote {} ({} files) in {:.2} s",
        out.display(),
        files.len(),
        t0.elapsed().as_secs_f64()
    );
    super::emit(&text)
}

/// Sweeps the optimum DRMSI over one fixed variable and writes the CSV.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    use posture_opt::scenario::sweep;
    let mut text = String::new();
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let req = sweep::SweepRequest {
        var: &args.var,
        from: args.from,
        to: args.to,
        steps: args.steps,
        method: args.method,
    };
    let mut progress: Option<Progress> = None;
    let run = sweep::run(&pb, &req, &mut |stage| {
        if let Some(p) = progress.take() {
            p.finish();
        }
        progress = Some(Progress::start(stage, args.quiet));
    });
    if let Some(p) = progress.take() {
        p.finish();
    }
    let run = run?;
    let csv = sweep_csv(&run.points);
    let best = &run.points[run.best];
    let out = args.out.clone().unwrap_or_else(|| {
        Path::new("out")
            .join(&pb.spec.name)
            .join(format!("sweep_{}.csv", args.var))
    });
    super::write_output(Some(&out), &csv)?;
    let _ = write!(text, "{csv}");
    let _ = writeln!(
        text,
        "best {} = {} (DRMSI {:.6}; the free optimum: {} = {}, DRMSI {:.6}); wrote {}",
        args.var,
        best.value,
        best.drmsi,
        args.var,
        run.at,
        run.free.optimal.drmsi,
        out.display()
    );
    super::emit(&text)
}

/// One row of `sweep_<var>.csv` (numbers in Rust's shortest round-trip form).
#[derive(serde::Serialize)]
struct SweepRow {
    value: Shortest,
    drmsi: Shortest,
    status: &'static str,
    head_error: Shortest,
    zmp_margin: Shortest,
    max_violation: Shortest,
    iterations: usize,
}

/// `sweep_<var>.csv`: one row per fixed value.
fn sweep_csv(points: &[posture_opt::scenario::sweep::SweepPoint]) -> String {
    let header = [
        "value",
        "drmsi",
        "status",
        "head_error",
        "zmp_margin",
        "max_violation",
        "iterations",
    ];
    let rows = points.iter().map(|p| SweepRow {
        value: Shortest(p.value),
        drmsi: Shortest(p.drmsi),
        status: p.status.name(),
        head_error: Shortest(p.head_error),
        zmp_margin: Shortest(p.zmp_margin.unwrap_or(f64::NAN)),
        max_violation: Shortest(p.max_violation),
        iterations: p.iterations,
    });
    csv_text(header, rows, 128 * (points.len() + 1))
}
