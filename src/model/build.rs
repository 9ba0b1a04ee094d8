//! [`Model::from_spec`]: validation of a [`ModelSpec`] and construction of the indexed tree, one step per
//! function in the order the checks run (the first failing check is the error reported).

use super::plausible;
use super::{
    BaseKind, BodySpec, Foot, JointKind, JointSpec, JointType, Model, ModelSpec, Point, NONE,
};
use crate::error::{Error, Result};
use std::collections::{HashMap, HashSet};

/// Body names reserved for the world and the floating base's two massless links.
const RESERVED_BODY_NAMES: [&str; 3] = ["world", "base_x_link", "base_z_link"];
/// Joint names of the floating base, in q order (q indices 0, 1, 2).
const BASE_JOINT_NAMES: [&str; 3] = ["base_x", "base_z", "base_pitch"];
/// Largest accepted deviation of a prismatic axis' norm from 1.
const AXIS_NORM_TOLERANCE: f64 = 1e-9;

/// Where each file body ended up, and the names already taken, while the tree is built.
struct Index<'a> {
    file: &'a str,
    spec: &'a ModelSpec,
    /// File body index by name.
    body: HashMap<&'a str, usize>,
    joint_names: HashSet<&'a str>,
    /// Dof (= tree body) of each file body, [`NONE`] until placed.
    dof_of_body: Vec<usize>,
}

impl Index<'_> {
    fn bad(&self, field: impl std::fmt::Display, message: impl std::fmt::Display) -> Error {
        Error::invalid(self.file, field, message)
    }

    /// The dof of the file body `name`, or an error on `field` listing the bodies.
    fn dof_of(&self, field: String, name: &str) -> Result<usize> {
        self.body.get(name).map(|&b| self.dof_of_body[b]).ok_or_else(|| {
            self.bad(
                field,
                format!("unknown body {name:?}; expected one of {}", names(self.spec)),
            )
        })
    }
}

/// The joints' connectivity: each file body's parent joint, each joint's parent body ([`NONE`] for the world).
struct Links {
    parent_joint: Vec<Option<usize>>,
    parent_body: Vec<usize>,
}

impl Model {
    /// Validates a spec (structure, values and the size bounds of [`plausible::check_spec`]) and builds the
    /// indexed tree; `file` names the source in error messages (kept as [`Model::source`]). The geometric check
    /// at the neutral posture is `crate::dynamics::configuration::check_standing`, which the loaders call next.
    pub fn from_spec(file: &str, spec: ModelSpec) -> Result<Model> {
        plausible::check_spec(file, &spec)?;
        check_scalars(file, &spec)?;
        let mut ix = Index {
            file,
            spec: &spec,
            body: index_bodies(file, &spec)?,
            joint_names: HashSet::new(),
            dof_of_body: vec![NONE; spec.bodies.len()],
        };
        let root = floating_root(&ix)?;
        let links = link_joints(&mut ix, root)?;
        check_all_in_tree(&ix, &links, root)?;
        let order = topological_order(&ix, &links, root)?;
        let mut m = Model::with_capacity(file, &spec);
        if let Some(r) = root {
            push_floating_base(&mut m, &spec.bodies[r]);
            ix.dof_of_body[r] = 2;
        }
        for &k in &order {
            push_joint(&mut m, &mut ix, &links, k);
        }
        derive_tree(&mut m);
        add_points(&mut m, &ix)?;
        resolve_feet(&mut m, &ix)?;
        resolve_head(&mut m, &ix)?;
        Ok(m)
    }

    /// An empty model (no dofs yet) carrying the spec's name, gravity and base kind.
    fn with_capacity(file: &str, spec: &ModelSpec) -> Model {
        let floating = spec.base.kind == BaseKind::Floating;
        let nv = if floating { 3 } else { 0 } + spec.joints.len();
        Model {
            name: spec.name.clone(),
            source: file.to_string(),
            nv,
            gravity: spec.gravity,
            floating_base: floating,
            parent: Vec::with_capacity(nv),
            joint_kind: Vec::with_capacity(nv),
            joint_origin: Vec::with_capacity(nv),
            joint_name: Vec::with_capacity(nv),
            paper_number: Vec::with_capacity(nv),
            damping: Vec::with_capacity(nv),
            lower: Vec::with_capacity(nv),
            upper: Vec::with_capacity(nv),
            effort: Vec::with_capacity(nv),
            actuated: Vec::with_capacity(nv),
            body_name: Vec::with_capacity(nv),
            length: Vec::with_capacity(nv),
            mass: Vec::with_capacity(nv),
            com: Vec::with_capacity(nv),
            inertia: Vec::with_capacity(nv),
            tip: Vec::with_capacity(nv),
            real_body: Vec::with_capacity(nv),
            points: Vec::new(),
            feet: None,
            head: None,
            children: Vec::new(),
            ancestors: Vec::new(),
            ancestor_start: Vec::new(),
            spec: spec.clone(),
        }
    }
}

