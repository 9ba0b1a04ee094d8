//! `posture-opt analyze`: DRMEs, ranks and DRMSI of one posture.

use anyhow::Result;
use posture_opt::dynamics::contact::ContactKind;
use posture_opt::manipulability::{ellipse::Ellipse, DrmWorkspace, RankMode, TaskComponent};
use posture_opt::problem::{PostureSpec, Problem};
use serde_json::json;
use std::fmt::Write as _;

/// Which posture to analyse.
pub enum PostureChoice {
    /// The problem's nominal: the file's posture projected onto the constraints (head target, feet on the terrain).
    Nominal,
    /// The file's `posture` section as written, not projected.
    FileSection,
    /// The optimiser's optimum (runs the configured solve).
    Optimal,
    /// A posture file (e.g. `optimal_posture.json` written by `solve`).
    Path(std::path::PathBuf),
}

impl PostureChoice {
    /// `nominal`, `file`, `optimal` or a path.
    pub fn parse(s: &str) -> PostureChoice {
        match s {
            "nominal" => PostureChoice::Nominal,
            "file" => PostureChoice::FileSection,
            "optimal" => PostureChoice::Optimal,
            p => PostureChoice::Path(p.into()),
        }
    }
}

pub fn run(args: &crate::ProblemArgs, posture: PostureChoice, as_json: bool) -> Result<()> {
    let mut o = String::new();
    let pb = Problem::load_with(&args.problem, &args.set)?;
    let model = &pb.model;
    let (spec, described) = match &posture {
        PostureChoice::Nominal => (
            posture_opt::optimize::nominal(&pb.optimize_inputs())?.0,
            "nominal (the file's posture projected onto the constraints: feet on the terrain, head at its target)"
                .to_string(),
        ),
        PostureChoice::FileSection => (
            pb.spec.posture.clone(),
            "the file's posture as written (unprojected: head not at its target)".to_string(),
        ),
        PostureChoice::Optimal => (
            posture_opt::optimize::optimal_posture(&pb.optimize_inputs())?,
            "optimal (the optimiser's optimum)".to_string(),
        ),
        PostureChoice::Path(p) => {
            let s = PostureSpec::load(p)?;
            s.validate(model, &p.display().to_string(), "(posture file)")?;
            (s, format!("from {}", p.display()))
        }
    };
    let q = spec.to_q(model);
    let mut ws = DrmWorkspace::new(model, &pb.spec.index, &spec.contacts, &pb.file)?;
    let drmsi = ws.evaluate(model, &q).map_err(posture_opt::Error::Numerical)?;
    let names: Vec<&str> = ws
        .chain
        .links
        .iter()
        .map(|l| model.body_name[l.body].as_str())
        .collect();
    let nl = names.len();
    let comps: Vec<&str> = ws
        .chain
        .task_components
        .iter()
        .map(|c| match c {
            TaskComponent::X => "x",
            TaskComponent::Z => "z",
            TaskComponent::Pitch => "pitch",
        })
        .collect();
    let unit = if pb.spec.index.normalize_torques {
        "m/s² per unit normalised torque"
    } else {
        "(m/s²)/(N·m)"
    };
    if as_json {
        let contacts: Vec<_> = spec
            .contacts
            .iter()
            .map(|c| {
                let (body, point) = c.body_and_point(model);
                let constrained: Vec<&str> =
                    if c.kind.rows() == 3 { vec!["x", "z", "pitch"] } else { vec!["x", "z"] };
                json!({
                    "side": c.side.name(), "kind": c.kind.name(), "body": model.body_name[body],
                    "frame": model.points[point].name, "constrained": constrained,
                    "pitch_of": if matches!(c.kind, ContactKind::Surface | ContactKind::Toe) { Some(&model.body_name[body]) } else { None },
                })
            })
            .collect();
        let links: Vec<_> = (0..nl)
            .map(|k| {
                let l = &ws.links[k];
                let cl = &ws.chain.links[k];
                let e = Ellipse::drme(l, 1.0);
                json!({
                    "link": names[k], "tip_frame": cl.frame, "tip": l.tip, "sigma": l.sigma,
                    "rank": l.rank, "numeric_rank": l.numeric_rank, "structural_rank": ws.structural_rank[k],
                    "w": l.w, "volume": l.volume, "weight": cl.weight, "weighted_volume": l.weighted,
                    "in_index": k + 1 < nl || pb.spec.index.include_task_link,
                    "ellipse": {"centre": e.centre, "semi_axes_unscaled": e.semi_axes, "angle_rad": e.angle},
                    "dme_sigma": l.dme_sigma, "dme_angle_rad": l.dme_angle,
                })
            })
            .collect();
        let qv: Vec<_> = (0..model.nv)
            .map(|i| json!({"joint": model.joint_name[i], "value": q[i]}))
            .collect();
        let out = json!({
            "problem": pb.spec.name, "file": pb.file, "overrides": pb.overrides, "model": model.name, "model_source": model.source,
            "posture": described,
            "q_order": "URDF joint order (posture-opt export urdf)",
            "q": q, "q_named": qv,
            "contacts": contacts,
            "prior_task": {"link": model.body_name[ws.chain.task_body], "frame": ws.chain.task_frame, "components": comps, "rank": ws.task_rank()},
            "settings": pb.spec.index, "sigma_unit": unit,
            "links": links, "drmsi": drmsi,
        });
        let _ = writeln!(o, "{}", serde_json::to_string_pretty(&out)?);
        return super::emit(&o);
    }
    let contact_txt: Vec<String> = spec
        .contacts
        .iter()
        .map(|c| format!("{} {}", c.side.name(), c.kind.name()))
        .collect();
    let _ = writeln!(o, "problem {} ({}), model {}", pb.spec.name, pb.file, model.name);
    let _ = writeln!(o, "posture: {described}");
    let _ = writeln!(
        o,
        "contact: {}; prior task: {} ({}); rank: {}; scale s = {}",
        if contact_txt.is_empty() {
            "fixed base".to_string()
        } else {
            contact_txt.join(" + ")
        },
        ws.chain.task_frame,
        comps.join(", "),
        match pb.spec.index.rank {
            RankMode::Structural => "structural",
            RankMode::Numeric => "numeric",
        },
        pb.spec.index.scale
    );
    let _ = writeln!(o, "σ in {unit}; w_j = Π s·σ; V_j = c·w_j; a_j in m^-rank");
    let _ = writeln!(o);
    let _ = writeln!(
        o,
        "{:<14} {:>8} {:>8} {:>11} {:>11} {:>4} {:>11} {:>11} {:>11}",
        "link", "tip x", "tip z", "σ1", "σ2", "rank", "w_j", "V_j", "a_j·V_j"
    );
    for k in 0..nl {
        let l = &ws.links[k];
        let marker = if k + 1 == nl && !pb.spec.index.include_task_link {
            " (task, not summed)"
        } else {
            ""
        };
        let _ = writeln!(
            o,
            "{:<14} {:>8.4} {:>8.4} {:>11.4e} {:>11.4e} {:>4} {:>11.5} {:>11.5} {:>11.5}{marker}",
            names[k], l.tip[0], l.tip[1], l.sigma[0], l.sigma[1], l.rank, l.w, l.volume, l.weighted
        );
    }
    let _ = writeln!(o);
    let _ = writeln!(o, "DRMSI = {drmsi:.6} (static posture)");
    super::emit(&o)
}
