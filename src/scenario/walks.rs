//! The walking part of `solve`: simulate the nominal and optimal postures for every gain set, compare them, and
//! turn the runs into the report's inputs.

use crate::dynamics::contact::Contact;
use crate::optimize::Optimization;
use crate::posture::posture_from_q;
use crate::problem::Problem;
use crate::report::{PostureFigure, ReportInputs, SweepCurve, Table, WalkSeries};
use crate::simulate::metrics::{self, distinguishable, Measured, WalkMetrics};
use crate::simulate::walk::{self, WalkResult};
use serde_json::json;

/// One walk: which posture, which gain, and the run with its metrics and their dt-vs-dt/2 noise (or why it could
/// not run).
pub struct Walk {
    /// `nominal` or `optimal`.
    pub posture: &'static str,
    /// Visual-lifting gain K_p = diag[k_x, k_y, k_z], N/m.
    pub gain: [f64; 3],
    /// The run, or why it could not run.
    pub result: std::result::Result<WalkResult, String>,
    /// The walk's metrics and their dt-vs-dt/2 noise (None when it did not run).
    pub metrics: Option<Measured>,
}

/// Walks the nominal posture (the file's `posture` projected onto the constraints, as `simulate --posture
/// nominal` does) and the optimal one with every gain set of `simulation.gains`, each also at dt/2 for its noise,
/// in parallel. A posture the gait planner rejects, or a run that blows up, is recorded with its reason (the
/// report says so) instead of failing.
pub fn simulate_both(pb: &Problem, o: &Optimization) -> crate::Result<Vec<Walk>> {
    use rayon::prelude::*;
    let contacts = &pb.spec.posture.contacts;
    let mut jobs = Vec::new();
    for label in ["nominal", "optimal"] {
        // Both walks start from a posture on the posture problem's constraints (the same head target).
        let q = if label == "nominal" { &o.nominal.q } else { &o.optimal.q };
        let posture = posture_from_q(&pb.model, q, contacts);
        let plan = walk::prepare(&pb.walk_inputs(), &posture)
            .map_err(|e| format!("the gait planner rejects the {label} posture: {e}"));
        let plan = std::sync::Arc::new(plan);
        for &gain in &pb.spec.simulation.gains {
            jobs.push((label, gain, plan.clone()));
        }
    }
    // One set of DRM workspaces for every walk (each clones it) instead of one per walk.
    let drm = crate::simulate::walk_cache(&pb.model, &pb.spec.index, &pb.file);
    let inputs = crate::simulate::WalkInputs {
        drm: Some(&drm),
        ..pb.walk_inputs()
    };
    Ok(jobs
        .into_par_iter()
        .map(|(label, gain, plan)| {
            let run = match plan.as_ref() {
                Ok(plan) => metrics::measure(&inputs, plan, gain, &mut |_, _| {}).map_err(|e| e.to_string()),
                Err(e) => Err(e.clone()),
            };
            let (result, metrics) = match run {
                Ok((r, m)) => (Ok(r), Some(m)),
                Err(e) => (Err(e), None),
            };
            Walk {
                posture: label,
                gain,
                result,
                metrics,
            }
        })
        .collect())
}

/// Short file-name tag of a gain set: `20-290-1050`.
pub fn gain_tag(g: [f64; 3]) -> String {
    format!("{}-{}-{}", g[0], g[1], g[2])
}

/// Distinct gain sets of the walks, in order.
fn gain_sets(walks: &[Walk]) -> Vec<[f64; 3]> {
    let mut g: Vec<[f64; 3]> = Vec::new();
    for w in walks {
        if !g.contains(&w.gain) {
            g.push(w.gain);
        }
    }
    g
}

/// One compared quantity of the table: its name, unit scale, precision and which way is better.
struct Column {
    head: &'static str,
    unit: &'static str,
    scale: f64,
    prec: usize,
    /// Which value is the better: the larger (`Some(true)`), the smaller (`Some(false)`), or the one nearer 0
    /// (`None`: a deviation from the design either way).
    higher_is_better: Option<bool>,
    get: fn(&WalkMetrics) -> f64,
}

