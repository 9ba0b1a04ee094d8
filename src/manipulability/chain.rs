//! The chain of index links from the support body to the prior-task link, resolved once per contact state.

use super::settings::{IndexSettings, TaskComponent};
use crate::dynamics::contact::Contact;
use crate::error::{Error, Result};
use crate::model::{Model, NONE};

/// One link of the index: the DRME is drawn at the body-fixed point `local` of body `body`.
#[derive(Clone, Debug)]
pub struct IndexLink {
    /// Body index.
    pub body: usize,
    /// Tip in the body frame: the joint that leads on towards the task link (or the task point for the last).
    pub local: [f64; 2],
    /// URDF frame whose origin is this tip.
    pub frame: String,
    /// a_j (numeric value; unit m^-rank).
    pub weight: f64,
}

/// The resolved chain and task.
#[derive(Clone, Debug)]
pub struct Chain {
    /// Support body (`NONE` for a fixed base): the root of the chain, itself not a link.
    pub support: usize,
    /// Index links in order, the task link last.
    pub links: Vec<IndexLink>,
    /// Task point on the task body (body, local) and its URDF frame name.
    pub task_body: usize,
    /// The task point in the task body's frame, m.
    pub task_local: [f64; 2],
    /// URDF frame whose origin is the task point.
    pub task_frame: String,
    /// The prior task's components, in row order of A (Eq. 10).
    pub task_components: Vec<TaskComponent>,
}

/// Tree path from `from` (exclusive, may be `NONE` = world) to `to` (inclusive): each entry is a body.
fn tree_path(model: &Model, from: usize, to: usize) -> Vec<usize> {
    let ancestors = |mut b: usize| {
        let mut v = Vec::new();
        while b != NONE {
            v.push(b);
            b = model.parent[b];
        }
        v
    };
    let up = if from == NONE { Vec::new() } else { ancestors(from) };
    let down = ancestors(to);
    // Lowest common ancestor: the first of `up` that is also in `down`.
    let lca = up.iter().position(|b| down.contains(b));
    // `up` minus `from` itself, up to and including the common ancestor.
    let mut path: Vec<usize> = match lca {
        Some(k) => up[1..=k].to_vec(),
        None => up.iter().skip(1).copied().collect(),
    };
    let stop = lca
        .map(|k| down.iter().position(|b| *b == up[k]).unwrap())
        .unwrap_or(down.len());
    let mut tail: Vec<usize> = down[..stop].to_vec();
    tail.reverse();
    if from != NONE && lca.is_none() {
        // Disjoint trees cannot happen in a valid model; keep the path well-defined anyway.
        path.clear();
    }
    path.extend(tail);
    // Floating-base massless links are never links of the index.
    path.retain(|&b| model.real_body[b]);
    path
}

