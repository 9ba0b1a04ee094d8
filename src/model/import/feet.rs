//! Feet and head of an imported robot.
//!
//! * **Feet.** `--left-foot` / `--right-foot` name a link; by default the foot of each side is the lowest link
//!   (link origin or collision geometry) with y > 0 (left) or y < 0 (right) at the reference posture. The foot
//!   body is the kept body that link belongs to; if that body has exactly one kept child body (a toe joint), the
//!   child is the toe segment.
//! * **Sole.** From the collision geometry of the foot's links (and the toe's): boxes (8 corners), spheres (the
//!   lowest point and ± radius along x), cylinders and capsules (points on the rims and caps); meshes are
//!   ignored (not read). The sole height is the lowest point; heel and toe tip are the rearmost and foremost
//!   points within 5 mm of it (all points if those span less than 2 cm). Without such geometry, the origins of
//!   massless marker links of the foot below the ankle (sole frames, force-sensor frames) if they span 2 cm;
//!   else `--sole
//!   HEEL_X,TOE_X,Z` (m, world-aligned, from the ankle joint) gives it. Rigid foot: the ball (a third contact
//!   point) sits at 70 % of the sole from the heel; with a toe segment it is below the toe joint and the toe tip
//!   is on the toe.
//! * **Head.** `--head LINK[@x,y,z]`: the task point is the link frame's point at the offset; without an offset
//!   the top of the link's collision geometry above its CoM (or the CoM). Default link: the highest link with
//!   mass whose name contains `head` (else any link so named), else the link whose CoM is highest.

use super::{origin_iso, ImportOptions, Tree};
use crate::error::{Error, Result};
use nalgebra::{Point3, Vector3};

/// A link is on a side when its origin is farther than this from the sagittal plane (|y| > …), m.
const SIDE_OFFSET: f64 = 1e-3;
/// Sole points: collision points within this height of the lowest one, m.
const SOLE_BAND: f64 = 0.005;
/// Shortest heel-to-toe span accepted as a sole, m.
const MIN_SOLE_SPAN: f64 = 0.02;
/// Marker frames count when at least this far below the ankle, m.
const MARKER_BELOW_ANKLE: f64 = 0.01;

/// `--sole HEEL_X,TOE_X,Z`: m, world-aligned, from the ankle (the foot body's joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleOption {
    /// Heel x from the ankle, m.
    pub heel_x: f64,
    /// Toe-tip x from the ankle, m.
    pub toe_x: f64,
    /// Sole z relative to the ankle, m.
    pub z: f64,
}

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

