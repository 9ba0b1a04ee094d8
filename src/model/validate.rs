//! Validation of a [`ModelSpec`]'s structure and values, in the order [`Model::from_spec`](super::Model::from_spec)
//! runs the checks: gravity, bodies, the floating root, joints (names, parent and child, values), every body in
//! the tree, no cycle. Each function returns the first violation as [`Error::Invalid`] naming the field.

use super::{BaseKind, JointSpec, JointType, ModelSpec, NONE};
use crate::error::{Error, Result};
use std::collections::{HashMap, HashSet};

/// Body names reserved for the world and the floating base's two massless links.
const RESERVED_BODY_NAMES: [&str; 3] = ["world", "base_x_link", "base_z_link"];
/// Joint names of the floating base, in q order (q indices 0, 1, 2).
pub(super) const BASE_JOINT_NAMES: [&str; 3] = ["base_x", "base_z", "base_pitch"];
/// Largest accepted deviation of a prismatic axis' norm from 1.
const AXIS_NORM_TOLERANCE: f64 = 1e-9;

/// Where each file body ended up, and the names already taken, while the tree is built.
pub(super) struct Index<'a> {
    pub file: &'a str,
    pub spec: &'a ModelSpec,
    /// File body index by name.
    pub body: HashMap<&'a str, usize>,
    pub joint_names: HashSet<&'a str>,
    /// Dof (= tree body) of each file body, [`NONE`] until placed.
    pub dof_of_body: Vec<usize>,
}

impl Index<'_> {
    pub fn bad(&self, field: impl std::fmt::Display, message: impl std::fmt::Display) -> Error {
        Error::invalid(self.file, field, message)
    }

    /// The dof of the file body `name`, or an error on `field` listing the bodies.
    pub fn dof_of(&self, field: String, name: &str) -> Result<usize> {
        self.body.get(name).map(|&b| self.dof_of_body[b]).ok_or_else(|| {
            self.bad(
                field,
                format!("unknown body {name:?}; expected one of {}", names(self.spec)),
            )
        })
    }
}

/// The joints' connectivity: each file body's parent joint, each joint's parent body ([`NONE`] for the world).
pub(super) struct Links {
    /// Parent joint of each file body (`None` for a floating root).
    pub parent_joint: Vec<Option<usize>>,
    /// Parent file body of each joint ([`NONE`] for the world).
    pub parent_body: Vec<usize>,
}

/// Gravity finite and ≥ 0, at least one body.
pub(super) fn check_scalars(file: &str, spec: &ModelSpec) -> Result<()> {
    if !(spec.gravity.is_finite() && spec.gravity >= 0.0) {
        return Err(Error::invalid(
            file,
            "gravity",
            format!("must be finite and ≥ 0 m/s² (got {})", crate::error::num(spec.gravity)),
        ));
    }
    if spec.bodies.is_empty() {
        return Err(Error::invalid(file, "bodies", "at least one body is required"));
    }
    Ok(())
}

/// Unique, unreserved body names with positive length, mass, inertia and finite points; the index by name.
pub(super) fn index_bodies<'a>(file: &str, spec: &'a ModelSpec) -> Result<HashMap<&'a str, usize>> {
    let mut body_index: HashMap<&str, usize> = HashMap::new();
    for (k, b) in spec.bodies.iter().enumerate() {
        let f = |name: &str| format!("bodies[{k}].{name}");
        if b.name.is_empty() || RESERVED_BODY_NAMES.contains(&b.name.as_str()) {
            return Err(Error::invalid(
                file,
                f("name"),
                format!(
                    "must be a non-empty name other than the reserved `world`, `base_x_link`, `base_z_link` (got {:?})",
                    b.name
                ),
            ));
        }
        if body_index.insert(&b.name, k).is_some() {
            return Err(Error::invalid(
                file,
                f("name"),
                format!("duplicate body name {:?}; names must be unique", b.name),
            ));
        }
        positive(file, &f("length"), b.length, "m")?;
        positive(file, &f("mass"), b.mass, "kg")?;
        positive(file, &f("inertia"), b.inertia, "kg·m²")?;
        finite2(file, &f("com"), b.com)?;
        finite2(file, &f("tip"), b.tip)?;
    }
    Ok(body_index)
}