const COLUMNS: [Column; 5] = [
    Column {
        head: "DRMSI mean",
        unit: "all samples",
        scale: 1.0,
        prec: 1,
        higher_is_better: Some(true),
        get: |m| m.drmsi_mean,
    },
    Column {
        head: "DRMSI surf.",
        unit: "surface ct.",
        scale: 1.0,
        prec: 1,
        higher_is_better: Some(true),
        get: |m| m.drmsi_surface_mean,
    },
    Column {
        head: "head below design",
        unit: "[mm] surf.",
        scale: 1e3,
        prec: 3,
        higher_is_better: None,
        get: |m| m.head_sag_surface_mean,
    },
    Column {
        head: "waist h.",
        unit: "[mm] surf.",
        scale: 1e3,
        prec: 2,
        higher_is_better: Some(true),
        get: |m| m.waist_height_surface_mean,
    },
    Column {
        head: "ZMP min",
        unit: "[mm]",
        scale: 1e3,
        prec: 2,
        higher_is_better: Some(true),
        get: |m| m.zmp_margin_min,
    },
];

/// The final comparison table as text (what `solve` prints).
pub fn comparison_table(walks: &[Walk]) -> String {
    comparison_cells(walks).text()
}

/// The final comparison table: per gain set, nominal vs optimal walks, each value with its numerical noise (the
/// same walk at dt/2); `*` marks the better of the two where the difference exceeds the noises, `≈` where it
/// does not (not distinguishable).
pub fn comparison_cells(walks: &[Walk]) -> Table {
    let mut header = vec!["gain Kp = diag[..]".to_string(), "posture".to_string()];
    header.extend(COLUMNS.iter().map(|c| format!("{}, {} ± noise", c.head, c.unit)));
    header.extend(["steps", "fell", "slip [mm]", "torque-limited steps"].map(String::from));
    let mut rows = Vec::new();
    for g in gain_sets(walks) {
        let pair: Vec<&Walk> = walks.iter().filter(|w| w.gain == g).collect();
        for w in &pair {
            let mut row = vec![walk::gain_label(g), w.posture.to_string()];
            let (Ok(r), Some(m)) = (&w.result, &w.metrics) else {
                let why = w.result.as_ref().err().cloned().unwrap_or_default();
                row.push(format!("not simulated: {why}"));
                rows.push(row);
                continue;
            };
            for c in &COLUMNS {
                let (v, n) = ((c.get)(&m.value), (c.get)(&m.noise));
                let other = pair
                    .iter()
                    .filter(|o| o.posture != w.posture)
                    .find_map(|o| o.metrics.as_ref());
                let mark = match other {
                    None => "",
                    Some(o) => {
                        let (ov, on) = ((c.get)(&o.value), (c.get)(&o.noise));
                        if !distinguishable(v, n, ov, on) {
                            "≈"
                        } else if c.higher_is_better.map_or(v.abs() < ov.abs(), |h| (v > ov) == h) {
                            "*"
                        } else {
                            ""
                        }
                    }
                };
                row.push(format!("{:.p$} ± {:.1e}{mark}", c.scale * v, c.scale * n, p = c.prec));
            }
            let s = &r.summary;
            row.push(format!("{}/{}", s.steps_completed, s.steps_planned));
            row.push(if s.fell { "yes" } else { "no" }.into());
            row.push(format!("{:.2}", 1e3 * s.slip_distance));
            row.push(s.torque_limited_steps.to_string());
            rows.push(row);
        }
    }
    Table {
        title: "Walks: nominal vs optimal posture per gain set (value ± dt-vs-dt/2 noise)".into(),
        header,
        rows,
        notes: [
            "* = the better of nominal and optimal for that gain set; ≈ = not distinguishable (the difference is \
             within the two walks' dt-vs-dt/2 noise). Both walks hold the same head target."
                .to_string(),
        ]
        .into_iter()
        .chain(lifting_statement(walks).map(|(s, _)| s))
        .collect(),
        ..Default::default()
    }
}

