//! The URDF's link tree at the reference posture: links and joints indexed, the dropped root joint, the
//! reference value of every joint (locks, mimics), world poses, and each joint's role (kept pitch joint,
//! locked, fixed).

use super::ImportOptions;
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// Shortest URDF joint axis accepted as a direction (the axis is normalised), in the URDF's length units.
const MIN_AXIS_NORM: f64 = 1e-12;

/// What becomes of a URDF joint.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) enum Role {
    /// A fixed joint, folded into its parent's body.
    Fixed,
    /// A pitch joint kept as one of our joints: our angle = `sign` × the URDF angle; `tilt` (rad) is the angle
    /// between its world axis and ±y.
    Kept { sign: f64, tilt: f64 },
    /// A movable joint held at its reference value and folded.
    Locked,
    /// The dropped floating/planar joint from a massless root.
    Dropped,
}

/// Link-tree view of a parsed URDF with the reference-posture poses.
pub(crate) struct Tree<'a> {
    /// The parsed URDF.
    pub robot: &'a urdf_rs::Robot,
    /// Link index by name.
    pub link_index: HashMap<&'a str, usize>,
    /// Joint index by name.
    pub joint_index: HashMap<&'a str, usize>,
    /// Child joints of every link, in file order.
    pub children: Vec<Vec<usize>>,
    /// The URDF's root link.
    pub root: usize,
    /// The link that becomes our floating base body (the root, or its child when the root joint is dropped).
    pub base: usize,
    /// Reference value of every joint (rad, or m for prismatic): its `--lock` value or mimic value, else 0.
    pub value: Vec<f64>,
    /// Locked by `--lock`.
    pub locked_by_user: Vec<bool>,
    /// Joints below the base in depth-first order, children in file order.
    pub order: Vec<usize>,
    /// World axis of every one-dof joint at the reference posture (unit).
    pub axis_world: Vec<Option<Vector3<f64>>>,
    /// Role of every joint.
    pub role: Vec<Role>,
    /// Largest tilt of a kept joint's axis from ±y, rad.
    pub max_tilt: f64,
    /// World pose of every link frame at the reference posture (`rotation` for the base link).
    pub pose: Vec<Option<Isometry3<f64>>>,
    /// Kept body of every link (index into the body list), `None` outside the robot (filled by the bodies step).
    pub body_of_link: Vec<Option<usize>>,
    /// World ← URDF root frame (the robot's forward and up turned to +x and +z; identity by URDF's convention).
    pub rotation: Rotation3<f64>,
}

