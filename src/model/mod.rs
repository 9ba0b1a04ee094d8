//! The read-only kinematic tree: bodies, joints and named points, built from a validated [`ModelSpec`].
//!
//! Indexing: the tree has one moving body per degree of freedom. Body `i` is moved by joint `i`, and
//! `parent[i] < i` (topological order), which the recursions and the sparse factorisation rely on.
//! q order (= URDF joint order): for a floating base `[base_x, base_z, base_pitch]`, then the file's joints
//! (kept in file order when that is already parent-before-child, otherwise stably sorted so).
//! The floating base's first two bodies (`base_x_link`, `base_z_link`) are massless.

pub mod import;
pub mod mjcf;
pub mod plausible;
pub mod spec;
pub mod urdf;

use crate::error::{Error, Result};
pub use spec::*;
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// No parent (the world).
pub const NONE: usize = usize::MAX;

/// The bundled default model (the paper's Table 1 humanoid), used when a problem says `"model": "default"`.
pub const DEFAULT_MODEL_JSON: &str = include_str!("../../problems/models/humanoid18.json");
pub const DEFAULT_MODEL_NAME: &str = "default";

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointKind {
    /// Rotation about +y, rad.
    Revolute,
    /// Translation along a unit axis `[x, z]` fixed in the parent frame, m.
    Prismatic([f64; 2]),
}

/// A named point on a body (URDF fixed frame of the same name).
#[derive(Clone, Debug)]
pub struct Point {
    pub name: String,
    pub body: usize,
    /// `[x, z]` in the body frame, m.
    pub local: [f64; 2],
}

/// Index form of [`FootSpec`].
#[derive(Clone, Copy, Debug)]
pub struct Foot {
    pub foot: usize,
    /// The toe segment, or `foot` itself for a rigid foot without a toe joint ([`Foot::has_toe`]).
    pub toe: usize,
    /// Point indices into [`Model::points`].
    pub heel: usize,
    pub ball: usize,
    pub toe_tip: usize,
}

impl Foot {
    /// True if the foot has a toe segment (a toe joint); false for a rigid foot, whose toe tip is on the foot.
    #[inline]
    pub fn has_toe(&self) -> bool {
        self.toe != self.foot
    }
}

/// The model: read-only after construction; all workspaces live in [`crate::dynamics::Data`].
#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    /// Where it came from (a path, or `default`), used in error messages.
    pub source: String,
    pub nv: usize,
    pub gravity: f64,
    pub floating_base: bool,
    /// Per dof / body `i`.
    pub parent: Vec<usize>,
    pub joint_kind: Vec<JointKind>,
    /// Joint location in the parent body's frame (world frame if the parent is the world), m.
    pub joint_origin: Vec<[f64; 2]>,
    pub joint_name: Vec<String>,
    pub paper_number: Vec<Option<u32>>,
    /// Viscous friction d_i, N·m·s/rad (0 for base joints).
    pub damping: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Torque limit, N·m (infinite for base joints).
    pub effort: Vec<f64>,
    /// False for the three base joints of a floating base.
    pub actuated: Vec<bool>,
    pub body_name: Vec<String>,
    pub length: Vec<f64>,
    pub mass: Vec<f64>,
    /// Centre of mass in the body frame.
    pub com: Vec<[f64; 2]>,
    /// Rotational inertia about the CoM, kg·m².
    pub inertia: Vec<f64>,
    /// Link tip in the body frame.
    pub tip: Vec<[f64; 2]>,
    /// Bodies declared in the file (false for the massless base links).
    pub real_body: Vec<bool>,
    pub points: Vec<Point>,
    pub feet: Option<[Foot; 2]>,
    /// Head body and head-tip point index.
    pub head: Option<(usize, usize)>,
    /// Children lists (derived from `parent`).
    pub children: Vec<Vec<usize>>,
    /// Strict ancestors of every dof, flattened (parent first): `ancestors[ancestor_start[i]..ancestor_start[i+1]]`.
    pub ancestors: Vec<usize>,
    pub ancestor_start: Vec<usize>,
    /// The validated source, kept for echoing and export.
    pub spec: ModelSpec,
}

impl Model {
    /// Loads `default` (the bundled humanoid) or a model file path.
    pub fn load(name_or_path: &str) -> Result<Model> {
        if name_or_path == DEFAULT_MODEL_NAME {
            return Model::from_json(DEFAULT_MODEL_NAME, DEFAULT_MODEL_JSON);
        }
        let text = crate::error::read_file(Path::new(name_or_path))?;
        Model::from_json(name_or_path, &text)
    }