/// The file body of a floating base's root (`base.body`), `None` for a fixed base.
pub(super) fn floating_root(ix: &Index) -> Result<Option<usize>> {
    let floating = ix.spec.base.kind == BaseKind::Floating;
    match (&ix.spec.base.body, floating) {
        (Some(r), true) => Ok(Some(*ix.body.get(r.as_str()).ok_or_else(|| {
            ix.bad(
                "base.body",
                format!("unknown body {r:?}; expected one of {}", names(ix.spec)),
            )
        })?)),
        (None, true) => Err(ix.bad("base.body", "a floating base needs the root body's name")),
        (_, false) => Ok(None),
    }
}

/// Resolves every joint's parent and child (each body at most one parent joint, the root none) and checks its
/// values; records the joint names.
pub(super) fn link_joints<'a>(ix: &mut Index<'a>, root: Option<usize>) -> Result<Links> {
    let spec = ix.spec;
    let mut links = Links {
        parent_joint: vec![None; spec.bodies.len()],
        parent_body: Vec::with_capacity(spec.joints.len()),
    };
    let floating = root.is_some();
    for (k, j) in spec.joints.iter().enumerate() {
        let f = |name: &str| format!("joints[{k}].{name}");
        if j.name.is_empty() || BASE_JOINT_NAMES.contains(&j.name.as_str()) && floating {
            return Err(ix.bad(
                f("name"),
                format!("{:?} is empty or reserved for the floating base", j.name),
            ));
        }
        if !ix.joint_names.insert(&j.name) {
            return Err(ix.bad(
                f("name"),
                format!("duplicate joint name {:?}; names must be unique", j.name),
            ));
        }
        let child = *ix.body.get(j.child.as_str()).ok_or_else(|| {
            ix.bad(
                f("child"),
                format!("unknown body {:?}; expected one of {}", j.child, names(spec)),
            )
        })?;
        let parent = joint_parent(ix, k, j, floating)?;
        if parent == child {
            return Err(ix.bad(
                f("parent"),
                format!("a joint cannot connect body {:?} to itself", j.child),
            ));
        }
        if Some(child) == root {
            return Err(ix.bad(
                f("child"),
                format!("{:?} is the floating root; it cannot be a joint's child", j.child),
            ));
        }
        if let Some(prev) = links.parent_joint[child] {
            return Err(ix.bad(
                f("child"),
                format!(
                    "body {:?} already has parent joint {:?}; the graph must be a tree",
                    j.child, spec.joints[prev].name
                ),
            ));
        }
        links.parent_joint[child] = Some(k);
        links.parent_body.push(parent);
        check_joint_values(ix.file, k, j)?;
    }
    Ok(links)
}

/// The file body of joint `k`'s parent, or [`NONE`] for `world` (fixed base only).
fn joint_parent(ix: &Index, k: usize, j: &JointSpec, floating: bool) -> Result<usize> {
    let field = format!("joints[{k}].parent");
    if j.parent == "world" {
        if floating {
            return Err(ix.bad(field, "`world` is allowed only with a fixed base"));
        }
        return Ok(NONE);
    }
    ix.body.get(j.parent.as_str()).copied().ok_or_else(|| {
        ix.bad(
            field,
            format!(
                "unknown body {:?}; expected `world` or one of {}",
                j.parent,
                names(ix.spec)
            ),
        )
    })
}

