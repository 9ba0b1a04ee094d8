//! The `analyze` pipeline: which posture to analyse, its DRMEs, ranks and DRMSI, and the two ways of showing them
//! (the JSON of `analyze --json` and the text table). The command line and the Python package both build a
//! [`PostureAnalysis`]; the command line only writes what [`PostureAnalysis::json`] or [`PostureAnalysis::text`]
//! return.

use crate::dynamics::contact::{Contact, ContactKind};
use crate::error::{Error, Result};
use crate::manipulability::drm::LinkDrm;
use crate::manipulability::{ellipse::Ellipse, DrmWorkspace, IndexSettings, RankMode, TaskComponent};
use crate::model::Model;
use crate::problem::{PostureSpec, Problem};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Which posture to analyse or walk (`--posture` of `analyze` and `simulate`).
#[derive(Clone, Debug)]
pub enum PostureChoice {
    /// The problem's nominal: the file's posture projected onto the constraints (head target, feet on the terrain).
    Nominal,
    /// The file's `posture` section as written, not projected.
    FileSection,
    /// The optimiser's optimum (runs the configured solve).
    Optimal,
    /// A posture file (e.g. `optimal_posture.json` written by `solve`).
    Path(PathBuf),
}

impl PostureChoice {
    /// `nominal`, `file`, `optimal` or the path of a posture file. A value that is none of the three words and does
    /// not look like a path (no `/`, no `.`) is invalid input naming `--posture` and its values: `--posture
    /// optimial` used to be taken as a file name and fail with exit 1, "not found".
    pub fn parse(s: &str) -> Result<PostureChoice> {
        Ok(match s {
            "nominal" => PostureChoice::Nominal,
            "file" => PostureChoice::FileSection,
            "optimal" => PostureChoice::Optimal,
            p if p.contains(['/', '.']) => PostureChoice::Path(p.into()),
            p => {
                return Err(Error::invalid(
                    "(command line)",
                    "--posture",
                    format!(
                        "expected nominal, file, optimal or the path of a posture file such as \
                         out/ladder/solve/optimal_posture.json (got {p:?}: not one of those words, and with no `/` or `.` \
                         it is not taken for a path)"
                    ),
                ))
            }
        })
    }

    /// The chosen posture and a phrase describing it. `Nominal` projects the file's posture (an infeasible
    /// problem is [`Error::Infeasible`]), `Optimal` runs the solve, `Path` loads and validates a posture file
    /// against the problem's model.
    pub fn resolve(&self, pb: &Problem) -> Result<(PostureSpec, String)> {
        Ok(match self {
            PostureChoice::Nominal => (
                crate::optimize::nominal(&pb.optimize_inputs())?.0,
                "nominal (the file's posture projected onto the constraints: feet on the terrain, head at its target)"
                    .to_string(),
            ),
            PostureChoice::FileSection => (
                pb.spec.posture.clone(),
                "the file's posture as written (unprojected: head not at its target)".to_string(),
            ),
            PostureChoice::Optimal => {
                let (o, _) = pb.optimize_walkable(None)?;
                o.check_feasible(&pb.file)?;
                (
                    crate::posture::posture_from_q(&pb.model, &o.optimal.q, &pb.spec.posture.contacts),
                    "optimal (the optimiser's optimum the gait planner accepts)".to_string(),
                )
            }
            PostureChoice::Path(p) => (load_posture_file(&pb.model, p)?, format!("from {}", p.display())),
        })
    }
}

/// Reads a posture file and validates it against `model` (errors name the file and `(posture file)`).
pub fn load_posture_file(model: &Model, path: &Path) -> Result<PostureSpec> {
    let s = PostureSpec::load(path)?;
    s.validate(model, &path.display().to_string(), "(posture file)")?;
    Ok(s)
}

