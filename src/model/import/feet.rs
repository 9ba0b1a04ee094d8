//! Feet and head of an imported robot.
//!
//! * **Feet.** `--left-foot` / `--right-foot` name a link; by default the foot of each side is the lowest link
//!   (link origin or collision geometry) with y > 0 (left) or y < 0 (right) at the reference posture. The foot
//!   body is the kept body that link belongs to; if that body has exactly one kept child body (a toe joint), the
//!   child is the toe segment.
//! * **Sole.** `--sole`, else the collision geometry, else marker frames (see the `sole` submodule). Rigid foot:
//!   the ball (a third contact point) sits at 70 % of the sole from the heel; with a toe segment it is below the
//!   toe joint and the toe tip is on the toe.
//! * **Head.** `--head LINK[@x,y,z]`: the task point is the link frame's point at the offset; without an offset
//!   the top of the link's collision geometry above its CoM (or the CoM). Default link: the highest link with
//!   mass whose name contains `head` (else any link so named), else — stated in the report and the model's
//!   assumptions — the link with mass whose CoM is highest within 5 cm of the sagittal plane (not an arm's);
//!   without one an error asks for `--head`.

use super::{origin_iso, ImportOptions, Tree};
use crate::error::{Error, Result};
use nalgebra::{Point3, Vector3};

/// A link is on a side when its origin is farther than this from the sagittal plane (|y| > …), m.
const SIDE_OFFSET: f64 = 1e-3;
/// A head chosen without a name has its CoM at most this far from the sagittal plane (not on an arm), m.
pub const MIDLINE: f64 = 0.05;

/// World points of every link's primitive collision shapes at the reference posture.
pub(crate) struct Geometry {
    pub points: Vec<Vec<Vector3<f64>>>,
}

impl Geometry {
    pub fn new(tree: &Tree) -> Geometry {
        let robot = tree.robot;
        let mut points = vec![Vec::new(); robot.links.len()];
        for (l, link) in robot.links.iter().enumerate() {
            let Some(pose) = tree.pose[l] else { continue };
            for c in &link.collision {
                let iso = pose * origin_iso(&c.origin);
                let mut local: Vec<Vector3<f64>> = Vec::new();
                match &c.geometry {
                    urdf_rs::Geometry::Box { size } => {
                        let [a, b, h] = size.0;
                        for sx in [-0.5, 0.5] {
                            for sy in [-0.5, 0.5] {
                                for sz in [-0.5, 0.5] {
                                    local.push(Vector3::new(sx * a, sy * b, sz * h));
                                }
                            }
                        }
                    }
                    urdf_rs::Geometry::Sphere { radius } => {
                        // In world axes around the centre: only the centre's world position matters.
                        let centre = iso * Point3::origin();
                        for d in [
                            Vector3::new(0.0, 0.0, -radius),
                            Vector3::new(0.0, 0.0, *radius),
                            Vector3::new(*radius, 0.0, 0.0),
                            Vector3::new(-radius, 0.0, 0.0),
                        ] {
                            points[l].push(centre.coords + d);
                        }
                        continue;
                    }
                    urdf_rs::Geometry::Cylinder { radius, length } | urdf_rs::Geometry::Capsule { radius, length } => {
                        let capsule = matches!(c.geometry, urdf_rs::Geometry::Capsule { .. });
                        for end in [-0.5, 0.5] {
                            for k in 0..16 {
                                let a = k as f64 * std::f64::consts::PI / 8.0;
                                local.push(Vector3::new(radius * a.cos(), radius * a.sin(), end * length));
                            }
                            if capsule {
                                let centre = iso * Point3::new(0.0, 0.0, end * length);
                                for d in [Vector3::z(), -Vector3::z(), Vector3::x(), -Vector3::x()] {
                                    points[l].push(centre.coords + d * *radius);
                                }
                            }
                        }
                    }
                    urdf_rs::Geometry::Mesh { .. } => {}
                }
                for p in local {
                    points[l].push((iso * Point3::from(p)).coords);
                }
            }
        }
        Geometry { points }
    }
}

fn lookup(file: &str, tree: &Tree, field: &str, name: &str) -> Result<usize> {
    let l = *tree
        .link_index
        .get(name)
        .ok_or_else(|| Error::invalid(file, field, format!("no link {name:?} in the URDF")))?;
    if tree.body_of_link[l].is_none() {
        return Err(Error::invalid(
            file,
            field,
            format!("link {name:?} is not attached to the robot's base"),
        ));
    }
    Ok(l)
}

