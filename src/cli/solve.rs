//! `posture-opt solve` and `posture-opt sweep`.

use super::progress::Progress;
use crate::ProblemArgs;
use anyhow::{Context, Result};
use posture_opt::optimize::{optimize, Method, Optimization, SolverStatus};
use posture_opt::problem::Problem;
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Exit code of an infeasible problem.
pub const EXIT_INFEASIBLE: u8 = 3;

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

/// An infeasible problem: printed, nothing written, exit code 3.
#[derive(Debug)]
pub struct Infeasible(pub String);

impl std::fmt::Display for Infeasible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl std::error::Error for Infeasible {}

pub fn solve(args: &SolveArgs) -> Result<()> {
    let t0 = std::time::Instant::now();
    let mut text = String::new();
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let progress = Progress::start(&format!("optimising {}", pb.spec.name), args.quiet);
    let o = optimize(&pb, args.method, None)?;
    progress.finish();
    if let SolverStatus::Infeasible { constraint, violation } = &o.report.status {
        return Err(Infeasible(format!(
            "{}: the posture problem is infeasible: {constraint} (violated by {violation:.3e}); nothing written",
            pb.file
        ))
        .into());
    }
    let _ = write!(text, "{}", table(&pb, &o));
    let out = args.out.clone().unwrap_or_else(|| Path::new("out").join(&pb.spec.name));
    // Everything is computed before anything is written: a failure leaves no partial report.
    let progress = Progress::start("walking nominal and optimal gaits", args.quiet);
    let walks = super::walks::simulate_both(&pb, &o)?;
    progress.finish();
    let progress = Progress::start("sweeping the waist height", args.quiet);
    let sweep = super::walks::waist_sweep(&pb, &o);
    progress.finish();
    let comparison = super::walks::comparison_table(&walks);
    let verdict = super::walks::verdict(&walks);
    let _ = write!(text, "\n{comparison}\n{verdict}\n");
    let mut summary = summary_json(&pb, &o);
    summary["walks"] = super::walks::walks_json(&walks);
    summary["verdict"] = serde_json::Value::String(verdict.clone());
    let mut data_files = vec!["summary.json".to_string()];
    let mut csvs = Vec::new();
    for w in walks.iter().filter_map(|w| w.result.as_ref().ok().map(|r| (w, r))) {
        let name = format!("walk_{}_{}.csv", w.0.posture, super::walks::gain_tag(w.0.gain));
        csvs.push((name.clone(), super::walks::csv(w.1)));
        data_files.push(name);
    }
    for (name, body) in &csvs {
        super::write_atomic(&out.join(name), body.as_bytes())?;
    }
    super::write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    let mut inputs = super::walks::report_inputs(&pb, &o, &walks, sweep, posture_table(&pb, &o), data_files);
    inputs.embed_images = args.embed_images;
    let files = posture_opt::report::write_report(&out, &inputs)?;
    let _ = writeln!(
        text,
        "wrote {} ({} report files) in {:.2} s",
        out.display(),
        files.len() + csvs.len() + 1,
        t0.elapsed().as_secs_f64()
    );
    super::emit(&text)
}

/// The comparison table printed by `solve`.
pub fn table(pb: &Problem, o: &Optimization) -> String {
    posture_table(pb, o).text()
}

