//! URDF import by exact sagittal reduction: a 3-D humanoid restricted to motion in its sagittal
//! (x–z) plane is a planar model of our kind.
//!
//! **The reduction.** The reference posture has every joint at 0, except the joints locked at a given value. At
//! it, a joint whose axis in the world is ±y (within `tilt_tolerance`) is a *pitch joint* and is kept; every
//! other movable joint is *locked* (at its `--lock` value, default 0) and, like the fixed joints, folded into a
//! fixed transform. The kept joints and the planar base (x, z translation and pitch of the root link) span the
//! motions that keep every pitch axis along ±y, i.e. sagittal motion: with S the columns of the full 3-D
//! model's velocity space that belong to these joints, the reduced model is M_r = Sᵀ M S and
//! h_r = Sᵀ h (gravity lies in the plane), which is exactly what Pinocchio's `buildReducedModel` with a planar
//! base computes, and what our planar model computes from:
//!
//! * one body per kept joint (plus the base), made of every URDF link rigidly attached to the joint's child
//!   through fixed and locked joints;
//! * its mass m = Σ m_k; its CoM c = Σ m_k c_k / m projected on the plane (the lateral coordinate y drops out:
//!   a rotation about y moves the x and z of a point independently of its y);
//! * its rotational inertia about the pitch axis through c, in world orientation:
//!   I_yy = Σ [(R_k I_k R_kᵀ)_yy + m_k ((c_k,x − c_x)² + (c_k,z − c_z)²)], with R_k the world orientation of
//!   link k's inertial frame at the reference posture. With ω = (0, ω, 0) the kinetic energy of a rigid body
//!   is ½ m |v_c|² + ½ I_yy ω², so nothing else of the 3-D tensor enters.
//!
//! Body frames are aligned with the world at the reference posture (our convention) with their origin at the
//! kept joint's point (x, z); a joint whose world axis is −y gets sign −1 (our angle = −URDF angle, limits
//! swapped), so a positive angle still turns +z towards +x. Real URDFs carry axes tilted by ~1e-6 rad from
//! exporting: a tilt up to the tolerance (default 1e-3 rad) is projected away and reported; the reduced model
//! is then exact up to terms of the order of the tilt.
//!
//! **Joint types.** `revolute`, `continuous`: kept if pitch, else locked (a continuous joint kept gets limits
//! ±2π). `prismatic`: locked. `fixed`: folded. `floating` or `planar`: accepted only between a massless root
//! link (e.g. `world`) and the robot, where it is dropped (our planar base replaces it); anywhere else an error
//! naming the joint. `mimic`: locked at multiplier·value + offset of its master, which must be locked too (a
//! mimic of a kept joint would couple two of our joints: an error naming both).
//!
//! **Feet and head** are in [`feet`].

mod feet;

use super::spec::*;
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

pub use feet::SoleOption;

/// Options of `posture-opt import urdf`.
#[derive(Clone, Debug)]
pub struct ImportOptions {
    /// Joints locked at a value (rad, or m for prismatic), whatever their axis.
    pub locks: Vec<(String, f64)>,
    /// Head link and an optional offset `[x, y, z]` in the link's frame, m (default: the top of its collision
    /// geometry, else its CoM). Default link: the highest link whose name contains `head`.
    pub head: Option<(String, Option<[f64; 3]>)>,
    /// Foot links (default: the lowest link left (y > 0) and right of the base).
    pub left_foot: Option<String>,
    pub right_foot: Option<String>,
    /// Sole of both feet where the collision geometry gives none.
    pub sole: Option<SoleOption>,
    /// Largest accepted angle between a kept joint's axis and ±y, rad. Default 1e-3.
    pub tilt_tolerance: f64,
    /// Model name (default: the URDF's robot name).
    pub name: Option<String>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            locks: Vec::new(),
            head: None,
            left_foot: None,
            right_foot: None,
            sole: None,
            tilt_tolerance: 1e-3,
            name: None,
        }
    }
}