impl<'a> Tree<'a> {
    /// Indexes `robot`, evaluates the reference posture with the root frame as the world and assigns the joint
    /// roles (see the module docs); [`Tree::turn`] turns it to the robot's orientation.
    pub fn new(file: &str, robot: &'a urdf_rs::Robot, opts: &ImportOptions) -> Result<Tree<'a>> {
        let mut t = index_links(file, robot)?;
        t.drop_root_joint();
        t.reference_values(file, opts)?;
        dfs(t.base, &t.children, robot, &t.link_index, &mut t.order);
        t.pose_links(file)?;
        t.assign_roles(opts);
        t.check_mimics(file)?;
        Ok(t)
    }

    /// The same tree in the world `rotation · root frame` (poses, axes, roles), e.g. a robot whose root x points
    /// backward turned by π about z.
    pub fn turn(&mut self, file: &str, rotation: Rotation3<f64>, opts: &ImportOptions) -> Result<()> {
        self.rotation = rotation;
        self.max_tilt = 0.0;
        self.pose_links(file)?;
        self.assign_roles(opts);
        self.check_mimics(file)
    }

    /// Name of link `l`.
    pub fn link_name(&self, l: usize) -> &str {
        &self.robot.links[l].name
    }

    /// A massless root (`world`) attached by a floating, planar or fixed joint is dropped: our planar base
    /// replaces it.
    fn drop_root_joint(&mut self) {
        let (robot, root) = (self.robot, self.root);
        if robot.links[root].inertial.mass.value == 0.0 && self.children[root].len() == 1 {
            let j = self.children[root][0];
            let jt = &robot.joints[j].joint_type;
            let world_fixed = *jt == urdf_rs::JointType::Fixed && robot.links[root].name == "world";
            if matches!(jt, urdf_rs::JointType::Floating | urdf_rs::JointType::Planar) || world_fixed {
                self.role[j] = Role::Dropped;
                self.base = self.link_index[robot.joints[j].child.link.as_str()];
            }
        }
    }

    /// Locks (`--lock`) and mimic values.
    fn reference_values(&mut self, file: &str, opts: &ImportOptions) -> Result<()> {
        let robot = self.robot;
        let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
        for (name, v) in &opts.locks {
            let field = format!("--lock {name}={v}");
            let &k = self.joint_index.get(name.as_str()).ok_or_else(|| {
                bad(
                    &field,
                    format!("no joint {name:?} in the URDF; movable joints: {}", movable_list(robot)),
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
            self.value[k] = *v;
            self.locked_by_user[k] = true;
        }
        for k in 0..robot.joints.len() {
            self.value[k] = mimic_value(robot, &self.joint_index, &self.value, k, 0)
                .map_err(|m| bad(&format!("joint {}", robot.joints[k].name), m))?;
        }
        Ok(())
    }

    /// World poses of the links below the base and world axes of the one-dof joints, at the reference values, the
    /// base link turned by `rotation`.
    fn pose_links(&mut self, file: &str) -> Result<()> {
        let robot = self.robot;
        let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
        self.pose[self.base] = Some(Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_rotation_matrix(&self.rotation),
        ));
        for &k in &self.order {
            let j = &robot.joints[k];
            let p = self.link_index[j.parent.link.as_str()];
            let c = self.link_index[j.child.link.as_str()];
            let tp = self.pose[p].expect("parent posed first");
            let frame = tp * origin_iso(&j.origin);
            let axis = Vector3::from(j.axis.xyz.0);
            let field = format!("joint {}", j.name);
            let motion = match j.joint_type {
                urdf_rs::JointType::Fixed => Isometry3::identity(),
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic => {
                    let n = axis.norm();
                    if !(n.is_finite() && n > MIN_AXIS_NORM) {
                        return Err(bad(&field, format!("axis {:?} has no direction", j.axis.xyz.0)));
                    }
                    let a = axis / n;
                    self.axis_world[k] = Some(frame.rotation * a);
                    if j.joint_type == urdf_rs::JointType::Prismatic {
                        Isometry3::from_parts(Translation3::from(a * self.value[k]), UnitQuaternion::identity())
                    } else {
                        Isometry3::from_parts(
                            Translation3::identity(),
                            UnitQuaternion::from_axis_angle(&Unit::new_unchecked(a), self.value[k]),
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
            self.pose[c] = Some(frame * motion);
        }
        Ok(())
    }

    /// Kept (a revolute joint whose world axis is ±y within the tolerance, not locked or mimicking), locked or
    /// fixed; records the largest kept tilt.
    fn assign_roles(&mut self, opts: &ImportOptions) {
        for &k in &self.order {
            let j = &self.robot.joints[k];
            self.role[k] = match j.joint_type {
                urdf_rs::JointType::Fixed => Role::Fixed,
                urdf_rs::JointType::Prismatic => Role::Locked,
                _ if self.locked_by_user[k] || j.mimic.is_some() => Role::Locked,
                _ => {
                    let a = self.axis_world[k].expect("axis of a revolute joint");
                    let tilt = a[1].abs().min(1.0).acos();
                    if tilt <= opts.tilt_tolerance {
                        self.max_tilt = self.max_tilt.max(tilt);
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
    }

    /// A mimic joint whose master is kept would couple two of our joints.
    fn check_mimics(&self, file: &str) -> Result<()> {
        for &k in &self.order {
            let j = &self.robot.joints[k];
            if let Some(m) = &j.mimic {
                if let Some(&mk) = self.joint_index.get(m.joint.as_str()) {
                    if matches!(self.role[mk], Role::Kept { .. }) {
                        return Err(Error::invalid(
                            file,
                            format!("joint {}", j.name),
                            format!(
                                "mimics {:?}, which is a kept pitch joint; a sagittal model has no coupled joints: lock {:?} (--lock {}=VALUE)",
                                m.joint, m.joint, m.joint
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// Links and joints indexed by name (unique), each link at most one parent joint, exactly one root link.
fn index_links<'a>(file: &str, robot: &'a urdf_rs::Robot) -> Result<Tree<'a>> {
    let bad = |field: &str, msg: String| Error::invalid(file, field, msg);
    let nl = robot.links.len();
    let nj = robot.joints.len();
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
    Ok(Tree {
        robot,
        link_index,
        joint_index,
        children,
        root: roots[0],
        base: roots[0],
        value: vec![0.0; nj],
        locked_by_user: vec![false; nj],
        order: Vec::new(),
        axis_world: vec![None; nj],
        role: vec![Role::Locked; nj],
        max_tilt: 0.0,
        pose: vec![None; nl],
        body_of_link: vec![None; nl],
        rotation: Rotation3::identity(),
    })
}

/// Appends the joints below link `l` in depth-first order, children in file order (with an explicit stack: the
/// depth of a URDF's tree is the input's).
fn dfs(
    l: usize,
    children: &[Vec<usize>],
    robot: &urdf_rs::Robot,
    link_index: &HashMap<&str, usize>,
    out: &mut Vec<usize>,
) {
    let mut stack: Vec<usize> = children[l].iter().rev().copied().collect();
    while let Some(j) = stack.pop() {
        out.push(j);
        let c = link_index[robot.joints[j].child.link.as_str()];
        stack.extend(children[c].iter().rev());
    }
}

/// Revolute, continuous or prismatic.
fn is_one_dof(t: &urdf_rs::JointType) -> bool {
    matches!(
        t,
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic
    )
}

/// Names of the one-dof joints, comma-separated.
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
    // Follows the chain of masters (iteratively: its length is the input's), then applies the maps back.
    let mut maps = Vec::new();
    let mut k = k;
    while let Some(m) = &robot.joints[k].mimic {
        if depth + maps.len() > robot.joints.len() {
            return Err("mimic joints form a cycle".into());
        }
        maps.push((m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0)));
        k = *idx
            .get(m.joint.as_str())
            .ok_or_else(|| format!("mimics unknown joint {:?}", m.joint))?;
    }
    Ok(maps.iter().rev().fold(value[k], |v, (a, b)| a * v + b))
}

/// The isometry of a URDF `<origin xyz rpy>`.
pub(crate) fn origin_iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [r, pi, y] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(p.xyz.0)),
        UnitQuaternion::from_euler_angles(r, pi, y),
    )
}