/// Nominal vs optimal static posture, as cells (printed by `solve`, an HTML table in the report).
pub fn posture_table(pb: &Problem, o: &Optimization) -> posture_opt::report::Table {
    let (n, x) = (&o.nominal, &o.optimal);
    let intro = vec![
        format!(
            "problem {} ({}), solver {}, status {}",
            pb.spec.name,
            pb.file,
            o.report.solver,
            o.report.status.name()
        ),
        format!(
            "iterations {}, DRMSI evaluations {}, wall time {:.3} s, KKT residual {:.2e}, max violation {:.2e} ({})",
            o.report.iterations,
            o.evaluations,
            o.wall_time_s,
            o.report.kkt_residual,
            x.max_violation,
            x.worst_constraint
        ),
    ];
    let mut rows = Vec::new();
    let mut row = |name: &str, a: f64, b: f64, prec: usize| {
        rows.push(vec![
            name.to_string(),
            format!("{a:.prec$}"),
            format!("{b:.prec$}"),
            format!("{:+.prec$}", b - a),
        ]);
    };
    row("DRMSI (static posture)", n.drmsi, x.drmsi, 3);
    if pb.model.floating_base {
        row("waist height [m]", n.waist_height, x.waist_height, 4);
    }
    row("head height [m]", n.head[1], x.head[1], 4);
    row("head error [m]", n.head_error, x.head_error, 9);
    if let (Some(a), Some(b)) = (n.zmp_margin, x.zmp_margin) {
        row("ZMP margin [m]", a, b, 4);
    }
    row("CoM x [m]", n.com[0], x.com[0], 4);
    let m = &pb.model;
    for i in 0..m.nv {
        let unit = if m.actuated[i] || i == 2 { "rad" } else { "m" };
        row(&format!("{} [{unit}]", m.joint_name[i]), n.q[i], x.q[i], 4);
    }
    let notes = o
        .starts
        .iter()
        .map(|(label, d, st)| format!("start {label:<10} → DRMSI {d:.3} ({})", st.name()))
        .collect();
    posture_opt::report::Table {
        title: "Nominal vs optimal static posture".into(),
        intro,
        header: ["", "nominal", "optimal", "change"].map(String::from).to_vec(),
        rows,
        notes,
    }
}

/// `summary.json`: enough to recheck every claim from the exported URDF.
pub fn summary_json(pb: &Problem, o: &Optimization) -> serde_json::Value {
    let m = &pb.model;
    let p = &o.problem;
    let point = |r: &posture_opt::optimize::PointReport| {
        json!({
            "q": r.q, "drmsi": r.drmsi, "waist_height": r.waist_height,
            "head_tip": r.head, "head_tip_frame": p.task_frame, "head_error": r.head_error,
            "com": r.com, "zmp_x": r.zmp, "zmp_margin": r.zmp_margin,
            "max_violation": r.max_violation, "worst_constraint": r.worst_constraint,
        })
    };
    let x = p.x_of(&o.optimal.q);
    let mut c = vec![0.0; posture_opt::optimize::problem::ConstrainedProblem::n_eq(p)];
    posture_opt::optimize::problem::ConstrainedProblem::eq(p, &x, &mut c);
    let mut g = vec![0.0; posture_opt::optimize::problem::ConstrainedProblem::n_ineq(p)];
    posture_opt::optimize::problem::ConstrainedProblem::ineq(p, &x, &mut g);
    let eqs: Vec<_> = p
        .eq_names()
        .into_iter()
        .zip(&c)
        .map(|(n, v)| json!({"name": n, "residual": v}))
        .collect();
    let ineqs: Vec<_> = (0..g.len())
        .map(|i| json!({"name": posture_opt::optimize::problem::ConstrainedProblem::ineq_name(p, i), "value": g[i]}))
        .collect();
    json!({
        "problem": pb.spec.name, "file": pb.file, "overrides": pb.overrides,
        "model": m.name, "q_order": m.joint_name, "urdf": "posture-opt export urdf (joint order = q order)",
        "contacts": pb.spec.posture.contacts,
        "support_polygon": p.polygon, "zmp_interval_with_margin": p.zmp_interval,
        "head_target_height": p.head_target(),
        "free_variables": p.free.iter().map(|&i| &m.joint_name[i]).collect::<Vec<_>>(),
        "nominal": point(&o.nominal), "optimal": point(&o.optimal),
        "constraints": {"equalities": eqs, "inequalities": ineqs},
        "solver": {
            "method": o.report.solver, "status": o.report.status, "iterations": o.report.iterations,
            "evaluations": o.evaluations, "wall_time_s": o.wall_time_s, "kkt_residual": finite(o.report.kkt_residual),
            "history": o.report.history,
            "starts": o.starts.iter().map(|(l, d, st)| json!({"start": l, "drmsi": finite(*d), "status": st.name()})).collect::<Vec<_>>(),
        },
    })
}

fn finite(v: f64) -> serde_json::Value {
    if v.is_finite() {
        json!(v)
    } else {
        serde_json::Value::Null
    }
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