/// The DRMEs, ranks and DRMSI of one posture (the paper's Eqs. (9)–(25) evaluated link by link), in chain order
/// with the prior-task link last. σ in [`PostureAnalysis::sigma_unit`]; tips in the world frame, m.
#[derive(Clone, Debug)]
pub struct PostureAnalysis {
    /// The configuration analysed, q order (base x m, base z m, base pitch rad, joints rad).
    pub q: Vec<f64>,
    /// Contact state, support foot first.
    pub contacts: Vec<Contact>,
    /// DRMSI of the posture (Eqs. (24)–(25)), the index's own unit.
    pub drmsi: f64,
    /// Link (body) names, chain order, the task link last.
    pub links: Vec<String>,
    /// Tip frame of each link.
    pub tip_frames: Vec<String>,
    /// The prior-task link (body name).
    pub task_link: String,
    /// The prior-task frame.
    pub task_frame: String,
    /// Components of the prior task: `x`, `z`, `pitch`.
    pub task_components: Vec<&'static str>,
    /// Rank of the prior task's Jacobian.
    pub task_rank: usize,
    /// Unit of σ: (m/s²)/(N·m), or per unit normalised torque when `index.normalize_torques`.
    pub sigma_unit: &'static str,
    /// Structural rank of each link (its rank at generic postures).
    pub structural_ranks: Vec<usize>,
    /// Whether each link is summed in the DRMSI (the task link only with `index.include_task_link`).
    pub in_index: Vec<bool>,
    /// Index weight a_j of each link.
    pub weights: Vec<f64>,
    /// Each link's DRM evaluation (σ, ranks, w_j, V_j, a_j·V_j, the DME).
    pub res: Vec<LinkDrm>,
}

fn component_name(c: &TaskComponent) -> &'static str {
    match c {
        TaskComponent::X => "x",
        TaskComponent::Z => "z",
        TaskComponent::Pitch => "pitch",
    }
}

impl PostureAnalysis {
    /// Evaluates `q` on a fresh workspace for `contacts` built from the problem's model and index settings.
    pub fn evaluate(pb: &Problem, q: Vec<f64>, contacts: &[Contact]) -> Result<PostureAnalysis> {
        let mut ws = DrmWorkspace::new(&pb.model, &pb.spec.index, contacts, &pb.file)?;
        let drmsi = ws.evaluate(&pb.model, &q)?;
        Ok(PostureAnalysis::of_workspace(&pb.model, &pb.spec.index, &ws, q, drmsi))
    }

    /// The analysis held by a workspace that has just evaluated `q` to `drmsi`.
    pub fn of_workspace(
        model: &Model,
        index: &IndexSettings,
        ws: &DrmWorkspace,
        q: Vec<f64>,
        drmsi: f64,
    ) -> PostureAnalysis {
        let nl = ws.chain.links.len();
        PostureAnalysis {
            q,
            contacts: ws.contacts.clone(),
            drmsi,
            links: ws.chain.links.iter().map(|l| model.body_name[l.body].clone()).collect(),
            tip_frames: ws.chain.links.iter().map(|l| l.frame.clone()).collect(),
            task_link: model.body_name[ws.chain.task_body].clone(),
            task_frame: ws.chain.task_frame.clone(),
            task_components: ws.chain.task_components.iter().map(component_name).collect(),
            task_rank: ws.task_rank(),
            sigma_unit: if index.normalize_torques {
                "m/s² per unit normalised torque"
            } else {
                "(m/s²)/(N·m)"
            },
            structural_ranks: ws.structural_rank.clone(),
            in_index: (0..nl).map(|k| k + 1 < nl || index.include_task_link).collect(),
            weights: ws.chain.links.iter().map(|l| l.weight).collect(),
            res: ws.links.clone(),
        }
    }

