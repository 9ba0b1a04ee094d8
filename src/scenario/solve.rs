//! The `solve` pipeline: optimise, walk the nominal and the optimal posture for every gain set, sweep the waist
//! height, and write summary.json, the walk CSVs, the posture files and the report. The command line and the
//! Python package both call [`solve`] and [`Solved::write`].

use super::walks::{self, Walk};
use crate::error::{Error, Result};
use crate::optimize::{Choice, Method, Optimization};
use crate::problem::Problem;
use crate::report::{truth, SweepCurve, Table};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Everything a `solve` computes, before anything is written.
pub struct Solved {
    /// The optimisation (nominal and optimal points, solver report, every start).
    pub optimization: Optimization,
    /// The walks, nominal and optimal, per gain set.
    pub walks: Vec<Walk>,
    /// The waist-height sweep around the optimum (None for a fixed base or when nothing is feasible).
    pub sweep: Option<SweepCurve>,
    /// The printed text: posture table, walk comparison and verdict.
    pub text: String,
    /// summary.json.
    pub summary: serde_json::Value,
}

/// Runs the whole pipeline. `stage` is called with a short description before each stage (for progress
/// indicators). An infeasible posture problem is [`Error::Infeasible`].
pub fn solve(pb: &Problem, method: Option<Method>, stage: &mut dyn FnMut(&str)) -> Result<Solved> {
    stage(&format!("optimising {}", pb.spec.name));
    let (o, choice) = pb.optimize_walkable(method)?;
    o.check_feasible(&pb.file)?;
    let mut text = table(pb, &o);
    for line in &pb.derived {
        let _ = writeln!(text, "derived from the model: {line}");
    }
    let _ = write!(text, "{}", choice_text(&choice));
    stage("walking nominal and optimal gaits");
    let walks = walks::simulate_both(pb, &o)?;
    stage("sweeping the waist height");
    let sweep = walks::waist_sweep(pb, &o);
    let comparison = walks::comparison_table(&walks);
    let verdict = walks::verdict(&walks);
    let _ = write!(text, "\n{comparison}\n{verdict}\n");
    let mut summary = summary_json(pb, &o);
    summary["optimum_choice"] = choice_json(&choice);
    summary["walks"] = walks::walks_json(&walks);
    if let (Some((statement, acts)), Some(first)) = (
        walks::lifting_statement(&walks),
        walks.iter().find_map(|w| w.result.as_ref().ok()),
    ) {
        let s = &first.summary;
        summary["lifting"] = serde_json::json!({
            "control_mode": s.control_mode, "design": s.lifting, "gains_can_differ": acts, "statement": statement,
        });
    }
    summary["verdict"] = serde_json::Value::String(verdict);
    Ok(Solved {
        optimization: o,
        walks,
        sweep,
        text,
        summary,
    })
}

/// The lines saying which better starts the gait planner refused (empty when the best start walks).
fn choice_text(c: &Choice) -> String {
    let mut s = String::new();
    for (label, d, why) in &c.rejected {
        let _ = writeln!(s, "refused as the optimum: start {label} (DRMSI {d:.3}): {why}");
    }
    match (&c.accepted, c.rejected.is_empty()) {
        (Some(a), false) => match c.waist_bound {
            Some(w) => {
                let _ = writeln!(
                    s,
                    "optimum: start {a} of the posture problem re-solved with the waist height bounded at {w:.4} m \
                     (bisected towards the nominal's waist), the best the gait planner accepts"
                );
            }
            None => {
                let _ = writeln!(s, "optimum: start {a}, the best start the gait planner accepts");
            }
        },
        (None, false) => {
            let _ = writeln!(
                s,
                "no start is accepted by the gait planner; the optimum is the best start"
            );
        }
        _ => {}
    }
    s
}

/// summary.json's `optimum_choice`: the accepted start and the refused better ones.
fn choice_json(c: &Choice) -> serde_json::Value {
    let refused: Vec<_> = c
        .rejected
        .iter()
        .map(|(label, d, why)| json!({"start": label, "drmsi": d, "reason": why}))
        .collect();
    json!({"accepted": c.accepted, "refused": refused, "waist_bound_m": c.waist_bound})
}

impl Solved {
    /// Writes summary.json, one CSV per walk, the posture files and the report as the output set `out` (through
    /// [`super::staging`]: locked, staged, swapped in whole). Returns the files written.
    pub fn write(&self, pb: &Problem, out: &Path) -> Result<Vec<PathBuf>> {
        super::staging::write_set(out, |stage| self.write_with(pb, stage, false))
    }

