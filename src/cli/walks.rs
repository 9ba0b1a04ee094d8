//! The walking part of `solve`: simulate the nominal and optimal postures for every gain set, compare them, and
//! turn the runs into the report's inputs.

use posture_opt::dynamics::contact::Contact;
use posture_opt::optimize::{optimize, Optimization, SolverStatus};
use posture_opt::problem::posture::posture_from_q;
use posture_opt::problem::Problem;
use posture_opt::report::{PostureFigure, ReportInputs, SampleTable, SweepCurve, Table, WalkSeries};
use posture_opt::simulate::walk::{self, WalkResult};
use serde_json::json;

/// One walk: which posture, which gain, and the run (or why it could not run).
pub struct Walk {
    pub posture: &'static str,
    pub gain: [f64; 3],
    pub result: std::result::Result<WalkResult, String>,
}

/// Walks the nominal posture (the file's `posture`, as `simulate --posture nominal` does) and the optimal one
/// with every gain set of `simulation.gains`. A posture the gait planner rejects, or a run that blows up, is
/// recorded with its reason (the report says so) instead of failing.
pub fn simulate_both(pb: &Problem, o: &Optimization) -> anyhow::Result<Vec<Walk>> {
    let contacts = &pb.spec.posture.contacts;
    let mut walks = Vec::new();
    for label in ["nominal", "optimal"] {
        let posture = if label == "nominal" {
            pb.spec.posture.clone()
        } else {
            posture_from_q(&pb.model, &o.optimal.q, contacts)
        };
        let plan = walk::prepare(pb, &posture);
        for &gain in &pb.spec.simulation.gains {
            let result = match &plan {
                Ok(plan) => walk::run(pb, plan, gain, &mut |_, _| {}).map_err(|e| e.to_string()),
                Err(e) => Err(format!("the gait planner rejects the {label} posture: {e}")),
            };
            walks.push(Walk {
                posture: label,
                gain,
                result,
            });
        }
    }
    Ok(walks)
}

/// Short file-name tag of a gain set: `20-290-1050`.
pub fn gain_tag(g: [f64; 3]) -> String {
    format!("{}-{}-{}", g[0], g[1], g[2])
}

