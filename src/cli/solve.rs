//! `posture-opt solve` and `posture-opt sweep`.

use super::progress::Progress;
use crate::ProblemArgs;
use anyhow::{Context, Result};
use posture_opt::optimize::{optimize, Method, SolverStatus};
use posture_opt::problem::Problem;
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
}

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The fixed variable: `waist_height` or a joint name.
    #[arg(long)]
    pub var: String,
    #[arg(long)]
    pub from: f64,
    #[arg(long)]
    pub to: f64,
    /// Number of values (≥ 2), evenly spaced from `--from` to `--to`.
    #[arg(long)]
    pub steps: usize,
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
    let out = args.out.clone().unwrap_or_else(|| Path::new("out").join(&pb.spec.name));
    // Everything is computed before anything is written: a failure leaves no partial report.
    let files = solved.write(&pb, &out)?;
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
    let mut text = String::new();
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let m = &pb.model;
    let idx = if args.var == "waist_height" {
        1
    } else {
        m.joint_index(&args.var).filter(|&i| m.actuated[i]).ok_or_else(|| {
            posture_opt::Error::invalid("--var", &args.var, "expected `waist_height` or an actuated joint name")
        })?
    };
    if args.steps < 2 || !args.from.is_finite() || !args.to.is_finite() {
        return Err(
            posture_opt::Error::invalid("--steps", args.steps, "need --steps ≥ 2 and finite --from, --to").into(),
        );
    }
    let progress = Progress::start(&format!("sweeping {}", args.var), args.quiet);
    let mut csv = String::from("value,drmsi,status,head_error,zmp_margin,max_violation,iterations\n");
    let mut best = (f64::NEG_INFINITY, f64::NAN);
    for k in 0..args.steps {
        let v = args.from + (args.to - args.from) * k as f64 / (args.steps - 1) as f64;
        let o = optimize(&pb, args.method, Some((idx, v))).with_context(|| format!("{} = {v}", args.var))?;
        let feasible = !matches!(o.report.status, SolverStatus::Infeasible { .. });
        let d = if feasible { o.optimal.drmsi } else { f64::NAN };
        if feasible && d > best.0 {
            best = (d, v);
        }
        let _ = writeln!(
            csv,
            "{v},{d},{},{},{},{},{}",
            o.report.status.name(),
            o.optimal.head_error,
            o.optimal.zmp_margin.unwrap_or(f64::NAN),
            o.optimal.max_violation,
            o.report.iterations
        );
    }
    progress.finish();
    let out = args.out.clone().unwrap_or_else(|| {
        Path::new("out")
            .join(&pb.spec.name)
            .join(format!("sweep_{}.csv", args.var))
    });
    super::write_atomic(&out, csv.as_bytes())?;
    let _ = write!(text, "{csv}");
    let _ = writeln!(
        text,
        "best {} = {} (DRMSI {:.3}); wrote {}",
        args.var,
        best.1,
        best.0,
        out.display()
    );
    super::emit(&text)
}