    /// Writes the set's files into the folder `out` as it is (a staging folder of [`super::staging::OutputSet`]),
    /// with the report's figures embedded in report.html as data URIs when `embed_images`.
    pub fn write_with(&self, pb: &Problem, out: &Path, embed_images: bool) -> Result<Vec<PathBuf>> {
        let mut data_files = vec!["summary.json".to_string()];
        let mut written = Vec::new();
        let ran: Vec<_> = self
            .walks
            .iter()
            .filter_map(|w| w.result.as_ref().ok().map(|r| (w, r)))
            .collect();
        for (w, r) in &ran {
            // The same files and columns as `simulate` writes for this walk.
            written.extend(super::simulation::write_walk(out, w.posture, r)?);
        }
        written.extend(super::simulation::write_columns(
            out,
            &ran.iter().map(|(_, r)| *r).collect::<Vec<_>>(),
        )?);
        data_files.extend(
            written
                .iter()
                .filter_map(|p| p.file_name())
                .map(|n| n.to_string_lossy().to_string()),
        );
        // The two postures in the posture-file format (`analyze`/`simulate --posture FILE` read them back).
        let contacts = &pb.spec.posture.contacts;
        for (name, q) in [
            ("nominal_posture.json", &self.optimization.nominal.q),
            ("optimal_posture.json", &self.optimization.optimal.q),
        ] {
            let posture = crate::posture::posture_from_q(&pb.model, q, contacts);
            let body = serde_json::to_string_pretty(&posture).map_err(|e| Error::Numerical(e.to_string()))?;
            let path = out.join(name);
            super::files::write_new(&path, body.as_bytes())?;
            written.push(path);
            data_files.push(name.to_string());
        }
        let path = out.join("summary.json");
        let body = serde_json::to_string_pretty(&self.summary).map_err(|e| Error::Numerical(e.to_string()))?;
        super::files::write_new(&path, body.as_bytes())?;
        written.push(path);
        let mut inputs = walks::report_inputs(
            pb,
            &self.optimization,
            &self.walks,
            self.sweep.clone(),
            posture_table(pb, &self.optimization),
            data_files,
        );
        inputs.embed_images = embed_images;
        written.extend(crate::report::write_report(out, &inputs)?);
        Ok(written)
    }
}

/// The comparison table printed by `solve`.
pub fn table(pb: &Problem, o: &Optimization) -> String {
    posture_table(pb, o).text()
}

/// Nominal vs optimal static posture, as cells (printed by `solve`, an HTML table in the report).
pub fn posture_table(pb: &Problem, o: &Optimization) -> Table {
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
        format!(
            "static postures: nominal = the file's posture projected onto the constraints (head at {:.4} m), \
             optimal = the optimum",
            o.problem.head_target()
        ),
    ];
    let mut rows = Vec::new();
    // Fixed decimals, never `-0.0000`; `prec` 0 for a residual, written as `truth::num` writes it (`1.2e-10`, `0`).
    let mut row = |name: &str, a: f64, b: f64, prec: usize| {
        let f = |v: f64, sign: bool| match prec {
            0 if sign && v > 0.0 && truth::num(v) != "0" => format!("+{}", truth::num(v)),
            0 => truth::num(v),
            _ => truth::fixed(v, prec, sign),
        };
        rows.push(vec![name.to_string(), f(a, false), f(b, false), f(b - a, true)]);
    };
    row("DRMSI (static posture)", n.drmsi, x.drmsi, 3);
    if pb.model.floating_base {
        row("waist height [m]", n.waist_height, x.waist_height, 4);
    }
    row("head height [m]", n.head[1], x.head[1], 4);
    row("head error [m]", n.head_error, x.head_error, 0);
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
    Table {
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
    let point = |r: &crate::optimize::PointReport| {
        json!({
            "q": r.q, "drmsi": r.drmsi, "waist_height": r.waist_height,
            "head_tip": r.head, "head_tip_frame": p.task_frame, "head_error": r.head_error,
            "com": r.com, "zmp_x": r.zmp, "zmp_margin": r.zmp_margin,
            "max_violation": r.max_violation, "worst_constraint": r.worst_constraint,
        })
    };
    let x = p.x_of(&o.optimal.q);
    let mut c = vec![0.0; crate::optimize::problem::ConstrainedProblem::n_eq(p)];
    crate::optimize::problem::ConstrainedProblem::eq(p, &x, &mut c);
    let mut g = vec![0.0; crate::optimize::problem::ConstrainedProblem::n_ineq(p)];
    crate::optimize::problem::ConstrainedProblem::ineq(p, &x, &mut g);
    let eqs: Vec<_> = p
        .eq_names()
        .into_iter()
        .zip(&c)
        .map(|(n, v)| json!({"name": n, "residual": v}))
        .collect();
    let ineqs: Vec<_> = (0..g.len())
        .map(|i| json!({"name": crate::optimize::problem::ConstrainedProblem::ineq_name(p, i), "value": g[i]}))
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