    /// `analyze --json`: the problem, the posture (`described`), q, the contacts, the prior task, the settings and
    /// one entry per link.
    pub fn json(&self, pb: &Problem, described: &str) -> serde_json::Value {
        let model = &pb.model;
        let contacts: Vec<_> = self.contacts.iter().map(|c| contact_json(model, c)).collect();
        let links: Vec<_> = (0..self.links.len())
            .map(|k| {
                let l = &self.res[k];
                let e = Ellipse::drme(l, 1.0);
                json!({
                    "link": self.links[k], "tip_frame": self.tip_frames[k], "tip": l.tip, "sigma": l.sigma,
                    "rank": l.rank, "numeric_rank": l.numeric_rank, "structural_rank": self.structural_ranks[k],
                    "w": l.w, "volume": l.volume, "weight": self.weights[k], "weighted_volume": l.weighted,
                    "in_index": self.in_index[k],
                    "ellipse": {"centre": e.centre, "semi_axes_unscaled": e.semi_axes, "angle_rad": e.angle},
                    "dme_sigma": l.dme_sigma, "dme_angle_rad": l.dme_angle,
                })
            })
            .collect();
        let qv: Vec<_> = (0..model.nv)
            .map(|i| json!({"joint": model.joint_name[i], "value": self.q[i]}))
            .collect();
        json!({
            "problem": pb.spec.name, "file": pb.file, "overrides": pb.overrides, "model": model.name, "model_source": model.source,
            "posture": described,
            "q_order": "URDF joint order (posture-opt export urdf)",
            "q": self.q, "q_named": qv,
            "contacts": contacts,
            "prior_task": {"link": self.task_link, "frame": self.task_frame, "components": self.task_components, "rank": self.task_rank},
            "settings": pb.spec.index, "sigma_unit": self.sigma_unit,
            "links": links, "drmsi": self.drmsi,
        })
    }

    /// The text `analyze` prints: a header (problem, posture, contacts, prior task, rank mode, scale) and one table
    /// row per link, then the DRMSI.
    pub fn text(&self, pb: &Problem, described: &str) -> String {
        let (model, index) = (&pb.model, &pb.spec.index);
        let mut o = String::new();
        let contact_txt: Vec<String> = self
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
            self.task_frame,
            self.task_components.join(", "),
            match index.rank {
                RankMode::Structural => "structural",
                RankMode::Numeric => "numeric",
            },
            index.scale
        );
        let _ = writeln!(o, "σ in {}; w_j = Π s·σ; V_j = c·w_j; a_j in m^-rank", self.sigma_unit);
        let _ = writeln!(o);
        let _ = writeln!(
            o,
            "{:<14} {:>8} {:>8} {:>11} {:>11} {:>4} {:>11} {:>11} {:>11}",
            "link", "tip x", "tip z", "σ1", "σ2", "rank", "w_j", "V_j", "a_j·V_j"
        );
        let nl = self.links.len();
        for k in 0..nl {
            let l = &self.res[k];
            let marker = if k + 1 == nl && !index.include_task_link {
                " (task, not summed)"
            } else {
                ""
            };
            let _ = writeln!(
                o,
                "{:<14} {:>8.4} {:>8.4} {:>11.4e} {:>11.4e} {:>4} {:>11.5} {:>11.5} {:>11.5}{marker}",
                self.links[k], l.tip[0], l.tip[1], l.sigma[0], l.sigma[1], l.rank, l.w, l.volume, l.weighted
            );
        }
        let _ = writeln!(o);
        let _ = writeln!(o, "DRMSI = {:.6} (static posture)", self.drmsi);
        o
    }
}

/// One contact as `analyze --json` shows it: side, kind, body, frame, the constrained components and the body
/// whose pitch the contact fixes (surface and toe contacts).
fn contact_json(model: &Model, c: &Contact) -> serde_json::Value {
    let (body, point) = c.body_and_point(model);
    let constrained: Vec<&str> = if c.kind.rows() == 3 {
        vec!["x", "z", "pitch"]
    } else {
        vec!["x", "z"]
    };
    json!({
        "side": c.side.name(), "kind": c.kind.name(), "body": model.body_name[body],
        "frame": model.points[point].name, "constrained": constrained,
        "pitch_of": if matches!(c.kind, ContactKind::Surface | ContactKind::Toe) { Some(&model.body_name[body]) } else { None },
    })
}
