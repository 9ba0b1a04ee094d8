//! `posture-opt simulate PROBLEM.json [--posture nominal|optimal|FILE] [--gain KX,KY,KZ] [--set PATH=VALUE]...
//! [--out DIR] [--quiet]`: walking simulation with visual lifting; writes a CSV time series and an events file per
//! gain set and one `summary.json` (see `posture_opt::simulate::output`). Every run is computed before anything
//! is written, and the set is swapped in whole (`scenario::staging`), so a failed run leaves no partial output.

use crate::ProblemArgs;
use anyhow::{Context, Result};
use posture_opt::problem::Problem;
use posture_opt::scenario::analyze::PostureChoice;
use posture_opt::simulate::{output, walk};
use std::fmt::Write;
use std::path::PathBuf;

/// Arguments of `posture-opt simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// The problem file and its overrides.
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// `nominal` (the file's posture projected onto the constraints: feet on the terrain, head at its target),
    /// `file` (the file's posture as written), `optimal` (the optimiser's, as `solve`) or a posture JSON file.
    #[arg(long, default_value = "nominal")]
    pub posture: String,
    /// One visual-lifting gain set K_p = diag[k_x, k_y, k_z] in N/m (k_y has no effect in the sagittal plane)
    /// instead of the problem's `simulation.gains` (default: the paper's three).
    #[arg(long, value_name = "KX,KY,KZ")]
    pub gain: Option<String>,
    /// The engine: `posture-opt` (our simulator) or `mujoco` (MuJoCo 3.17 on the exported robot with the same
    /// controller; needs a build with `--features mujoco`, else exit 5).
    #[arg(long, default_value = "posture-opt")]
    pub engine: String,
    /// Output folder (default `out/<problem name>/simulate/`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Parses `KX,KY,KZ`.
fn parse_gain(s: &str) -> posture_opt::Result<[f64; 3]> {
    let bad = || {
        posture_opt::Error::invalid(
            "(command line)",
            "--gain",
            format!("expected three comma-separated gains ≥ 0 in N/m, e.g. 20,290,1050 (got {s:?})"),
        )
    };
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| bad())?;
    match v[..] {
        [a, b, c] if v.iter().all(|g| g.is_finite() && *g >= 0.0) => Ok([a, b, c]),
        _ => Err(bad()),
    }
}

/// Walks the chosen posture with each gain set and writes the CSVs, events and summary.json.
pub fn run(args: &SimulateArgs) -> Result<()> {
    let engine = posture_opt::simulate::engine::Engine::parse(&args.engine)?;
    // Before anything is loaded or locked: a build without the feature says so at once (exit 5).
    engine.check_available()?;
    let pb = Problem::load_with(&args.problem.problem, &args.problem.set)?;
    let gains = match &args.gain {
        Some(g) => vec![parse_gain(g)?],
        None => pb.spec.simulation.gains.clone(),
    };
    let choice = PostureChoice::parse(&args.posture)?;
    let (posture, _) = match choice {
        PostureChoice::Optimal => choice.resolve(&pb).context("--posture optimal")?,
        _ => choice.resolve(&pb)?,
    };
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&pb.spec.name).join("simulate"));
    // The folder is locked for the whole run; the set is written beside it and swapped in whole.
    let set = posture_opt::scenario::staging::OutputSet::acquire(&dir)?;
    let plan = walk::prepare(&pb.walk_inputs(), &posture)?;
    let duration = if pb.spec.simulation.duration > 0.0 {
        pb.spec.simulation.duration
    } else {
        plan.duration
    };
    let total = (duration * 1000.0 * gains.len() as f64).round() as u64;
    let bar = if args.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let b = indicatif::ProgressBar::with_draw_target(Some(total), indicatif::ProgressDrawTarget::stderr());
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ms simulated, {elapsed} ({eta} left)")
        {
            b.set_style(style.progress_chars("=> "));
        }
        b
    };
    let mut runs = Vec::with_capacity(gains.len());
    for (k, &g) in gains.iter().enumerate() {
        bar.set_message(format!("simulate {} {}", pb.spec.name, walk::gain_label(g)));
        let base = (k as f64 * duration * 1000.0) as u64;
        let r = engine.run(&pb.walk_inputs(), &plan, g, &mut |t, _| {
            bar.set_position(base + (t * 1000.0) as u64)
        })?;
        runs.push(r);
    }
    bar.finish_and_clear();
    let summary =
        serde_json::to_string_pretty(&output::summary_json(&pb.summary_inputs(), &args.posture, &plan, &runs))?;
    set.write(|stage| posture_opt::scenario::simulation::write_into(stage, &args.posture, &runs, &summary))?;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "simulate {} ({}), posture {}, engine {}{}",
        pb.spec.name,
        pb.file,
        args.posture,
        engine.name(),
        if pb.overrides.is_empty() {
            String::new()
        } else {
            format!(", --set {}", pb.overrides.join(" --set "))
        }
    );
    if !pb.derived.is_empty() {
        let _ = writeln!(text, "defaults scaled to the model's size: {}", pb.derived.join(", "));
    }
    text += &runs_table(&runs);
    let _ = writeln!(text, "wrote {}", dir.display());
    crate::cli::emit(&text)
}

/// The walks' table: per gain set steps, fall, DRMSI, the head against its design, the lifting share, ZMP
/// margin, slip and torque-limited steps, after the mode's one-sentence statement.
fn runs_table(runs: &[posture_opt::simulate::walk::WalkResult]) -> String {
    let sums: Vec<&posture_opt::simulate::walk::WalkSummary> = runs.iter().map(|r| &r.summary).collect();
    let mut text = posture_opt::simulate::summary::statement(&sums).map_or(String::new(), |(s, _)| s + "\n");
    text +=
        "k_PD,z = the joint PD's vertical stiffness at the head (mean over the walk); below design = mean designed \
             − actual head z at surface contact; lift = the lifting force there, % of the weight\n";
    let _ = writeln!(
        text,
        "{:<18} {:>10} {:>6} {:>8} {:>11} {:>11} {:>11} {:>9} {:>7} {:>11} {:>8} {:>6} {:>7}",
        "K_p (N/m)",
        "k_PD,z N/m",
        "steps",
        "fell",
        "DRMSI mean",
        "DRMSI surf",
        "head rms m",
        "below mm",
        "lift %",
        "ZMP marg m",
        "slip mm",
        "τ-lim",
        "× real"
    );
    for s in sums {
        let _ = writeln!(
            text,
            "{:<18} {:>10.0} {:>2}/{:<3} {:>8} {:>11.2} {:>11.2} {:>11.5} {:>9.2} {:>7.1} {:>11.4} {:>8.2} {:>6} {:>7.0}",
            s.label.trim_start_matches("kp_"),
            s.head_vertical_stiffness_pd,
            s.steps_completed,
            s.steps_planned,
            match s.fall_time {
                Some(t) => format!("{t:.2} s"),
                None => "no".into(),
            },
            s.drmsi.all.mean,
            s.drmsi.surface_contact.mean,
            s.head_error_rms,
            1e3 * s.surface_contact.head_below_design,
            100.0 * s.surface_contact.lifting_force / s.lifting.weight,
            s.zmp_margin_min,
            1e3 * s.slip_distance,
            s.torque_limited_steps,
            s.real_time_factor
        );
    }
    text
}