/// [`crate::simulate::summary::statement`] over the walks that ran: the mode, the servo, the design and the
/// lifting share in one sentence, and whether the gain sets can differ.
pub fn lifting_statement(walks: &[Walk]) -> Option<(String, bool)> {
    let sums: Vec<&walk::WalkSummary> = walks
        .iter()
        .filter_map(|w| w.result.as_ref().ok())
        .map(|r| &r.summary)
        .collect();
    crate::simulate::summary::statement(&sums)
}

/// Says plainly whether the optimal gait's DRMSI (mean over the walk) is higher than the nominal one's, beyond
/// the numerical noise.
pub fn verdict(walks: &[Walk]) -> String {
    let mut lines = Vec::new();
    for g in gain_sets(walks) {
        let get = |p: &str| walks.iter().find(|w| w.gain == g && w.posture == p);
        let (Some(n), Some(o)) = (get("nominal"), get("optimal")) else {
            continue;
        };
        let label = walk::gain_label(g);
        let line = match (&n.result, &o.result, &n.metrics, &o.metrics) {
            (Ok(nr), Ok(or), Some(nm), Some(om)) => {
                let (dn, dop) = (nm.value.drmsi_mean, om.value.drmsi_mean);
                let noise = nm.noise.drmsi_mean + om.noise.drmsi_mean;
                let fell = match (nr.summary.fell, or.summary.fell) {
                    (false, false) => String::new(),
                    (a, b) => format!(" (fell: nominal {a}, optimal {b})"),
                };
                if !distinguishable(dop, om.noise.drmsi_mean, dn, nm.noise.drmsi_mean) {
                    format!(
                        "{label}: the optimal and nominal gaits' mean DRMSI ({dop:.1} vs {dn:.1}) are not distinguishable: \
                         the difference is within the numerical noise {noise:.1e}{fell}."
                    )
                } else if dop > dn {
                    format!(
                        "{label}: the optimal gait's mean DRMSI {dop:.1} is higher than the nominal's {dn:.1} \
                         (difference {:.1}, numerical noise {noise:.1e}){fell}.",
                        dop - dn
                    )
                } else {
                    format!(
                        "{label}: the optimal gait's mean DRMSI {dop:.1} is NOT higher than the nominal's {dn:.1} \
                         (numerical noise {noise:.1e}): the walk does not keep the optimised posture{fell}."
                    )
                }
            }
            (Err(e), ..) | (_, Err(e), ..) => format!("{label}: no comparison, a walk could not be simulated: {e}"),
            _ => format!("{label}: no comparison"),
        };
        lines.push(line);
    }
    if lines.is_empty() {
        "no walks were simulated (simulation.gains is empty)".into()
    } else {
        lines.join("\n")
    }
}

/// The `walks` array of summary.json: per walk its posture, gain, file names, metrics, noise and summary (or error).
pub fn walks_json(walks: &[Walk]) -> serde_json::Value {
    json!(walks
        .iter()
        .map(|w| match &w.result {
            Ok(r) => json!({"posture": w.posture, "gain": w.gain, "files": {
                    "timeseries": crate::simulate::output::file_names(w.posture, r).0,
                    "events": crate::simulate::output::file_names(w.posture, r).1},
                "metrics": w.metrics.map(|m| m.value), "noise_dt_vs_half_dt": w.metrics.map(|m| m.noise), "summary": r.summary}),
            Err(e) => json!({"posture": w.posture, "gain": w.gain, "error": e}),
        })
        .collect::<Vec<_>>())
}