/// The time series as CSV (the simulator's columns).
pub fn csv(r: &WalkResult) -> String {
    let mut s = r.columns.join(",");
    s.push('\n');
    for row in r.rows.chunks(r.columns.len()) {
        let cells: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// The final comparison table as text (what `solve` prints).
pub fn comparison_table(walks: &[Walk]) -> String {
    comparison_cells(walks).text()
}

/// The final comparison table: per gain set, nominal vs optimal, the better value marked with `*`. DRMSI
/// columns are means over the walk's samples (all, and those in surface contact).
pub fn comparison_cells(walks: &[Walk]) -> Table {
    let header = [
        "gain Kp = diag[..]",
        "posture",
        "DRMSI mean, all samples",
        "DRMSI mean, surface contact",
        "head RMS [mm]",
        "ZMP min margin [mm]",
        "peak τ [N·m]",
        "work [J]",
        "fell",
    ]
    .map(String::from)
    .to_vec();
    let gains: Vec<[f64; 3]> = {
        let mut g: Vec<[f64; 3]> = Vec::new();
        for w in walks {
            if !g.contains(&w.gain) {
                g.push(w.gain);
            }
        }
        g
    };
    let mut rows = Vec::new();
    for g in gains {
        let pair: Vec<&Walk> = walks.iter().filter(|w| w.gain == g).collect();
        let vals = |w: &Walk| -> Option<[f64; 7]> {
            w.result.as_ref().ok().map(|r| {
                let m = &r.summary;
                let peak = m.peak_torques.values().cloned().fold(0.0, f64::max);
                [
                    m.drmsi.all.mean,
                    m.drmsi.surface_contact.mean,
                    1e3 * m.head_error_rms,
                    1e3 * m.zmp_margin_min,
                    peak,
                    m.mechanical_work_absolute,
                    if m.fell { 1.0 } else { 0.0 },
                ]
            })
        };
        let all: Vec<Option<[f64; 7]>> = pair.iter().map(|w| vals(w)).collect();
        // Higher is better for DRMSI and the ZMP margin, lower for the rest.
        let higher = [true, true, false, true, false, false, false];
        for (k, w) in pair.iter().enumerate() {
            let mut row = vec![walk::gain_label(g), w.posture.to_string()];
            match (&all[k], &w.result) {
                (Some(v), _) => {
                    for c in 0..7 {
                        let best = all
                            .iter()
                            .flatten()
                            .all(|o| if higher[c] { v[c] >= o[c] } else { v[c] <= o[c] });
                        let mark = if best && all.iter().flatten().count() > 1 {
                            "*"
                        } else {
                            ""
                        };
                        if c == 6 {
                            row.push(format!("{}{mark}", if v[c] > 0.5 { "yes" } else { "no" }));
                        } else {
                            row.push(format!("{:.3}{mark}", v[c]));
                        }
                    }
                }
                (None, Err(e)) => row.push(format!("not simulated: {e}")),
                _ => {}
            }
            rows.push(row);
        }
    }
    Table {
        title: "Walks: nominal vs optimal posture per gain set".into(),
        header,
        rows,
        notes: vec!["* = the better of nominal and optimal for that gain set".into()],
        ..Default::default()
    }
}

/// Says plainly whether the optimal gait's DRMSI (mean over the walk) is higher than the nominal one's.
pub fn verdict(walks: &[Walk]) -> String {
    let mut lines = Vec::new();
    let mut gains: Vec<[f64; 3]> = Vec::new();
    for w in walks {
        if !gains.contains(&w.gain) {
            gains.push(w.gain);
        }
    }
    for g in gains {
        let get = |p: &str| walks.iter().find(|w| w.gain == g && w.posture == p);
        let (Some(n), Some(o)) = (get("nominal"), get("optimal")) else {
            continue;
        };
        let line = match (&n.result, &o.result) {
            (Ok(n), Ok(o)) => {
                let (dn, dop) = (n.summary.drmsi.all.mean, o.summary.drmsi.all.mean);
                let fell = match (n.summary.fell, o.summary.fell) {
                    (false, false) => String::new(),
                    (a, b) => format!(" (fell: nominal {a}, optimal {b})"),
                };
                if dop > dn {
                    format!(
                        "{}: the optimal gait's mean DRMSI {dop:.1} is higher than the nominal's {dn:.1}{fell}.",
                        walk::gain_label(g)
                    )
                } else {
                    format!(
                        "{}: the optimal gait's mean DRMSI {dop:.1} is NOT higher than the nominal's {dn:.1}: the walk does not keep the optimised posture (the gait's IK and controller move away from it){fell}.",
                        walk::gain_label(g)
                    )
                }
            }
            (Err(e), _) | (_, Err(e)) => format!(
                "{}: no comparison, a walk could not be simulated: {e}",
                walk::gain_label(g)
            ),
        };
        lines.push(line);
    }
    if lines.is_empty() {
        "no walks were simulated (simulation.gains is empty)".into()
    } else {
        lines.join("\n")
    }
}

pub fn walks_json(walks: &[Walk]) -> serde_json::Value {
    json!(walks
        .iter()
        .map(|w| match &w.result {
            Ok(r) => json!({"posture": w.posture, "gain": w.gain, "csv": format!("walk_{}_{}.csv", w.posture, gain_tag(w.gain)), "summary": r.summary}),
            Err(e) => json!({"posture": w.posture, "gain": w.gain, "error": e}),
        })
        .collect::<Vec<_>>())
}

/// Optimal DRMSI over a window of waist heights around the optimum (fewer starts per point, so `solve` stays
/// quick); infeasible heights are left out. None when nothing is feasible or the model has a fixed base.
pub fn waist_sweep(pb: &Problem, o: &Optimization) -> Option<SweepCurve> {
    if !pb.model.floating_base {
        return None;
    }
    let mut quick = pb.clone();
    quick.spec.optimize.solver.starts = quick.spec.optimize.solver.starts.min(3);
    // Warm start from the free optimum, so that at its own waist height the sweep reproduces it.
    let joints = (0..pb.model.nv)
        .filter(|&i| pb.model.actuated[i])
        .map(|i| (pb.model.joint_name[i].clone(), o.optimal.q[i]))
        .collect();
    quick
        .spec
        .optimize
        .solver
        .seeds
        .push(posture_opt::optimize::spec::Seed {
            joints,
            waist_height: None,
        });
    let h = o.optimal.waist_height;
    let (mut values, mut drmsi) = (Vec::new(), Vec::new());
    for k in 0..9 {
        let v = h - 0.04 + 0.01 * k as f64;
        if let Ok(r) = optimize(&quick, None, Some((1, v))) {
            if !matches!(r.report.status, SolverStatus::Infeasible { .. }) {
                values.push(v);
                drmsi.push(r.optimal.drmsi);
            }
        }
    }
    (!values.is_empty()).then(|| SweepCurve {
        var: "waist height".into(),
        values,
        drmsi,
        optimum: Some((h, o.optimal.drmsi)),
    })
}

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
        let feet: Vec<[u8; 2]> = r.meta.iter().map(|m| [m.states[0] as u8, m.states[1] as u8]).collect();
        let cts: Vec<Vec<Contact>> = r
            .meta
            .iter()
            .map(|m| m.contacts.iter().flatten().copied().collect())
            .collect();
        let table = SampleTable {
            columns: &r.columns,
            rows: &r.rows,
            feet: &feet,
            contacts: &cts,
            // One snapshot per GIF frame.
            snapshot_dt: 1.0 / posture_opt::report::gif::FPS,
        };
        let label = format!("{}, {}", w.posture, walk::gain_label(w.gain));
        if let Ok(mut s) = WalkSeries::from_table(&label, w.posture, w.gain, pb.spec.terrain.rise, &pb.model, &table) {
            s.drmsi_mean = Some(r.summary.drmsi.all.mean);
            series.push(s);
        }
    }
    ReportInputs {
        problem: pb,
        postures,
        history: o.report.history.clone(),
        iterations: o.report.iterations,
        walks: series,
        rises: Vec::new(),
        sweep,
        tables: vec![posture_table, comparison_cells(walks)],
        notes: verdict(walks).lines().map(String::from).collect(),
        embed_images: false,
        problem_json: pb.json.clone(),
        data_files,
    }
}