/// A joint's origin, limits, effort, damping and axis.
fn check_joint_values(file: &str, k: usize, j: &JointSpec) -> Result<()> {
    let f = |name: &str| format!("joints[{k}].{name}");
    let bad = |field: String, msg: String| Error::invalid(file, field, msg);
    finite2(file, &f("origin"), j.origin)?;
    for (name, v) in [("lower", j.lower), ("upper", j.upper)] {
        if !v.is_finite() {
            return Err(bad(f(name), format!("must be finite (got {})", crate::error::num(v))));
        }
    }
    if j.lower > j.upper {
        return Err(bad(f("lower"), format!("must be ≤ upper ({} > {})", j.lower, j.upper)));
    }
    positive(file, &f("effort"), j.effort, "N·m")?;
    if !(j.damping.is_finite() && j.damping >= 0.0) {
        return Err(bad(
            f("damping"),
            format!(
                "must be finite and ≥ 0 N·m·s/rad (got {})",
                crate::error::num(j.damping)
            ),
        ));
    }
    match (j.kind, j.axis) {
        (JointType::Prismatic, Some(a)) => {
            finite2(file, &f("axis"), a)?;
            let n = (a[0] * a[0] + a[1] * a[1]).sqrt();
            if (n - 1.0).abs() > AXIS_NORM_TOLERANCE {
                return Err(bad(f("axis"), format!("must be a unit vector (norm {n})")));
            }
        }
        (JointType::Prismatic, None) => return Err(bad(f("axis"), "a prismatic joint needs `axis`".into())),
        (JointType::Revolute, Some(_)) => {
            return Err(bad(
                f("axis"),
                "revolute joints rotate about +y; `axis` is for prismatic joints".into(),
            ))
        }
        (JointType::Revolute, None) => {}
    }
    Ok(())
}

/// Every body is the floating root or some joint's child.
pub(super) fn check_all_in_tree(ix: &Index, links: &Links, root: Option<usize>) -> Result<()> {
    for (b, pj) in links.parent_joint.iter().enumerate() {
        if pj.is_none() && Some(b) != root {
            let why = if root.is_some() {
                "is neither the floating root nor any joint's child"
            } else {
                "is no joint's child"
            };
            return Err(ix.bad(
                format!("bodies[{b}]"),
                format!(
                    "body {:?} {why}; every body must be in the tree",
                    ix.spec.bodies[b].name
                ),
            ));
        }
    }
    Ok(())
}

/// Joint indices in a stable parent-before-child order (file order where it already is); a joint never reached
/// lies on a cycle.
pub(super) fn topological_order(ix: &Index, links: &Links, root: Option<usize>) -> Result<Vec<usize>> {
    let spec = ix.spec;
    let mut placed = vec![false; spec.bodies.len()];
    if let Some(r) = root {
        placed[r] = true;
    }
    let mut order: Vec<usize> = Vec::with_capacity(spec.joints.len());
    let mut done = vec![false; spec.joints.len()];
    loop {
        let mut progress = false;
        for (k, j) in spec.joints.iter().enumerate() {
            let p = links.parent_body[k];
            if !done[k] && (p == NONE || placed[p]) {
                done[k] = true;
                placed[ix.body[j.child.as_str()]] = true;
                order.push(k);
                progress = true;
            }
        }
        if !progress {
            break;
        }
    }
    if let Some(k) = done.iter().position(|d| !d) {
        return Err(ix.bad(
            format!("joints[{k}]"),
            format!(
                "joint {:?} lies on a cycle (its parent never connects to the base); the graph must be a tree",
                spec.joints[k].name
            ),
        ));
    }
    Ok(order)
}

/// The file's body names, comma-separated (for "expected one of …" messages).
pub(super) fn names(spec: &ModelSpec) -> String {
    let v: Vec<&str> = spec.bodies.iter().map(|b| b.name.as_str()).collect();
    v.join(", ")
}

/// `v` is positive and finite, else an error on `field` with the unit.
pub(super) fn positive(file: &str, field: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            file,
            field,
            format!("must be positive and finite, {unit} (got {})", crate::error::num(v)),
        ))
    }
}

/// Both coordinates of `v` are finite, else an error on `field`.
pub(super) fn finite2(file: &str, field: &str, v: [f64; 2]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::invalid(
            file,
            field,
            format!("must be two finite numbers [x, z] in m (got {v:?})"),
        ))
    }
}
