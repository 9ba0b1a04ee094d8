//! The read-only kinematic tree: bodies, joints and named points, built from a validated [`ModelSpec`].
//!
//! Indexing: the tree has one moving body per degree of freedom. Body `i` is moved by joint `i`, and
//! `parent[i] < i` (topological order), which the recursions and the sparse factorisation rely on.
//! q order (= URDF joint order): for a floating base `[base_x, base_z, base_pitch]`, then the file's joints
//! (kept in file order when that is already parent-before-child, otherwise stably sorted so).
//! The floating base's first two bodies (`base_x_link`, `base_z_link`) are massless.

mod build;
pub mod groups;
pub mod import;
pub mod mjcf;
pub mod plausible;
pub mod spec;
pub mod urdf;
mod validate;

use crate::error::Result;
pub use groups::{joint_groups, JointGroup};
pub use spec::*;
use std::path::Path;

/// No parent (the world).
pub const NONE: usize = usize::MAX;

/// The bundled default model (the paper's Table 1 humanoid), used when a problem says `"model": "default"`.
pub const DEFAULT_MODEL_JSON: &str = include_str!("../../problems/models/humanoid18.json");
/// The name that selects [`DEFAULT_MODEL_JSON`] wherever a model file path is expected.
pub const DEFAULT_MODEL_NAME: &str = "default";

/// The motion of one joint (= dof) relative to its parent body.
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
    /// Unique point name (`<body>_tip` for body tips).
    pub name: String,
    /// The body (= dof index) carrying the point.
    pub body: usize,
    /// `[x, z]` in the body frame, m.
    pub local: [f64; 2],
}

/// Index form of [`FootSpec`].
#[derive(Clone, Copy, Debug)]
pub struct Foot {
    /// The foot body (dof index; moved by the ankle).
    pub foot: usize,
    /// The toe segment, or `foot` itself for a rigid foot without a toe joint ([`Foot::has_toe`]).
    pub toe: usize,
    /// Heel contact point on the foot (index into [`Model::points`]).
    pub heel: usize,
    /// Ball contact point on the foot, at the toe joint (index into [`Model::points`]).
    pub ball: usize,
    /// Toe-tip contact point on the toe segment, or on the foot without one (index into [`Model::points`]).
    pub toe_tip: usize,
}

impl Foot {
    /// True if the foot has a toe segment (a toe joint); false for a rigid foot, whose toe tip is on the foot.
    #[inline]
    pub fn has_toe(&self) -> bool {
        self.toe != self.foot
    }
}

/// The model: read-only after construction; the dynamics workspaces (`dynamics::Data`) live one layer up.
/// Every `Vec` below has one entry per dof / body `i` (q order) unless it says otherwise.
#[derive(Clone, Debug)]
pub struct Model {
    /// The spec's `name` (also the URDF robot name).
    pub name: String,
    /// Where it came from (a path, or `default`), used in error messages.
    pub source: String,
    /// Number of degrees of freedom (= moving bodies = length of q).
    pub nv: usize,
    /// Magnitude of gravity along −z, m/s².
    pub gravity: f64,
    /// True if q starts with the planar base `[base_x, base_z, base_pitch]`.
    pub floating_base: bool,
    /// Parent body of body `i` ([`NONE`] for the world); `parent[i] < i`.
    pub parent: Vec<usize>,
    /// Joint type of dof `i`.
    pub joint_kind: Vec<JointKind>,
    /// Joint location in the parent body's frame (world frame if the parent is the world), m.
    pub joint_origin: Vec<[f64; 2]>,
    /// Joint name of dof `i`.
    pub joint_name: Vec<String>,
    /// The paper's joint number (Fig. 3) where the file gives one.
    pub paper_number: Vec<Option<u32>>,
    /// Viscous friction d_i, N·m·s/rad (0 for base joints).
    pub damping: Vec<f64>,
    /// Lower position limit, rad (m for a prismatic joint); −∞ for base joints.
    pub lower: Vec<f64>,
    /// Upper position limit, rad (m for a prismatic joint); +∞ for base joints.
    pub upper: Vec<f64>,
    /// Torque limit, N·m (infinite for base joints).
    pub effort: Vec<f64>,
    /// False for the three base joints of a floating base.
    pub actuated: Vec<bool>,
    /// Name of body `i`.
    pub body_name: Vec<String>,
    /// The paper's link length l_i, m (1 for the massless base links).
    pub length: Vec<f64>,
    /// Mass, kg (0 for the massless base links).
    pub mass: Vec<f64>,
    /// Centre of mass `[x, z]` in the body frame, m.
    pub com: Vec<[f64; 2]>,
    /// Rotational inertia about the CoM, kg·m².
    pub inertia: Vec<f64>,
    /// Link tip `[x, z]` in the body frame, m.
    pub tip: Vec<[f64; 2]>,
    /// Bodies declared in the file (false for the massless base links).
    pub real_body: Vec<bool>,
    /// Named points: every real body's tip `<body>_tip` (in body order), then the file's points.
    pub points: Vec<Point>,
    /// Right and left foot (in that order, see `dynamics::contact::Side::index`), for a biped.
    pub feet: Option<[Foot; 2]>,
    /// Head body and head-tip point index.
    pub head: Option<(usize, usize)>,
    /// Children lists (derived from `parent`).
    pub children: Vec<Vec<usize>>,
    /// Strict ancestors of every dof, flattened (parent first): `ancestors[ancestor_start[i]..ancestor_start[i+1]]`.
    pub ancestors: Vec<usize>,
    /// Start of each dof's slice in [`Model::ancestors`] (nv + 1 entries).
    pub ancestor_start: Vec<usize>,
    /// The validated source, kept for echoing and export.
    pub spec: ModelSpec,
}

impl Model {
    /// Loads `default` (the bundled humanoid) or a model file path, validated as by [`Model::from_spec`].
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

    /// Parses and validates model JSON (structure and values, see [`Model::from_spec`]); `file` names the source
    /// in error messages.
    pub fn from_json(file: &str, text: &str) -> Result<Model> {
        let spec: ModelSpec = crate::error::from_json_str(file, text)?;
        Model::from_spec(file, spec)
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

    /// The reference angle of dof `i` (rad, or m): 0, or the nearer limit where 0 is outside the joint's limits
    /// (iCub's elbow, limits [0.26, 1.85]). Joints a posture does not name take it, and so does the neutral
    /// configuration (the MJCF keyframe): every configuration the tool builds is inside the limits, so that the
    /// one limit check of a posture ([`crate::posture::PostureSpec::validate`]) holds everywhere. 0 for base dofs.
    pub fn rest_angle(&self, i: usize) -> f64 {
        if self.actuated[i] && self.lower[i] <= self.upper[i] {
            0.0_f64.clamp(self.lower[i], self.upper[i])
        } else {
            0.0
        }
    }

    /// Number of actuated joints.
    pub fn n_actuated(&self) -> usize {
        self.actuated.iter().filter(|a| **a).count()
    }

    /// Foot contact point indices (heel, ball, toe tip of each foot); empty without feet.
    pub fn contact_point_indices(&self) -> impl Iterator<Item = usize> + '_ {
        self.feet
            .iter()
            .flat_map(|f| f.iter().flat_map(|ft| [ft.heel, ft.ball, ft.toe_tip]))
    }
}