/// Optimal DRMSI over a window of waist heights around the optimum (±0.04 m in 0.01 m steps and the optimum's
/// own height, [`super::sweep`]); infeasible heights are left out. None when nothing is feasible or the model has
/// a fixed base.
pub fn waist_sweep(pb: &Problem, o: &Optimization) -> Option<SweepCurve> {
    let index = super::sweep::variable_index(pb, "waist_height")?;
    let h = o.optimal.waist_height;
    let values = super::sweep::values_with(
        h - super::sweep::HALF_RANGE_WAIST,
        h + super::sweep::HALF_RANGE_WAIST,
        9,
        h,
    );
    let points = super::sweep::sweep(pb, o, index, &values, None, &mut || {}).ok()?;
    let feasible: Vec<_> = points.iter().filter(|p| p.drmsi.is_finite()).collect();
    (!feasible.is_empty()).then(|| SweepCurve {
        var: "waist height".into(),
        values: feasible.iter().map(|p| p.value).collect(),
        drmsi: feasible.iter().map(|p| p.drmsi).collect(),
        optimum: Some((h, o.optimal.drmsi)),
    })
}

/// The start the optimum came from, as the convergence figure names it: the feasible start of highest DRMSI,
/// the first on ties (as the optimiser picks it).
fn best_start_label(o: &Optimization) -> String {
    let mut best: Option<(&str, f64)> = None;
    for (label, d, st) in &o.starts {
        let feasible = !matches!(st, crate::optimize::SolverStatus::Infeasible { .. });
        if feasible && best.is_none_or(|(_, b)| *d > b) {
            best = Some((label, *d));
        }
    }
    match best {
        Some((l, _)) if o.starts.len() > 1 => format!("start \"{l}\", the best of {}", o.starts.len()),
        Some((l, _)) => format!("start \"{l}\""),
        None => String::new(),
    }
}

/// The report's inputs for a solve: both postures, the optimiser's history, every walk that ran as a series, the
/// sweep, the posture and walk tables and the verdict.
pub fn report_inputs<'a>(
    pb: &'a Problem,
    o: &Optimization,
    walks: &[Walk],
    sweep: Option<SweepCurve>,
    posture_table: Table,
    data_files: Vec<String>,
) -> ReportInputs<'a> {
    let contacts: Vec<Contact> = pb.spec.posture.contacts.clone();
    let postures = vec![
        PostureFigure {
            label: "nominal".into(),
            q: o.nominal.q.clone(),
            contacts: contacts.clone(),
            drmsi: o.nominal.drmsi,
        },
        PostureFigure {
            label: "optimal".into(),
            q: o.optimal.q.clone(),
            contacts,
            drmsi: o.optimal.drmsi,
        },
    ];
    let mut series = Vec::new();
    for w in walks {
        let Ok(r) = &w.result else { continue };
        let label = format!("{} posture, {}", w.posture, crate::report::truth::gain_name(w.gain));
        // One snapshot per GIF frame.
        let snapshot_dt = 1.0 / crate::report::gif::FPS;
        let mut s = WalkSeries::from_record(&label, w.posture, w.gain, pb.spec.terrain.rise, &r.record, snapshot_dt);
        s.drmsi_mean = Some(r.summary.drmsi.all.mean);
        s.drmsi_noise = w.metrics.map(|m| m.noise.drmsi_mean);
        s.window_surface_mean = w.metrics.map(|m| m.value.drmsi_window_surface_mean);
        s.health = serde_json::to_value(&r.summary)
            .ok()
            .as_ref()
            .and_then(crate::report::truth::Health::from_summary);
        series.push(s);
    }
    ReportInputs {
        postures,
        history: o.report.history.clone(),
        iterations: o.report.iterations,
        history_start: best_start_label(o),
        walks: series,
        rises: Vec::new(),
        sweep,
        tables: vec![posture_table, comparison_cells(walks)],
        notes: lifting_statement(walks)
            .map(|(s, _)| s)
            .into_iter()
            .chain(verdict(walks).lines().map(String::from))
            .collect(),
        data_files,
        ..pb.report_inputs()
    }
}