/// An imported model and a human-readable account of the reduction.
#[derive(Clone, Debug)]
pub struct Imported {
    pub spec: ModelSpec,
    /// Lines for the terminal: kept and locked joints, merged bodies, feet, head.
    pub report: Vec<String>,
}

/// Reads and reduces a URDF file. `file` is used in messages and recorded in the model.
pub fn import_urdf(path: &Path, opts: &ImportOptions) -> Result<Imported> {
    let text = crate::error::read_file(path)?;
    import_urdf_str(&path.display().to_string(), &text, opts)
}

/// Link-tree view of a parsed URDF with the reference-posture poses.
pub(crate) struct Tree<'a> {
    pub robot: &'a urdf_rs::Robot,
    pub link_index: HashMap<&'a str, usize>,
    /// World pose of every link frame at the reference posture (identity for the base link).
    pub pose: Vec<Option<Isometry3<f64>>>,
    /// Kept body of every link (index into the body list), `None` outside the robot.
    pub body_of_link: Vec<Option<usize>>,
}

impl Tree<'_> {
    pub fn link_name(&self, l: usize) -> &str {
        &self.robot.links[l].name
    }
}

/// One of our bodies during the import.
struct Body {
    name: String,
    /// Kept joint that moves it (`None` for the base).
    joint: Option<usize>,
    parent: Option<usize>,
    /// Body frame origin in the world at the reference posture (3-D; only x, z are used).
    origin: Vector3<f64>,
    links: Vec<usize>,
    mass: f64,
    com: Vector3<f64>,
    inertia_yy: f64,
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Role {
    Fixed,
    Kept {
        sign: f64,
        tilt: f64,
    },
    Locked,
    /// The dropped floating/planar joint from a massless root.
    Dropped,
}

fn parse_err(file: &str, msg: String) -> Error {
    Error::Parse {
        file: file.to_string(),
        field: "urdf".into(),
        message: msg,
    }
}

/// Reduces URDF text (see the module docs).
pub fn import_urdf_str(file: &str, text: &str, opts: &ImportOptions) -> Result<Imported> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| parse_err(file, format!("not a readable URDF: {e}")))?;
    let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
    if !(opts.tilt_tolerance.is_finite() && opts.tilt_tolerance >= 0.0 && opts.tilt_tolerance < 0.5) {
        return Err(bad(
            "--tilt-tolerance",
            format!("must be in [0, 0.5) rad (got {})", opts.tilt_tolerance),
        ));
    }
    // --- The link tree ---------------------------------------------------------------------------------------
    let nl = robot.links.len();
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), k).is_some() {
            return Err(bad(&format!("link {}", l.name), "duplicate link name".into()));
        }
    }
    let mut children = vec![Vec::new(); nl];
    let mut parent_joint: Vec<Option<usize>> = vec![None; nl];
    let mut joint_index: HashMap<&str, usize> = HashMap::new();
    for (k, j) in robot.joints.iter().enumerate() {
        let field = format!("joint {}", j.name);
        if joint_index.insert(j.name.as_str(), k).is_some() {
            return Err(bad(&field, "duplicate joint name".into()));
        }
        let p = *link_index
            .get(j.parent.link.as_str())
            .ok_or_else(|| bad(&field, format!("unknown parent link {:?}", j.parent.link)))?;
        let c = *link_index
            .get(j.child.link.as_str())
            .ok_or_else(|| bad(&field, format!("unknown child link {:?}", j.child.link)))?;
        if let Some(prev) = parent_joint[c] {
            return Err(bad(
                &field,
                format!(
                    "link {:?} is already the child of joint {:?}; a URDF is a tree",
                    j.child.link, robot.joints[prev].name
                ),
            ));
        }
        parent_joint[c] = Some(k);
        children[p].push(k);
    }
    let roots: Vec<usize> = (0..nl).filter(|&l| parent_joint[l].is_none()).collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots.iter().map(|&l| robot.links[l].name.as_str()).collect();
        return Err(bad(
            "links",
            format!(
                "a URDF has exactly one root link; found {}: {}",
                roots.len(),
                names.join(", ")
            ),
        ));
    }
    let root = roots[0];
    // A massless root (`world`) attached by a floating, planar or fixed joint is dropped: our planar base
    // replaces it.
    let mut role: Vec<Role> = vec![Role::Locked; robot.joints.len()];
    let mut base = root;
    if robot.links[root].inertial.mass.value == 0.0 && children[root].len() == 1 {
        let j = children[root][0];
        let jt = &robot.joints[j].joint_type;
        let world_fixed = *jt == urdf_rs::JointType::Fixed && robot.links[root].name == "world";
        if matches!(jt, urdf_rs::JointType::Floating | urdf_rs::JointType::Planar) || world_fixed {
            role[j] = Role::Dropped;
            base = link_index[robot.joints[j].child.link.as_str()];
        }
    }
    // --- Reference values: locks, mimic ---------------------------------------------------------------------
    let mut value = vec![0.0; robot.joints.len()];
    let mut locked_by_user = vec![false; robot.joints.len()];
    for (name, v) in &opts.locks {
        let field = format!("--lock {name}={v}");
        let &k = joint_index.get(name.as_str()).ok_or_else(|| {
            bad(
                &field,
                format!(
                    "no joint {name:?} in the URDF; movable joints: {}",
                    movable_list(&robot)
                ),
            )
        })?;
        if !v.is_finite() {
            return Err(bad(&field, "the value must be finite".into()));
        }
        let j = &robot.joints[k];
        if !is_one_dof(&j.joint_type) {
            return Err(bad(
                &field,
                format!(
                    "joint {name:?} is {:?}; only revolute, continuous and prismatic joints can be locked",
                    j.joint_type
                ),
            ));
        }
        if let Some(m) = &j.mimic {
            return Err(bad(
                &field,
                format!("joint {name:?} mimics {:?}; lock {:?} instead", m.joint, m.joint),
            ));
        }
        value[k] = *v;
        locked_by_user[k] = true;
    }
    for k in 0..robot.joints.len() {
        value[k] = mimic_value(&robot, &joint_index, &value, k, 0)
            .map_err(|m| bad(&format!("joint {}", robot.joints[k].name), m))?;
    }
    // --- Poses at the reference posture; joint roles ---------------------------------------------------------
    let mut pose: Vec<Option<Isometry3<f64>>> = vec![None; nl];
    pose[base] = Some(Isometry3::identity());
    let mut order: Vec<usize> = Vec::new(); // joints in depth-first order from the base, children in file order
    dfs(base, &children, &robot, &link_index, &mut order);
    let mut axis_world: Vec<Option<Vector3<f64>>> = vec![None; robot.joints.len()];
    for &k in &order {
        let j = &robot.joints[k];
        let p = link_index[j.parent.link.as_str()];
        let c = link_index[j.child.link.as_str()];
        let tp = pose[p].expect("parent posed first");
        let frame = tp * origin_iso(&j.origin);
        let axis = Vector3::from(j.axis.xyz.0);
        let field = format!("joint {}", j.name);
        let motion = match j.joint_type {
            urdf_rs::JointType::Fixed => Isometry3::identity(),
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic => {
                let n = axis.norm();
                if !(n.is_finite() && n > 1e-12) {
                    return Err(bad(&field, format!("axis {:?} has no direction", j.axis.xyz.0)));
                }
                let a = axis / n;
                axis_world[k] = Some(frame.rotation * a);
                if j.joint_type == urdf_rs::JointType::Prismatic {
                    Isometry3::from_parts(Translation3::from(a * value[k]), UnitQuaternion::identity())
                } else {
                    Isometry3::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&Unit::new_unchecked(a), value[k]),
                    )
                }
            }
            urdf_rs::JointType::Floating | urdf_rs::JointType::Planar | urdf_rs::JointType::Spherical => {
                return Err(bad(
                    &field,
                    format!(
                        "is a {:?} joint between {:?} and {:?}; a sagittal model accepts floating/planar joints only from a massless root link (where the planar base replaces them); lock it out of the URDF or make it fixed",
                        j.joint_type, j.parent.link, j.child.link
                    ),
                ))
            }
        };
        pose[c] = Some(frame * motion);
    }
    // Roles.
    let mut max_tilt: f64 = 0.0;
    for &k in &order {
        let j = &robot.joints[k];
        role[k] = match j.joint_type {
            urdf_rs::JointType::Fixed => Role::Fixed,
            urdf_rs::JointType::Prismatic => Role::Locked,
            _ if locked_by_user[k] || j.mimic.is_some() => Role::Locked,
            _ => {
                let a = axis_world[k].expect("axis of a revolute joint");
                let tilt = a[1].abs().min(1.0).acos();
                if tilt <= opts.tilt_tolerance {
                    max_tilt = max_tilt.max(tilt);
                    Role::Kept {
                        sign: a[1].signum(),
                        tilt,
                    }
                } else {
                    Role::Locked
                }
            }
        };
    }
    // A mimic joint whose master is kept would couple two of our joints.
    for &k in &order {
        let j = &robot.joints[k];
        if let Some(m) = &j.mimic {
            if let Some(&mk) = joint_index.get(m.joint.as_str()) {
                if matches!(role[mk], Role::Kept { .. }) {
                    return Err(bad(
                        &format!("joint {}", j.name),
                        format!(
                            "mimics {:?}, which is a kept pitch joint; a sagittal model has no coupled joints: lock {:?} (--lock {}=VALUE)",
                            m.joint, m.joint, m.joint
                        ),
                    ));
                }
            }
        }
    }
    // --- Bodies -----------------------------------------------------------------------------------------------
    let mut bodies: Vec<Body> = vec![Body {
        name: robot.links[base].name.clone(),
        joint: None,
        parent: None,
        origin: Vector3::zeros(),
        links: Vec::new(),
        mass: 0.0,
        com: Vector3::zeros(),
        inertia_yy: 0.0,
    }];
    let mut body_of_link: Vec<Option<usize>> = vec![None; nl];
    body_of_link[base] = Some(0);
    for &k in &order {
        let j = &robot.joints[k];
        let p = link_index[j.parent.link.as_str()];
        let c = link_index[j.child.link.as_str()];
        let pb = body_of_link[p].expect("parent assigned first");
        body_of_link[c] = Some(if let Role::Kept { .. } = role[k] {
            let frame = pose[p].unwrap() * origin_iso(&j.origin);
            bodies.push(Body {
                name: j.child.link.clone(),
                joint: Some(k),
                parent: Some(pb),
                origin: frame.translation.vector,
                links: Vec::new(),
                mass: 0.0,
                com: Vector3::zeros(),
                inertia_yy: 0.0,
            });
            bodies.len() - 1
        } else {
            pb
        });
    }
    for l in 0..nl {
        if let Some(b) = body_of_link[l] {
            bodies[b].links.push(l);
        }
    }
    // Mass properties: merged rigid bodies, I_yy about the merged CoM in world orientation.
    for b in &mut bodies {
        let mut m = 0.0;
        let mut mc = Vector3::zeros();
        for &l in &b.links {
            let inr = &robot.links[l].inertial;
            let ml = inr.mass.value;
            if !(ml.is_finite() && ml >= 0.0) {
                return Err(bad(
                    &format!("link {}", robot.links[l].name),
                    format!("mass must be finite and ≥ 0 (got {ml})"),
                ));
            }
            let c = pose[l].unwrap() * Point3::from(Vector3::from(inr.origin.xyz.0));
            m += ml;
            mc += ml * c.coords;
        }
        b.mass = m;
        b.com = if m > 0.0 { mc / m } else { b.origin };
        let mut iyy = 0.0;
        for &l in &b.links {
            let inr = &robot.links[l].inertial;
            let ml = inr.mass.value;
            let iso = pose[l].unwrap() * origin_iso(&inr.origin);
            let i = &inr.inertia;
            let local = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
            let r = iso.rotation.to_rotation_matrix();
            let world = r.matrix() * local * r.matrix().transpose();
            let d = iso.translation.vector - b.com;
            iyy += world[(1, 1)] + ml * (d[0] * d[0] + d[2] * d[2]);
        }
        b.inertia_yy = iyy;
    }
    for b in &bodies {
        let links: Vec<&str> = b.links.iter().map(|&l| robot.links[l].name.as_str()).collect();
        let what = match b.joint {
            Some(k) => format!("moved by joint {:?}", robot.joints[k].name),
            None => "the floating base".to_string(),
        };
        if !(b.mass.is_finite() && b.mass > 0.0) {
            let fix = match b.joint {
                Some(k) => format!(
                    "; lock joint {:?} (--lock {}=0) or give one of its links an <inertial>",
                    robot.joints[k].name, robot.joints[k].name
                ),
                None => String::new(),
            };
            return Err(bad(
                &format!("link {}", b.name),
                format!(
                    "body {:?} ({what}; links {}) has no mass{fix}",
                    b.name,
                    links.join(", ")
                ),
            ));
        }
        if !(b.inertia_yy.is_finite() && b.inertia_yy > 0.0) {
            return Err(bad(
                &format!("link {}", b.name),
                format!(
                    "body {:?} ({what}) has no rotational inertia about the pitch axis (I_yy = {})",
                    b.name, b.inertia_yy
                ),
            ));
        }
    }
    let tree = Tree {
        robot: &robot,
        link_index,
        pose,
        body_of_link,
    };
    // --- Feet and head ----------------------------------------------------------------------------------------
    let kept_children =
        |b: usize| -> Vec<usize> { (0..bodies.len()).filter(|&c| bodies[c].parent == Some(b)).collect() };
    let geo = feet::Geometry::new(&tree);
    let foot_links = feet::find_feet(file, &tree, opts)?;
    let mut points: Vec<PointSpec> = Vec::new();
    let mut report_feet = Vec::new();
    let mut foot_specs: Vec<FootSpec> = Vec::new();
    let mut tips: HashMap<usize, Vector3<f64>> = HashMap::new();
    let mut foot_bodies = Vec::new();
    let link_names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let unique = |want: String, taken: &[&str]| -> String {
        let mut n = want.clone();
        let mut k = 1;
        while taken.contains(&n.as_str()) || robot.joints.iter().any(|j| j.name == n) {
            n = format!("{want}_{k}");
            k += 1;
        }
        n
    };
    for (side, link) in [("right", foot_links[0]), ("left", foot_links[1])] {
        let fb = tree.body_of_link[link].expect("foot inside the robot");
        if fb == 0 {
            return Err(bad(
                &format!("--{side}-foot"),
                format!(
                    "link {:?} is part of the base body; a foot needs a pitch joint (ankle) above it",
                    robot.links[link].name
                ),
            ));
        }
        foot_bodies.push(fb);
        let kc = kept_children(fb);
        let toe = if kc.len() == 1 { Some(kc[0]) } else { None };
        let foot_links_all: Vec<usize> = bodies[fb].links.clone();
        let toe_links: Vec<usize> = toe.map(|t| subtree_links(&bodies, t)).unwrap_or_default();
        let sole = feet::sole(
            file,
            side,
            &geo,
            &tree,
            &foot_links_all,
            &toe_links,
            bodies[fb].origin,
            opts.sole,
        )?;
        let o = bodies[fb].origin;
        let heel_name = unique(format!("{side}_heel"), &link_names);
        let ball_name = unique(format!("{side}_ball"), &link_names);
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
                let bx = sole.heel_x + 0.7 * (toe_x - sole.heel_x);
                ([bx - o[0], sole.z - o[2]], format!("{}_tip", bodies[fb].name), None)
            }
        };
        points.push(PointSpec {
            name: heel_name.clone(),
            body: bodies[fb].name.clone(),
            position: heel,
        });
        points.push(PointSpec {
            name: ball_name.clone(),
            body: bodies[fb].name.clone(),
            position: ball,
        });
        report_feet.push(format!(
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
        foot_specs.push(FootSpec {
            foot: bodies[fb].name.clone(),
            toe: toe_body_name,
            heel: heel_name,
            ball: ball_name,
            toe_tip: toe_tip_name,
        });
    }
    if foot_bodies[0] == foot_bodies[1] {
        return Err(bad(
            "--left-foot",
            format!(
                "both feet are in body {:?}; name the foot links with --left-foot and --right-foot",
                bodies[foot_bodies[0]].name
            ),
        ));
    }
    let (head_link, head_world, head_source) = feet::head(file, &tree, &geo, opts)?;
    let head_body = tree.body_of_link[head_link].expect("head inside the robot");
    tips.insert(head_body, head_world);
    // --- Tips: the child joint towards the head, else the heaviest child, else twice the CoM ------------------
    let on_head_path: Vec<bool> = {
        let mut v = vec![false; bodies.len()];
        let mut b = Some(head_body);
        while let Some(x) = b {
            v[x] = true;
            b = bodies[x].parent;
        }
        v
    };
    let subtree_mass = |b: usize| -> f64 { subtree_bodies(&bodies, b).iter().map(|&x| bodies[x].mass).sum() };
    let mut tip_local: Vec<[f64; 2]> = Vec::with_capacity(bodies.len());
    for b in 0..bodies.len() {
        let o = bodies[b].origin;
        let t = if let Some(t) = tips.get(&b) {
            *t
        } else {
            let kc = kept_children(b);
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
    // --- The spec ---------------------------------------------------------------------------------------------
    let mut assumptions = vec![
        format!(
            "Sagittal reduction of URDF robot {:?} ({file}) at the reference posture (every joint 0 except the locked values): joints whose axis is ±y within {:.1e} rad kept as pitch joints, every other joint locked and folded (M_r = Sᵀ M S).",
            robot.name, opts.tilt_tolerance
        ),
        "Body frames are aligned with the world at the reference posture with their origin at the joint; CoM projected on the sagittal plane; inertia = I_yy about the merged CoM in world orientation.".to_string(),
        "A kept joint whose URDF axis is −y has sign −1: our angle = −(URDF angle), limits swapped (see `import.joints`).".to_string(),
    ];
    let mut report = Vec::new();
    report.push(format!(
        "URDF robot {:?}: {} links, {} joints; base link {:?}",
        robot.name,
        nl,
        robot.joints.len(),
        robot.links[base].name
    ));
    let mut joints: Vec<JointSpec> = Vec::new();
    let mut imported_joints = Vec::new();
    let mut locked = Vec::new();
    for &k in &order {
        let j = &robot.joints[k];
        match role[k] {
            Role::Kept { sign, tilt } => {
                let b = tree.body_of_link[link_index_of(&tree, &j.child.link)].unwrap();
                let pb = bodies[b].parent.unwrap();
                let o = bodies[b].origin - bodies[pb].origin;
                let (mut lo, mut hi) = (j.limit.lower, j.limit.upper);
                let continuous =
                    j.joint_type == urdf_rs::JointType::Continuous || !(lo.is_finite() && hi.is_finite()) || lo >= hi;
                if continuous {
                    lo = -2.0 * std::f64::consts::PI;
                    hi = 2.0 * std::f64::consts::PI;
                    assumptions.push(format!(
                        "Joint {} has no position limits in the URDF; ±2π rad used.",
                        j.name
                    ));
                }
                if sign < 0.0 {
                    (lo, hi) = (-hi, -lo);
                }
                let mut effort = j.limit.effort;
                if !(effort.is_finite() && effort > 0.0) {
                    effort = 1000.0;
                    assumptions.push(format!(
                        "Joint {} has no effort limit in the URDF; 1000 N·m used.",
                        j.name
                    ));
                }
                let damping = j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0).max(0.0);
                joints.push(JointSpec {
                    name: j.name.clone(),
                    kind: JointType::Revolute,
                    parent: bodies[pb].name.clone(),
                    child: bodies[b].name.clone(),
                    origin: [o[0], o[2]],
                    axis: None,
                    paper_number: None,
                    damping,
                    lower: lo,
                    upper: hi,
                    effort,
                });
                imported_joints.push(ImportedJoint {
                    name: j.name.clone(),
                    sign,
                    tilt,
                });
                report.push(format!(
                    "  kept   {:<28} {} → {}  sign {:+}  tilt {:.2e} rad  limits [{:.3}, {:.3}] rad  effort {} N·m",
                    j.name, bodies[pb].name, bodies[b].name, sign as i32, tilt, lo, hi, effort
                ));
            }
            Role::Locked => {
                let reason = if locked_by_user[k] {
                    "--lock".to_string()
                } else if let Some(m) = &j.mimic {
                    format!(
                        "mimics {} (multiplier {}, offset {})",
                        m.joint,
                        m.multiplier.unwrap_or(1.0),
                        m.offset.unwrap_or(0.0)
                    )
                } else if j.joint_type == urdf_rs::JointType::Prismatic {
                    "prismatic".to_string()
                } else {
                    let a = axis_world[k].unwrap();
                    format!(
                        "not a pitch axis (world axis [{:.3}, {:.3}, {:.3}], tilt {:.3} rad)",
                        a[0],
                        a[1],
                        a[2],
                        a[1].abs().min(1.0).acos()
                    )
                };
                report.push(format!("  locked {:<28} at {:<8} ({reason})", j.name, value[k]));
                locked.push(LockedJoint {
                    name: j.name.clone(),
                    value: value[k],
                    reason,
                });
            }
            Role::Dropped | Role::Fixed => {}
        }
    }
    if let Some(k) = (0..robot.joints.len()).find(|&k| role[k] == Role::Dropped) {
        report.push(format!(
            "  dropped {} ({:?} from the massless root {:?}; the planar base replaces it)",
            robot.joints[k].name, robot.joints[k].joint_type, robot.links[root].name
        ));
    }
    let mut body_specs = Vec::new();
    let mut merged = Vec::new();
    for (b, body) in bodies.iter().enumerate() {
        let o = body.origin;
        let tip = tip_local[b];
        body_specs.push(BodySpec {
            name: body.name.clone(),
            length: (tip[0] * tip[0] + tip[1] * tip[1]).sqrt().max(1e-3),
            mass: body.mass,
            com: [body.com[0] - o[0], body.com[2] - o[2]],
            inertia: body.inertia_yy,
            tip,
            note: String::new(),
        });
        let links: Vec<String> = body.links.iter().map(|&l| robot.links[l].name.clone()).collect();
        report.push(format!(
            "  body {:<24} {:>8.3} kg  I_yy {:.5} kg·m²  links: {}",
            body.name,
            body.mass,
            body.inertia_yy,
            links.join(", ")
        ));
        merged.push(MergedBody {
            body: body.name.clone(),
            links,
        });
    }
    report.extend(report_feet);
    report.push(format!(
        "head: link {} in body {}, task point {head_source}",
        robot.links[head_link].name, bodies[head_body].name
    ));
    if max_tilt > 0.0 {
        report.push(format!(
            "largest kept-axis tilt {max_tilt:.2e} rad (projected onto ±y; the reduction is exact up to terms of this order)"
        ));
        assumptions.push(format!(
            "Kept joint axes tilted from ±y by up to {max_tilt:.2e} rad in the URDF were projected onto ±y."
        ));
    }
    let name = opts.name.clone().unwrap_or_else(|| robot.name.clone());
    let head_point = format!("{}_tip", bodies[head_body].name);
    let spec = ModelSpec {
        schema: None,
        name,
        description: format!(
            "Sagittal model of the URDF robot {:?} ({file}), imported by `posture-opt import urdf`: {} pitch joints kept, {} joints locked.",
            robot.name,
            joints.len(),
            locked.len()
        ),
        assumptions,
        gravity: 9.81,
        base: BaseSpec {
            kind: BaseKind::Floating,
            body: Some(bodies[0].name.clone()),
        },
        bodies: body_specs,
        joints,
        points,
        feet: Some(FeetSpec {
            right: foot_specs[0].clone(),
            left: foot_specs[1].clone(),
        }),
        head: Some(HeadSpec {
            body: bodies[head_body].name.clone(),
            point: head_point,
        }),
        import: Some(ImportSpec {
            format: "urdf".into(),
            file: file.to_string(),
            robot: robot.name.clone(),
            base_link: robot.links[base].name.clone(),
            max_tilt,
            tilt_tolerance: opts.tilt_tolerance,
            joints: imported_joints,
            locked,
            bodies: merged,
        }),
    };
    // The result must be a valid model.
    let model = super::Model::from_spec(file, spec.clone())?;
    report.push(format!(
        "model {:?}: {} dof ({} actuated), {:.3} kg, standing height {:.3} m",
        spec.name,
        model.nv,
        model.n_actuated(),
        model.total_mass(),
        model.standing_height()
    ));
    Ok(Imported { spec, report })
}

fn link_index_of(tree: &Tree, name: &str) -> usize {
    tree.link_index[name]
}

fn dfs(
    l: usize,
    children: &[Vec<usize>],
    robot: &urdf_rs::Robot,
    link_index: &HashMap<&str, usize>,
    out: &mut Vec<usize>,
) {
    for &j in &children[l] {
        out.push(j);
        dfs(
            link_index[robot.joints[j].child.link.as_str()],
            children,
            robot,
            link_index,
            out,
        );
    }
}

fn subtree_bodies(bodies: &[Body], b: usize) -> Vec<usize> {
    let mut out = vec![b];
    let mut k = 0;
    while k < out.len() {
        let x = out[k];
        out.extend((0..bodies.len()).filter(|&c| bodies[c].parent == Some(x)));
        k += 1;
    }
    out
}

fn subtree_links(bodies: &[Body], b: usize) -> Vec<usize> {
    subtree_bodies(bodies, b)
        .iter()
        .flat_map(|&x| bodies[x].links.clone())
        .collect()
}

fn is_one_dof(t: &urdf_rs::JointType) -> bool {
    matches!(
        t,
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic
    )
}

fn movable_list(robot: &urdf_rs::Robot) -> String {
    let v: Vec<&str> = robot
        .joints
        .iter()
        .filter(|j| is_one_dof(&j.joint_type))
        .map(|j| j.name.as_str())
        .collect();
    v.join(", ")
}

/// Reference value of joint k: its lock, or for a mimic joint multiplier·(master's value) + offset.
fn mimic_value(
    robot: &urdf_rs::Robot,
    idx: &HashMap<&str, usize>,
    value: &[f64],
    k: usize,
    depth: usize,
) -> std::result::Result<f64, String> {
    let j = &robot.joints[k];
    let Some(m) = &j.mimic else {
        return Ok(value[k]);
    };
    if depth > robot.joints.len() {
        return Err("mimic joints form a cycle".into());
    }
    let &mk = idx
        .get(m.joint.as_str())
        .ok_or_else(|| format!("mimics unknown joint {:?}", m.joint))?;
    let mv = mimic_value(robot, idx, value, mk, depth + 1)?;
    Ok(m.multiplier.unwrap_or(1.0) * mv + m.offset.unwrap_or(0.0))
}

pub(crate) fn origin_iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [r, pi, y] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(p.xyz.0)),
        UnitQuaternion::from_euler_angles(r, pi, y),
    )
}