    /// The bundled default humanoid. Infallible in practice: the file is validated by the test suite.
    pub fn default_humanoid() -> Model {
        Model::from_json(DEFAULT_MODEL_NAME, DEFAULT_MODEL_JSON).expect("bundled default model is valid")
    }

    /// Parses and validates model JSON; `file` names the source in error messages.
    pub fn from_json(file: &str, text: &str) -> Result<Model> {
        let spec: ModelSpec = crate::error::from_json_str(file, text)?;
        Model::from_spec(file, spec)
    }

    /// Validates a spec and builds the indexed tree.
    pub fn from_spec(file: &str, spec: ModelSpec) -> Result<Model> {
        let bad = |field: String, msg: String| Error::invalid(file, field, msg);
        plausible::check_spec(file, &spec)?;
        if !(spec.gravity.is_finite() && spec.gravity >= 0.0) {
            return Err(bad(
                "gravity".into(),
                format!("must be finite and ≥ 0 m/s² (got {})", spec.gravity),
            ));
        }
        if spec.bodies.is_empty() {
            return Err(bad("bodies".into(), "at least one body is required".into()));
        }
        // Bodies.
        let mut body_index: HashMap<&str, usize> = HashMap::new();
        for (k, b) in spec.bodies.iter().enumerate() {
            let f = |name: &str| format!("bodies[{k}].{name}");
            if b.name.is_empty() || ["world", "base_x_link", "base_z_link"].contains(&b.name.as_str()) {
                return Err(bad(f("name"), format!("must be a non-empty name other than the reserved `world`, `base_x_link`, `base_z_link` (got {:?})", b.name)));
            }
            if body_index.insert(&b.name, k).is_some() {
                return Err(bad(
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
        // Joints: each body has exactly one parent joint (except a floating root).
        let floating = spec.base.kind == BaseKind::Floating;
        let root = match (&spec.base.body, floating) {
            (Some(r), true) => Some(*body_index.get(r.as_str()).ok_or_else(|| {
                bad(
                    "base.body".into(),
                    format!("unknown body {r:?}; expected one of {}", names(&spec)),
                )
            })?),
            (None, true) => {
                return Err(bad(
                    "base.body".into(),
                    "a floating base needs the root body's name".into(),
                ))
            }
            (_, false) => None,
        };
        let mut joint_names: HashSet<&str> = HashSet::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; spec.bodies.len()];
        let mut jparent: Vec<usize> = Vec::with_capacity(spec.joints.len());
        for (k, j) in spec.joints.iter().enumerate() {
            let f = |name: &str| format!("joints[{k}].{name}");
            if j.name.is_empty() || ["base_x", "base_z", "base_pitch"].contains(&j.name.as_str()) && floating {
                return Err(bad(
                    f("name"),
                    format!("{:?} is empty or reserved for the floating base", j.name),
                ));
            }
            if !joint_names.insert(&j.name) {
                return Err(bad(
                    f("name"),
                    format!("duplicate joint name {:?}; names must be unique", j.name),
                ));
            }
            let child = *body_index.get(j.child.as_str()).ok_or_else(|| {
                bad(
                    f("child"),
                    format!("unknown body {:?}; expected one of {}", j.child, names(&spec)),
                )
            })?;
            let parent = if j.parent == "world" {
                if floating {
                    return Err(bad(f("parent"), "`world` is allowed only with a fixed base".into()));
                }
                NONE
            } else {
                *body_index.get(j.parent.as_str()).ok_or_else(|| {
                    bad(
                        f("parent"),
                        format!(
                            "unknown body {:?}; expected `world` or one of {}",
                            j.parent,
                            names(&spec)
                        ),
                    )
                })?
            };
            if parent == child {
                return Err(bad(
                    f("parent"),
                    format!("a joint cannot connect body {:?} to itself", j.child),
                ));
            }
            if Some(child) == root {
                return Err(bad(
                    f("child"),
                    format!("{:?} is the floating root; it cannot be a joint's child", j.child),
                ));
            }
            if let Some(prev) = parent_joint[child] {
                return Err(bad(
                    f("child"),
                    format!(
                        "body {:?} already has parent joint {:?}; the graph must be a tree",
                        j.child, spec.joints[prev].name
                    ),
                ));
            }
            parent_joint[child] = Some(k);
            jparent.push(parent);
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
                    if (n - 1.0).abs() > 1e-9 {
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
        }
        for (b, pj) in parent_joint.iter().enumerate() {
            if pj.is_none() && Some(b) != root {
                let why = if floating {
                    "is neither the floating root nor any joint's child"
                } else {
                    "is no joint's child"
                };
                return Err(bad(
                    format!("bodies[{b}]"),
                    format!("body {:?} {why}; every body must be in the tree", spec.bodies[b].name),
                ));
            }
        }
        // Topological order: stable, parent before child. A body never reached sits on a cycle.
        let mut placed = vec![false; spec.bodies.len()];
        if let Some(r) = root {
            placed[r] = true;
        }
        let mut order: Vec<usize> = Vec::with_capacity(spec.joints.len());
        let mut done = vec![false; spec.joints.len()];
        loop {
            let mut progress = false;
            for (k, j) in spec.joints.iter().enumerate() {
                let p = jparent[k];
                if !done[k] && (p == NONE || placed[p]) {
                    done[k] = true;
                    placed[body_index[j.child.as_str()]] = true;
                    order.push(k);
                    progress = true;
                }
            }
            if !progress {
                break;
            }
        }
        if let Some(k) = done.iter().position(|d| !d) {
            return Err(bad(
                format!("joints[{k}]"),
                format!(
                    "joint {:?} lies on a cycle (its parent never connects to the base); the graph must be a tree",
                    spec.joints[k].name
                ),
            ));
        }

        // Build the dof arrays.
        let nbase = if floating { 3 } else { 0 };
        let nv = nbase + spec.joints.len();
        let mut m = Model {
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
        };
        let mut dof_of_body: Vec<usize> = vec![NONE; spec.bodies.len()];
        let push_body = |m: &mut Model, b: &BodySpec, real: bool| {
            m.body_name.push(b.name.clone());
            m.length.push(b.length);
            m.mass.push(b.mass);
            m.com.push(b.com);
            m.inertia.push(b.inertia);
            m.tip.push(b.tip);
            m.real_body.push(real);
        };
        if let Some(r) = root {
            let names = ["base_x", "base_z", "base_pitch"];
            for (i, name) in names.iter().enumerate() {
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
                    push_body(&mut m, &link, false);
                } else {
                    push_body(&mut m, &spec.bodies[r], true);
                }
            }
            dof_of_body[r] = 2;
        }
        for &k in &order {
            let j = &spec.joints[k];
            let child = body_index[j.child.as_str()];
            let p = jparent[k];
            m.parent.push(if p == NONE { NONE } else { dof_of_body[p] });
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
            dof_of_body[child] = m.parent.len() - 1;
            push_body(&mut m, &spec.bodies[child], true);
        }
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
        // Points: every body tip, then the declared points.
        let mut point_names: HashSet<String> = HashSet::new();
        for i in 0..nv {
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
        for (k, p) in spec.points.iter().enumerate() {
            let f = |name: &str| format!("points[{k}].{name}");
            if p.name.is_empty() || joint_names.contains(p.name.as_str()) || body_index.contains_key(p.name.as_str()) {
                return Err(bad(
                    f("name"),
                    format!("{:?} is empty or already names a body or joint", p.name),
                ));
            }
            if !point_names.insert(p.name.clone()) {
                return Err(bad(
                    f("name"),
                    format!("duplicate point name {:?} (body tips are named `<body>_tip`)", p.name),
                ));
            }
            let b = *body_index.get(p.body.as_str()).ok_or_else(|| {
                bad(
                    f("body"),
                    format!("unknown body {:?}; expected one of {}", p.body, names(&spec)),
                )
            })?;
            finite2(file, &f("position"), p.position)?;
            m.points.push(Point {
                name: p.name.clone(),
                body: dof_of_body[b],
                local: p.position,
            });
        }
        let point_of = |m: &Model, field: String, name: &str| -> Result<usize> {
            m.points.iter().position(|p| p.name == name).ok_or_else(|| {
                let all: Vec<&str> = m.points.iter().map(|p| p.name.as_str()).collect();
                bad(
                    field,
                    format!("unknown point {name:?}; expected one of {}", all.join(", ")),
                )
            })
        };
        let body_of = |field: String, name: &str| -> Result<usize> {
            body_index.get(name).map(|&b| dof_of_body[b]).ok_or_else(|| {
                bad(
                    field,
                    format!("unknown body {name:?}; expected one of {}", names(&spec)),
                )
            })
        };
        if let Some(feet) = &spec.feet {
            let mut out = [Foot {
                foot: 0,
                toe: 0,
                heel: 0,
                ball: 0,
                toe_tip: 0,
            }; 2];
            for (s, (side, fs)) in [("right", &feet.right), ("left", &feet.left)].into_iter().enumerate() {
                let f = |name: &str| format!("feet.{side}.{name}");
                let foot = body_of(f("foot"), &fs.foot)?;
                let toe = match &fs.toe {
                    Some(t) => {
                        let toe = body_of(f("toe"), t)?;
                        if m.parent[toe] != foot {
                            return Err(bad(
                                f("toe"),
                                format!("the toe segment {t:?} must be a child of the foot {:?}", fs.foot),
                            ));
                        }
                        toe
                    }
                    None => foot,
                };
                let heel = point_of(&m, f("heel"), &fs.heel)?;
                let ball = point_of(&m, f("ball"), &fs.ball)?;
                let toe_tip = point_of(&m, f("toe_tip"), &fs.toe_tip)?;
                for (name, p, body) in [("heel", heel, foot), ("ball", ball, foot), ("toe_tip", toe_tip, toe)] {
                    if m.points[p].body != body {
                        return Err(bad(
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
        }
        if let Some(h) = &spec.head {
            let body = body_of("head.body".into(), &h.body)?;
            let p = point_of(&m, "head.point".into(), &h.point)?;
            if m.points[p].body != body {
                return Err(bad(
                    "head.point".into(),
                    format!("point {:?} must be on body {:?}", h.point, h.body),
                ));
            }
            m.head = Some((body, p));
        }
        plausible::check_model(file, &m)?;
        Ok(m)
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Index of a joint (= dof) by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_name.iter().position(|n| n == name)
    }

    /// Index of a body by name.
    pub fn body_index(&self, name: &str) -> Option<usize> {
        self.body_name.iter().position(|n| n == name)
    }

    /// Index of a named point.
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p.name == name)
    }

    /// True if `a` is `b` or an ancestor of `b`.
    pub fn is_ancestor(&self, a: usize, mut b: usize) -> bool {
        while b != NONE {
            if a == b {
                return true;
            }
            b = self.parent[b];
        }
        false
    }

    /// Strict ancestors of dof `i`, parent first.
    #[inline]
    pub fn ancestors_of(&self, i: usize) -> &[usize] {
        &self.ancestors[self.ancestor_start[i]..self.ancestor_start[i + 1]]
    }

    /// Actuated joint names, comma-separated (for "expected one of …" messages).
    pub fn actuated_joint_list(&self) -> String {
        let v: Vec<&str> = (0..self.nv)
            .filter(|&i| self.actuated[i])
            .map(|i| self.joint_name[i].as_str())
            .collect();
        v.join(", ")
    }

    /// Names of the bodies declared in the file, comma-separated.
    pub fn body_list(&self) -> String {
        let v: Vec<&str> = (0..self.nv)
            .filter(|&b| self.real_body[b])
            .map(|b| self.body_name[b].as_str())
            .collect();
        v.join(", ")
    }

    /// Number of actuated joints.
    pub fn n_actuated(&self) -> usize {
        self.actuated.iter().filter(|a| **a).count()
    }

    /// The configuration with every joint at zero and, for a floating biped, the base raised so that the lowest
    /// foot contact point touches z = 0 (standing straight). Otherwise all zeros.
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = vec![0.0; self.nv];
        if self.floating_base {
            let mut d = crate::dynamics::Data::new(self);
            crate::dynamics::kinematics::forward_kinematics(self, &mut d, &q);
            let lowest = self
                .contact_point_indices()
                .map(|p| d.point_position(self, p)[1])
                .fold(f64::INFINITY, f64::min);
            if lowest.is_finite() {
                q[1] = -lowest;
            }
        }
        q
    }

    /// Foot contact point indices (heel, ball, toe tip of each foot); empty without feet.
    pub fn contact_point_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.feet
            .iter()
            .flat_map(|f| f.iter().flat_map(|ft| [ft.heel, ft.ball, ft.toe_tip]))
    }

    /// Height of the standing robot at the neutral configuration: head tip above the lowest contact point, or the
    /// vertical extent of all points when there is no head or feet. m.
    pub fn standing_height(&self) -> f64 {
        let q = self.neutral();
        let mut d = crate::dynamics::Data::new(self);
        crate::dynamics::kinematics::forward_kinematics(self, &mut d, &q);
        let zs: Vec<f64> = (0..self.points.len()).map(|p| d.point_position(self, p)[1]).collect();
        let lo = self
            .contact_point_indices()
            .map(|p| zs[p])
            .fold(f64::INFINITY, f64::min)
            .min(if self.feet.is_none() {
                zs.iter().cloned().fold(f64::INFINITY, f64::min)
            } else {
                f64::INFINITY
            });
        let hi = match self.head {
            Some((_, p)) => zs[p],
            None => zs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        };
        hi - lo
    }
}

fn names(spec: &ModelSpec) -> String {
    let v: Vec<&str> = spec.bodies.iter().map(|b| b.name.as_str()).collect();
    v.join(", ")
}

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
