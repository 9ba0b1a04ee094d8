//! The named points of an imported model: each foot's heel, ball and toe tip, the head's task point, and every
//! body's tip (see [`super::feet`] for how feet and head are found).

use super::bodies::{kept_children, subtree_bodies, subtree_links, Body};
use super::feet;
use super::sole::{self, FootFrame};
use super::tree::Tree;
use super::ImportOptions;
use crate::error::{Error, Result};
use crate::model::spec::{FootSpec, PointSpec};
use nalgebra::Vector3;
use std::collections::HashMap;

/// Where the ball of a rigid foot (no toe joint) sits along the sole, as a fraction from the heel to the toe tip.
const RIGID_BALL_FRACTION: f64 = 0.7;

/// The points found, and what the report says about them.
pub(crate) struct Points {
    /// Heel and ball of the right foot, then of the left one.
    pub points: Vec<PointSpec>,
    /// One line per foot.
    pub report_feet: Vec<String>,
    /// What was assumed (for the model's assumptions), e.g. a sole length.
    pub assumptions: Vec<String>,
    /// Right foot, then left.
    pub feet: Vec<FootSpec>,
    /// The head link and the body holding it.
    pub head_link: usize,
    pub head_body: usize,
    /// How the head's task point was chosen.
    pub head_source: String,
    /// Tip `[x, z]` of every body in its frame, m.
    pub tip_local: Vec<[f64; 2]>,
}

/// Feet, head and tips. Tips: a foot's toe tip, the head point, else the child joint towards the head, else the
/// heaviest child subtree's joint, else twice the CoM.
pub(crate) fn find_points(file: &str, tree: &Tree, bodies: &[Body], opts: &ImportOptions) -> Result<Points> {
    let geo = feet::Geometry::new(tree);
    let foot_links = feet::find_feet(file, tree, opts)?;
    let mut out = Points {
        points: Vec::new(),
        report_feet: Vec::new(),
        assumptions: Vec::new(),
        feet: Vec::new(),
        head_link: 0,
        head_body: 0,
        head_source: String::new(),
        tip_local: Vec::new(),
    };
    let mut tips: HashMap<usize, Vector3<f64>> = HashMap::new();
    let mut foot_bodies = Vec::new();
    for (side, link) in [("right", foot_links[0]), ("left", foot_links[1])] {
        foot_bodies.push(foot(file, tree, bodies, opts, &geo, side, link, &mut tips, &mut out)?);
    }
    if foot_bodies[0] == foot_bodies[1] {
        return Err(Error::invalid(
            file,
            "--left-foot",
            format!(
                "both feet are in body {:?}; name the foot links with --left-foot and --right-foot",
                bodies[foot_bodies[0]].name
            ),
        ));
    }
    let head = feet::head(file, tree, &geo, opts)?;
    let head_body = tree.body_of_link[head.link].expect("head inside the robot");
    tips.insert(head_body, head.point);
    out.head_link = head.link;
    out.head_body = head_body;
    out.head_source = head.source;
    out.assumptions.extend(head.assumed);
    out.tip_local = body_tips(bodies, head_body, &tips);
    Ok(out)
}