/// Gravity finite and ≥ 0, at least one body.
fn check_scalars(file: &str, spec: &ModelSpec) -> Result<()> {
    if !(spec.gravity.is_finite() && spec.gravity >= 0.0) {
        return Err(Error::invalid(
            file,
            "gravity",
            format!("must be finite and ≥ 0 m/s² (got {})", spec.gravity),
        ));
    }
    if spec.bodies.is_empty() {
        return Err(Error::invalid(file, "bodies", "at least one body is required"));
    }
    Ok(())
}

/// Unique, unreserved body names with positive length, mass, inertia and finite points; the index by name.
fn index_bodies<'a>(file: &str, spec: &'a ModelSpec) -> Result<HashMap<&'a str, usize>> {
    let mut body_index: HashMap<&str, usize> = HashMap::new();
    for (k, b) in spec.bodies.iter().enumerate() {
        let f = |name: &str| format!("bodies[{k}].{name}");
        if b.name.is_empty() || RESERVED_BODY_NAMES.contains(&b.name.as_str()) {
            return Err(Error::invalid(file, f("name"), format!("must be a non-empty name other than the reserved `world`, `base_x_link`, `base_z_link` (got {:?})", b.name)));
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
fn floating_root(ix: &Index) -> Result<Option<usize>> {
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
fn link_joints<'a>(ix: &mut Index<'a>, root: Option<usize>) -> Result<Links> {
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
            return Err(bad(f(name), format!("must be finite (got {v})")));
        }
    }
    if j.lower > j.upper {
        return Err(bad(f("lower"), format!("must be ≤ upper ({} > {})", j.lower, j.upper)));
    }
    positive(file, &f("effort"), j.effort, "N·m")?;
    if !(j.damping.is_finite() && j.damping >= 0.0) {
        return Err(bad(
            f("damping"),
            format!("must be finite and ≥ 0 N·m·s/rad (got {})", j.damping),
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
fn check_all_in_tree(ix: &Index, links: &Links, root: Option<usize>) -> Result<()> {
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
fn topological_order(ix: &Index, links: &Links, root: Option<usize>) -> Result<Vec<usize>> {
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

/// Appends one tree body's mass properties; `real` is false for the massless base links.
fn push_body(m: &mut Model, b: &BodySpec, real: bool) {
    m.body_name.push(b.name.clone());
    m.length.push(b.length);
    m.mass.push(b.mass);
    m.com.push(b.com);
    m.inertia.push(b.inertia);
    m.tip.push(b.tip);
    m.real_body.push(real);
}

/// The three planar base dofs (`base_x`, `base_z`, `base_pitch`; unactuated, unlimited), the first two on
/// massless links, the third moving the root body.
fn push_floating_base(m: &mut Model, root: &BodySpec) {
    for (i, name) in BASE_JOINT_NAMES.iter().enumerate() {
        m.parent.push(if i == 0 { NONE } else { i - 1 });
        m.joint_kind.push(match i {
            0 => JointKind::Prismatic([1.0, 0.0]),
            1 => JointKind::Prismatic([0.0, 1.0]),
            _ => JointKind::Revolute,
        });
        m.joint_origin.push([0.0, 0.0]);
        m.joint_name.push(name.to_string());
        m.paper_number.push(None);
        m.damping.push(0.0);
        m.lower.push(f64::NEG_INFINITY);
        m.upper.push(f64::INFINITY);
        m.effort.push(f64::INFINITY);
        m.actuated.push(false);
        if i < 2 {
            let link = BodySpec {
                name: format!("{name}_link"),
                length: 1.0,
                mass: 0.0,
                com: [0.0, 0.0],
                inertia: 0.0,
                tip: [0.0, 0.0],
                note: String::new(),
            };
            push_body(m, &link, false);
        } else {
            push_body(m, root, true);
        }
    }
}

/// Appends file joint `k` as the next dof, with its child body.
fn push_joint(m: &mut Model, ix: &mut Index, links: &Links, k: usize) {
    let j = &ix.spec.joints[k];
    let child = ix.body[j.child.as_str()];
    let p = links.parent_body[k];
    m.parent.push(if p == NONE { NONE } else { ix.dof_of_body[p] });
    m.joint_kind.push(match j.kind {
        JointType::Revolute => JointKind::Revolute,
        JointType::Prismatic => JointKind::Prismatic(j.axis.unwrap_or([1.0, 0.0])),
    });
    m.joint_origin.push(j.origin);
    m.joint_name.push(j.name.clone());
    m.paper_number.push(j.paper_number);
    m.damping.push(j.damping);
    m.lower.push(j.lower);
    m.upper.push(j.upper);
    m.effort.push(j.effort);
    m.actuated.push(true);
    ix.dof_of_body[child] = m.parent.len() - 1;
    push_body(m, &ix.spec.bodies[child], true);
}

/// Children lists and the flattened strict-ancestor lists, from `parent`.
fn derive_tree(m: &mut Model) {
    let nv = m.nv;
    m.children = vec![Vec::new(); nv];
    m.ancestor_start = Vec::with_capacity(nv + 1);
    for i in 0..nv {
        if m.parent[i] != NONE {
            let p = m.parent[i];
            m.children[p].push(i);
        }
        m.ancestor_start.push(m.ancestors.len());
        let mut j = m.parent[i];
        while j != NONE {
            m.ancestors.push(j);
            j = m.parent[j];
        }
    }
    m.ancestor_start.push(m.ancestors.len());
}

/// The named points: every real body's tip `<body>_tip`, then the file's points (unique names, on known bodies).
fn add_points(m: &mut Model, ix: &Index) -> Result<()> {
    let mut point_names: HashSet<String> = HashSet::new();
    for i in 0..m.nv {
        if m.real_body[i] {
            let name = format!("{}_tip", m.body_name[i]);
            point_names.insert(name.clone());
            m.points.push(Point {
                name,
                body: i,
                local: m.tip[i],
            });
        }
    }
    for (k, p) in ix.spec.points.iter().enumerate() {
        let f = |name: &str| format!("points[{k}].{name}");
        if p.name.is_empty() || ix.joint_names.contains(p.name.as_str()) || ix.body.contains_key(p.name.as_str()) {
            return Err(ix.bad(
                f("name"),
                format!("{:?} is empty or already names a body or joint", p.name),
            ));
        }
        if !point_names.insert(p.name.clone()) {
            return Err(ix.bad(
                f("name"),
                format!("duplicate point name {:?} (body tips are named `<body>_tip`)", p.name),
            ));
        }
        let body = ix.dof_of(f("body"), &p.body)?;
        finite2(ix.file, &f("position"), p.position)?;
        m.points.push(Point {
            name: p.name.clone(),
            body,
            local: p.position,
        });
    }
    Ok(())
}

/// Index of the named point `name`, or an error on `field` listing the points.
fn point_of(m: &Model, ix: &Index, field: String, name: &str) -> Result<usize> {
    m.points.iter().position(|p| p.name == name).ok_or_else(|| {
        let all: Vec<&str> = m.points.iter().map(|p| p.name.as_str()).collect();
        ix.bad(
            field,
            format!("unknown point {name:?}; expected one of {}", all.join(", ")),
        )
    })
}

/// The `feet` section in index form: each foot's body, toe segment (a child of the foot) and contact points on
/// the right bodies.
fn resolve_feet(m: &mut Model, ix: &Index) -> Result<()> {
    let Some(feet) = &ix.spec.feet else { return Ok(()) };
    let mut out = [Foot {
        foot: 0,
        toe: 0,
        heel: 0,
        ball: 0,
        toe_tip: 0,
    }; 2];
    for (s, (side, fs)) in [("right", &feet.right), ("left", &feet.left)].into_iter().enumerate() {
        let f = |name: &str| format!("feet.{side}.{name}");
        let foot = ix.dof_of(f("foot"), &fs.foot)?;
        let toe = match &fs.toe {
            Some(t) => {
                let toe = ix.dof_of(f("toe"), t)?;
                if m.parent[toe] != foot {
                    return Err(ix.bad(
                        f("toe"),
                        format!("the toe segment {t:?} must be a child of the foot {:?}", fs.foot),
                    ));
                }
                toe
            }
            None => foot,
        };
        let heel = point_of(m, ix, f("heel"), &fs.heel)?;
        let ball = point_of(m, ix, f("ball"), &fs.ball)?;
        let toe_tip = point_of(m, ix, f("toe_tip"), &fs.toe_tip)?;
        for (name, p, body) in [("heel", heel, foot), ("ball", ball, foot), ("toe_tip", toe_tip, toe)] {
            if m.points[p].body != body {
                return Err(ix.bad(
                    f(name),
                    format!("point {:?} must be on body {:?}", m.points[p].name, m.body_name[body]),
                ));
            }
        }
        out[s] = Foot {
            foot,
            toe,
            heel,
            ball,
            toe_tip,
        };
    }
    m.feet = Some(out);
    Ok(())
}

/// The `head` section in index form: the head body and its task point, which must be on it.
fn resolve_head(m: &mut Model, ix: &Index) -> Result<()> {
    let Some(h) = &ix.spec.head else { return Ok(()) };
    let body = ix.dof_of("head.body".into(), &h.body)?;
    let p = point_of(m, ix, "head.point".into(), &h.point)?;
    if m.points[p].body != body {
        return Err(ix.bad(
            "head.point",
            format!("point {:?} must be on body {:?}", h.point, h.body),
        ));
    }
    m.head = Some((body, p));
    Ok(())
}

/// The file's body names, comma-separated (for "expected one of …" messages).
fn names(spec: &ModelSpec) -> String {
    let v: Vec<&str> = spec.bodies.iter().map(|b| b.name.as_str()).collect();
    v.join(", ")
}

/// `v` is positive and finite, else an error on `field` with the unit.
fn positive(file: &str, field: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            file,
            field,
            format!("must be positive and finite, {unit} (got {v})"),
        ))
    }
}

/// Both coordinates of `v` are finite, else an error on `field`.
fn finite2(file: &str, field: &str, v: [f64; 2]) -> Result<()> {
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
