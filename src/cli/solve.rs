//! `posture-opt solve` and `posture-opt sweep`.

use super::progress::Progress;
use crate::ProblemArgs;
use anyhow::Result;
use posture_opt::optimize::{optimize, Method, SolverStatus};
use posture_opt::problem::Problem;
use posture_opt::simulate::output::{csv_text, Shortest};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
pub struct SolveArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Output folder (default `out/<problem name>/`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override the file's solver: `sqp` or `nelder_mead`.
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
    /// No progress indicator.
    #[arg(long)]
    pub quiet: bool,
    /// Embed the figures in report.html as data URIs (by default it links the files beside it).
    #[arg(long)]
    pub embed_images: bool,
}

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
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
    #[arg(long, value_parser = parse_method)]
    pub method: Option<Method>,
    #[arg(long)]
    pub quiet: bool,
}

fn parse_method(s: &str) -> std::result::Result<Method, String> {
    match s {
        "sqp" => Ok(Method::Sqp),
        "nelder_mead" | "nelder-mead" => Ok(Method::NelderMead),
        _ => Err(format!("unknown method {s:?}; expected `sqp` or `nelder_mead`")),
    }
}

pub fn solve(args: &SolveArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let out = args.out.clone().unwrap_or_else(|| Path::new("out").join(&pb.spec.name));
    // The folder is locked for the whole run; the set is written beside it and swapped in whole.
    let lock = posture_opt::scenario::staging::OutputLock::acquire(&out)?;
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
    let files = lock.write_set(|stage| solved.write_with(&pb, stage, args.embed_images))?;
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

pub fn sweep(args: &SweepArgs) -> Result<()> {
    use posture_opt::scenario::sweep;
    let mut text = String::new();
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let idx = sweep::variable_index(&pb, &args.var).ok_or_else(|| {
        posture_opt::Error::invalid(
            "--var",
            &args.var,
            "expected `waist_height` (floating base) or an actuated joint name",
        )
    })?;
    let finite = |v: Option<f64>| v.is_none_or(f64::is_finite);
    if args.steps.is_some_and(|s| s < 2) || !finite(args.from) || !finite(args.to) {
        return Err(posture_opt::Error::invalid(
            "--steps",
            format!("{:?}", args.steps),
            "need --steps ≥ 2 and finite --from, --to",
        )
        .into());
    }
    // The free optimum first: every point is warm-started from it, as solve's sweep figure is.
    let progress = Progress::start(&format!("optimising {}", pb.spec.name), args.quiet);
    let free = optimize(&pb.optimize_inputs(), args.method, None)?;
    progress.finish();
    if let SolverStatus::Infeasible { constraint, violation } = &free.report.status {
        return Err(posture_opt::Error::Infeasible {
            file: pb.file.clone(),
            constraint: constraint.clone(),
            violation: *violation,
        }
        .into());
    }
    let at = free.optimal.q[idx];
    let half = if idx == 1 { 0.04 } else { 0.2 };
    let values = sweep::values_with(
        args.from.unwrap_or(at - half),
        args.to.unwrap_or(at + half),
        args.steps.unwrap_or(9),
        at,
    );
    let progress = Progress::start(&format!("sweeping {}", args.var), args.quiet);
    let points = sweep::sweep(&pb, &free, idx, &values, args.method, &mut || {})?;
    progress.finish();
    let csv = sweep_csv(&points);
    let Some(best) = points
        .iter()
        .filter(|p| p.drmsi.is_finite())
        .max_by(|a, b| a.drmsi.total_cmp(&b.drmsi))
    else {
        return Err(posture_opt::Error::Infeasible {
            file: pb.file.clone(),
            constraint: format!(
                "at every {} value from {} to {} (smallest violation shown)",
                args.var,
                values[0],
                values[values.len() - 1]
            ),
            violation: points.iter().map(|p| p.max_violation).fold(f64::INFINITY, f64::min),
        }
        .into());
    };
    let out = args.out.clone().unwrap_or_else(|| {
        Path::new("out")
            .join(&pb.spec.name)
            .join(format!("sweep_{}.csv", args.var))
    });
    super::write_atomic(&out, csv.as_bytes())?;
    let _ = write!(text, "{csv}");
    let _ = writeln!(
        text,
        "best {} = {} (DRMSI {:.6}; the free optimum: {} = {at}, DRMSI {:.6}); wrote {}",
        args.var,
        best.value,
        best.drmsi,
        args.var,
        free.optimal.drmsi,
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