/// One foot: its body (returned), heel and ball points, foot spec and report line; records its toe tip in
/// `tips`.
#[allow(clippy::too_many_arguments)]
fn foot(
    file: &str,
    tree: &Tree,
    bodies: &[Body],
    opts: &ImportOptions,
    geo: &feet::Geometry,
    side: &str,
    link: usize,
    tips: &mut HashMap<usize, Vector3<f64>>,
    out: &mut Points,
) -> Result<usize> {
    let robot = tree.robot;
    let fb = tree.body_of_link[link].expect("foot inside the robot");
    if fb == 0 {
        return Err(Error::invalid(
            file,
            format!("--{side}-foot"),
            format!(
                "link {:?} is part of the base body; a foot needs a pitch joint (ankle) above it",
                robot.links[link].name
            ),
        ));
    }
    let kc = kept_children(bodies, fb);
    let toe = if kc.len() == 1 { Some(kc[0]) } else { None };
    let frame = foot_frame(bodies, opts, side, fb, toe);
    let sole = sole::sole(file, geo, tree, &frame, opts.sole)?;
    out.assumptions.extend(sole.assumed.clone());
    let o = bodies[fb].origin;
    let link_names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let heel_name = unique(robot, format!("{side}_heel"), &link_names);
    let ball_name = unique(robot, format!("{side}_ball"), &link_names);
    let heel = [sole.heel_x - o[0], sole.z - o[2]];
    let toe_x = sole.toe_x;
    let (ball, toe_tip_name, toe_body_name) = match toe {
        Some(t) => {
            let ot = bodies[t].origin;
            tips.insert(t, Vector3::new(toe_x, 0.0, sole.z));
            (
                [ot[0] - o[0], sole.z - o[2]],
                format!("{}_tip", bodies[t].name),
                Some(bodies[t].name.clone()),
            )
        }
        None => {
            tips.insert(fb, Vector3::new(toe_x, 0.0, sole.z));
            let bx = sole.heel_x + RIGID_BALL_FRACTION * (toe_x - sole.heel_x);
            ([bx - o[0], sole.z - o[2]], format!("{}_tip", bodies[fb].name), None)
        }
    };
    out.points.push(PointSpec {
        name: heel_name.clone(),
        body: bodies[fb].name.clone(),
        position: heel,
    });
    out.points.push(PointSpec {
        name: ball_name.clone(),
        body: bodies[fb].name.clone(),
        position: ball,
    });
    out.report_feet.push(format!(
        "{side} foot: body {} (link {}), {}; sole from {}: heel {:.4} m, toe tip {:.4} m from the ankle, {:.4} m below it",
        bodies[fb].name,
        robot.links[link].name,
        match &toe_body_name {
            Some(t) => format!("toe segment {t}"),
            None => "no toe joint (rigid foot: contact kind `toe` unavailable)".into(),
        },
        sole.source,
        sole.heel_x - o[0],
        toe_x - o[0],
        o[2] - sole.z
    ));
    out.feet.push(FootSpec {
        foot: bodies[fb].name.clone(),
        toe: toe_body_name,
        heel: heel_name,
        ball: ball_name,
        toe_tip: toe_tip_name,
    });
    Ok(fb)
}

/// The foot as the sole search sees it: its links (and its toe's), the ankle, the leg's hip height.
fn foot_frame<'a>(
    bodies: &[Body],
    opts: &ImportOptions,
    side: &'a str,
    fb: usize,
    toe: Option<usize>,
) -> FootFrame<'a> {
    let mut links: Vec<usize> = bodies[fb].links.clone();
    links.extend(toe.map(|t| subtree_links(bodies, t)).unwrap_or_default());
    // The hip: the leg's topmost kept joint (its body's parent is the base).
    let mut hip = fb;
    while let Some(p) = bodies[hip].parent.filter(|&p| p != 0) {
        hip = p;
    }
    let given = if side == "right" {
        &opts.right_foot
    } else {
        &opts.left_foot
    };
    FootFrame {
        side,
        field: if given.is_some() {
            format!("--{side}-foot")
        } else {
            format!("{side} foot")
        },
        links,
        ankle: bodies[fb].origin,
        hip_z: bodies[hip].origin[2],
    }
}

/// `want`, or `want_1`, `want_2`, … until it names no link (of `taken`) and no joint.
fn unique(robot: &urdf_rs::Robot, want: String, taken: &[&str]) -> String {
    let mut n = want.clone();
    let mut k = 1;
    while taken.contains(&n.as_str()) || robot.joints.iter().any(|j| j.name == n) {
        n = format!("{want}_{k}");
        k += 1;
    }
    n
}

/// Tip of every body in its frame: the given world tip (`tips`), else the child joint towards the head, else
/// the heaviest child subtree's joint, else twice the CoM from the origin.
fn body_tips(bodies: &[Body], head_body: usize, tips: &HashMap<usize, Vector3<f64>>) -> Vec<[f64; 2]> {
    let on_head_path: Vec<bool> = {
        let mut v = vec![false; bodies.len()];
        let mut b = Some(head_body);
        while let Some(x) = b {
            v[x] = true;
            b = bodies[x].parent;
        }
        v
    };
    let subtree_mass = |b: usize| -> f64 { subtree_bodies(bodies, b).iter().map(|&x| bodies[x].mass).sum() };
    let mut tip_local: Vec<[f64; 2]> = Vec::with_capacity(bodies.len());
    for b in 0..bodies.len() {
        let o = bodies[b].origin;
        let t = if let Some(t) = tips.get(&b) {
            *t
        } else {
            let kc = kept_children(bodies, b);
            if let Some(&c) = kc.iter().find(|&&c| on_head_path[c]) {
                bodies[c].origin
            } else if let Some(&c) = kc.iter().max_by(|&&a, &&c| subtree_mass(a).total_cmp(&subtree_mass(c))) {
                bodies[c].origin
            } else {
                o + 2.0 * (bodies[b].com - o)
            }
        };
        tip_local.push([t[0] - o[0], t[2] - o[2]]);
    }
    tip_local
}