impl Chain {
    /// Resolves the chain for `contacts` (the first contact is the support foot). `file` names the problem file
    /// in errors; fields are reported as `index.*` / `posture.contacts`.
    pub fn resolve(model: &Model, settings: &IndexSettings, contacts: &[Contact], file: &str) -> Result<Chain> {
        let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
        let body_names = || model.body_list();
        // Support body.
        let support = match contacts.first() {
            Some(c) => {
                if model.feet.is_none() {
                    return Err(bad(
                        "posture.contacts",
                        format!("model {:?} has no feet; contacts are not allowed", model.name),
                    ));
                }
                c.body_and_point(model).0
            }
            None => {
                if model.floating_base {
                    return Err(bad(
                        "posture.contacts",
                        "a floating-base model needs at least one contact (the support foot) for the index".into(),
                    ));
                }
                NONE
            }
        };
        // Task link and point.
        let task_body = match &settings.prior_task.link {
            Some(name) => model.body_index(name).filter(|&b| model.real_body[b]).ok_or_else(|| {
                bad(
                    "index.prior_task.link",
                    format!("unknown link {name:?}; expected one of {}", body_names()),
                )
            })?,
            None => match model.head {
                Some((b, _)) => b,
                None => {
                    return Err(bad(
                        "index.prior_task.link",
                        format!("model {:?} declares no head; name the task link", model.name),
                    ))
                }
            },
        };
        let (task_local, task_frame) = match &settings.prior_task.point {
            Some(pname) => {
                let p = model.point_index(pname).ok_or_else(|| {
                    let all: Vec<&str> = model.points.iter().map(|p| p.name.as_str()).collect();
                    bad(
                        "index.prior_task.point",
                        format!("unknown point {pname:?}; expected one of {}", all.join(", ")),
                    )
                })?;
                if model.points[p].body != task_body {
                    return Err(bad(
                        "index.prior_task.point",
                        format!(
                            "point {pname:?} is not on the task link {:?}",
                            model.body_name[task_body]
                        ),
                    ));
                }
                (model.points[p].local, pname.clone())
            }
            None => match model.head {
                Some((b, p)) if b == task_body => (model.points[p].local, model.points[p].name.clone()),
                _ => (model.tip[task_body], format!("{}_tip", model.body_name[task_body])),
            },
        };
        if settings.prior_task.components.is_empty() {
            return Err(bad(
                "index.prior_task.components",
                "at least one of \"x\", \"z\", \"pitch\" is required".into(),
            ));
        }
        for (k, c) in settings.prior_task.components.iter().enumerate() {
            if settings.prior_task.components[..k].contains(c) {
                return Err(bad("index.prior_task.components", format!("{c:?} is listed twice")));
            }
        }
        if task_body == support {
            return Err(bad(
                "index.prior_task.link",
                "the task link cannot be the support body itself".into(),
            ));
        }
        let path = tree_path(model, support, task_body);
        // Tips along the path.
        let mut all: Vec<IndexLink> = Vec::with_capacity(path.len());
        let mut prev_body = support;
        for (k, &b) in path.iter().enumerate() {
            let last = k + 1 == path.len();
            // The joint between the previous body and this one, as a point of this body's frame: it is the
            // previous link's tip (up: the previous body's own joint; down: this body's origin).
            let prev_tip = (prev_body != NONE).then(|| {
                if model.parent[prev_body] == b {
                    model.joint_origin[prev_body]
                } else {
                    [0.0, 0.0]
                }
            });
            let (local, frame) = if last {
                (task_local, task_frame.clone())
            } else {
                let next = path[k + 1];
                if model.parent[b] == next {
                    ([0.0, 0.0], model.body_name[b].clone())
                } else {
                    let o = model.joint_origin[next];
                    let frame = if model.tip[b] == o {
                        format!("{}_tip", model.body_name[b])
                    } else {
                        model.body_name[next].clone()
                    };
                    (o, frame)
                }
            };
            let coincides =
                matches!(prev_tip, Some(pl) if (pl[0] - local[0]).abs() < 1e-12 && (pl[1] - local[1]).abs() < 1e-12);
            if !(coincides && settings.links.is_empty() && !last) {
                let weight = settings.weights.get(&model.body_name[b]).copied().unwrap_or(1.0);
                all.push(IndexLink {
                    body: b,
                    local,
                    frame,
                    weight,
                });
            }
            prev_body = b;
        }
        // Explicit link list: a subsequence of the path, the task link last.
        let links = if settings.links.is_empty() {
            all
        } else {
            let path_names: Vec<&str> = path.iter().map(|&b| model.body_name[b].as_str()).collect();
            let mut chosen = Vec::with_capacity(settings.links.len());
            for (k, name) in settings.links.iter().enumerate() {
                let Some(l) = all.iter().find(|l| model.body_name[l.body] == *name) else {
                    return Err(bad(
                        &format!("index.links[{k}]"),
                        format!(
                            "link {name:?} is not on the chain from {} to the task link {:?}; allowed: {}",
                            if support == NONE {
                                "the base".to_string()
                            } else {
                                format!("the support body {:?}", model.body_name[support])
                            },
                            model.body_name[task_body],
                            path_names.join(", ")
                        ),
                    ));
                };
                chosen.push(l.clone());
            }
            if chosen.last().map(|l| l.body) != Some(task_body) {
                return Err(bad(
                    "index.prior_task.link",
                    format!(
                        "the task link {:?} must be on the chain: the last entry of index.links (got {:?})",
                        model.body_name[task_body],
                        settings.links.last().unwrap()
                    ),
                ));
            }
            chosen
        };
        for (name, w) in &settings.weights {
            if !links.iter().any(|l| model.body_name[l.body] == *name) {
                return Err(bad(
                    &format!("index.weights.{name}"),
                    format!("{name:?} is not an index link"),
                ));
            }
            if !(w.is_finite() && *w >= 0.0) {
                return Err(bad(
                    &format!("index.weights.{name}"),
                    format!("must be finite and ≥ 0 (got {w})"),
                ));
            }
        }
        Ok(Chain {
            support,
            links,
            task_body,
            task_local,
            task_frame,
            task_components: settings.prior_task.components.clone(),
        })
    }
}