/// The sole of one foot, world coordinates at the reference posture.
pub(crate) struct Sole {
    pub heel_x: f64,
    pub toe_x: f64,
    pub z: f64,
    pub source: String,
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn sole(
    file: &str,
    side: &str,
    geo: &Geometry,
    tree: &Tree,
    foot_links: &[usize],
    toe_links: &[usize],
    ankle: Vector3<f64>,
    opt: Option<SoleOption>,
) -> Result<Sole> {
    let pts: Vec<Vector3<f64>> = foot_links
        .iter()
        .chain(toe_links)
        .flat_map(|&l| geo.points[l].iter().copied())
        .collect();
    if !pts.is_empty() {
        let z = pts.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let bottom: Vec<&Vector3<f64>> = pts.iter().filter(|p| p[2] <= z + SOLE_BAND).collect();
        let span = |v: &[&Vector3<f64>]| {
            (
                v.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
                v.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max),
            )
        };
        let (mut h, mut t) = span(&bottom);
        if t - h < MIN_SOLE_SPAN {
            let all: Vec<&Vector3<f64>> = pts.iter().collect();
            (h, t) = span(&all);
        }
        let shapes: usize = foot_links
            .iter()
            .chain(toe_links)
            .map(|&l| {
                tree.robot.links[l]
                    .collision
                    .iter()
                    .filter(|c| !matches!(c.geometry, urdf_rs::Geometry::Mesh { .. }))
                    .count()
            })
            .sum();
        if t - h >= MIN_SOLE_SPAN {
            return Ok(Sole {
                heel_x: h,
                toe_x: t,
                z,
                source: format!("collision geometry ({shapes} primitive shapes)"),
            });
        }
    }
    // Marker frames: massless links without geometry (sole frames, force sensors) below the ankle.
    let markers: Vec<usize> = foot_links
        .iter()
        .chain(toe_links)
        .copied()
        .filter(|&l| {
            let link = &tree.robot.links[l];
            link.inertial.mass.value == 0.0
                && link.collision.is_empty()
                && tree.pose[l].unwrap().translation.vector[2] < ankle[2] - MARKER_BELOW_ANKLE
        })
        .collect();
    if !markers.is_empty() {
        let pts: Vec<Vector3<f64>> = markers
            .iter()
            .map(|&l| tree.pose[l].unwrap().translation.vector)
            .collect();
        let z = pts.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let xs = pts.iter().filter(|p| p[2] <= z + SOLE_BAND).map(|p| p[0]);
        let (h, t) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        if t - h >= MIN_SOLE_SPAN && opt.is_none() {
            let names: Vec<&str> = markers.iter().map(|&l| tree.link_name(l)).collect();
            return Ok(Sole {
                heel_x: h,
                toe_x: t,
                z,
                source: format!("the frames of massless links {}", names.join(", ")),
            });
        }
    }
    if let Some(s) = opt {
        if !(s.heel_x < s.toe_x && [s.heel_x, s.toe_x, s.z].iter().all(|v| v.is_finite())) {
            return Err(Error::invalid(file, "--sole", "needs HEEL_X < TOE_X, finite, in m"));
        }
        return Ok(Sole {
            heel_x: ankle[0] + s.heel_x,
            toe_x: ankle[0] + s.toe_x,
            z: ankle[2] + s.z,
            source: "--sole".into(),
        });
    }
    let names: Vec<&str> = foot_links.iter().map(|&l| tree.link_name(l)).collect();
    Err(Error::invalid(
        file,
        format!("--{side}-foot"),
        format!(
            "the {side} foot (links {}) has no box, sphere, cylinder or capsule collision geometry spanning 2 cm (meshes are not read); give the sole with --sole HEEL_X,TOE_X,Z (m from the ankle joint, e.g. --sole -0.08,0.15,-0.10)",
            names.join(", ")
        ),
    ))
}

/// The head link, its task point (world, reference posture) and where the point came from.
pub(crate) fn head(
    file: &str,
    tree: &Tree,
    geo: &Geometry,
    opts: &ImportOptions,
) -> Result<(usize, Vector3<f64>, String)> {
    let robot = tree.robot;
    let in_robot = |l: &usize| tree.body_of_link[*l].is_some();
    let z = |l: usize| tree.pose[l].unwrap().translation.vector[2];
    let (link, offset) = match &opts.head {
        Some((name, off)) => (lookup(file, tree, "--head", name)?, *off),
        None => {
            // Prefer links with mass (a head, not a camera or IMU frame on it), then the highest.
            let massive = |l: &usize| robot.links[*l].inertial.mass.value > 0.0;
            let named = |need_mass: bool| {
                (0..robot.links.len())
                    .filter(in_robot)
                    .filter(|l| !need_mass || massive(l))
                    .filter(|&l| robot.links[l].name.to_lowercase().contains("head"))
                    .max_by(|&a, &b| z(a).total_cmp(&z(b)))
            };
            // Without a head link: the link whose CoM is highest.
            let com_z = |l: usize| {
                let inr = &robot.links[l].inertial;
                (tree.pose[l].unwrap() * Point3::from(Vector3::from(inr.origin.xyz.0))).z
            };
            let l = named(true).or_else(|| named(false)).or_else(|| {
                (0..robot.links.len())
                    .filter(in_robot)
                    .filter(massive)
                    .max_by(|&a, &b| com_z(a).total_cmp(&com_z(b)))
            });
            (l.expect("the base link is in the robot"), None)
        }
    };
    let pose = tree.pose[link].unwrap();
    if let Some(o) = offset {
        if !o.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid(
                file,
                "--head",
                "the offset must be three finite numbers x,y,z in m",
            ));
        }
        let p = pose * Point3::new(o[0], o[1], o[2]);
        return Ok((
            link,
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
        Ok((
            link,
            Vector3::new(com[0], com[1], top),
            "the top of its collision geometry above its CoM".into(),
        ))
    } else {
        Ok((link, com, "its CoM".into()))
    }
}