/// `[right, left]` foot links.
pub(crate) fn find_feet(file: &str, tree: &Tree, opts: &ImportOptions) -> Result<[usize; 2]> {
    let geo = Geometry::new(tree);
    let lowest = |l: usize| -> f64 {
        let o = tree.pose[l].unwrap().translation.vector[2];
        geo.points[l].iter().map(|p| p[2]).fold(o, f64::min)
    };
    let mut out = [0; 2];
    for (k, (side, given, sign)) in [("right", &opts.right_foot, -1.0), ("left", &opts.left_foot, 1.0)]
        .into_iter()
        .enumerate()
    {
        let field = format!("--{side}-foot");
        out[k] = match given {
            Some(name) => lookup(file, tree, &field, name)?,
            None => (0..tree.robot.links.len())
                .filter(|&l| tree.body_of_link[l].is_some_and(|b| b != 0))
                .filter(|&l| sign * tree.pose[l].unwrap().translation.vector[1] > SIDE_OFFSET)
                .min_by(|&a, &b| lowest(a).total_cmp(&lowest(b)))
                .ok_or_else(|| {
                    Error::invalid(
                        file,
                        &field,
                        format!(
                            "no link on the {side} (y {} 0) below a pitch joint; name the foot link with {field}",
                            if sign > 0.0 { ">" } else { "<" }
                        ),
                    )
                })?,
        };
    }
    Ok(out)
}

/// The head: its link, task point (world, reference posture), where the point came from and, when the link was
/// not named `*head*` or given, the stated choice (for the model's assumptions).
pub(crate) struct Head {
    pub link: usize,
    pub point: Vector3<f64>,
    pub source: String,
    pub assumed: Option<String>,
}

/// The head link: `--head`, else the highest link named `*head*` (with mass first: a head, not a camera or IMU
/// frame on it), else the link with mass whose CoM is highest within [`MIDLINE`] of the sagittal plane (stated).
fn head_link(file: &str, tree: &Tree, opts: &ImportOptions) -> Result<(usize, Option<[f64; 3]>, Option<String>)> {
    let robot = tree.robot;
    if let Some((name, off)) = &opts.head {
        return Ok((lookup(file, tree, "--head", name)?, *off, None));
    }
    let in_robot = |l: &usize| tree.body_of_link[*l].is_some();
    let z = |l: usize| tree.pose[l].unwrap().translation.vector[2];
    let massive = |l: &usize| robot.links[*l].inertial.mass.value > 0.0;
    let named = |need_mass: bool| {
        (0..robot.links.len())
            .filter(in_robot)
            .filter(|l| !need_mass || massive(l))
            .filter(|&l| robot.links[l].name.to_lowercase().contains("head"))
            .max_by(|&a, &b| z(a).total_cmp(&z(b)))
    };
    if let Some(l) = named(true).or_else(|| named(false)) {
        return Ok((l, None, None));
    }
    let com = |l: usize| tree.pose[l].unwrap() * Point3::from(Vector3::from(robot.links[l].inertial.origin.xyz.0));
    let Some(l) = (0..robot.links.len())
        .filter(in_robot)
        .filter(massive)
        .filter(|&l| com(l).y.abs() <= MIDLINE)
        .max_by(|&a, &b| com(a).z.total_cmp(&com(b).z))
    else {
        return Err(Error::invalid(
            file,
            "--head",
            "no link is named *head* and no link with mass has its CoM within 5 cm of the sagittal plane; name the head link with --head LINK[@X,Y,Z]",
        ));
    };
    let why = format!(
        "No URDF link is named *head*: the head is link {}, the highest CoM within {MIDLINE} m of the sagittal plane (name another with --head LINK[@X,Y,Z]).",
        robot.links[l].name
    );
    Ok((l, None, Some(why)))
}

/// The head link and its task point (see [`head_link`] and the module docs).
pub(crate) fn head(file: &str, tree: &Tree, geo: &Geometry, opts: &ImportOptions) -> Result<Head> {
    let robot = tree.robot;
    let (link, offset, assumed) = head_link(file, tree, opts)?;
    let pose = tree.pose[link].unwrap();
    let head = |point: Vector3<f64>, source: String| Head {
        link,
        point,
        source,
        assumed: assumed.clone(),
    };
    if let Some(o) = offset {
        if !o.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid(
                file,
                "--head",
                "the offset must be three finite numbers x,y,z in m",
            ));
        }
        let p = pose * Point3::new(o[0], o[1], o[2]);
        return Ok(head(
            p.coords,
            format!("offset [{}, {}, {}] m in the link frame", o[0], o[1], o[2]),
        ));
    }
    let inr = &robot.links[link].inertial;
    let com = if inr.mass.value > 0.0 {
        (pose * Point3::from(Vector3::from(inr.origin.xyz.0))).coords
    } else {
        pose.translation.vector
    };
    let top = geo.points[link].iter().map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max);
    if top.is_finite() && top > com[2] {
        Ok(head(
            Vector3::new(com[0], com[1], top),
            "the top of its collision geometry above its CoM".into(),
        ))
    } else {
        Ok(head(com, "its CoM".into()))
    }
}
