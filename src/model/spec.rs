//! The model file format (JSON). Every field is documented with its unit; unknown fields are rejected.
//!
//! Frames: each body has a frame whose origin is its parent joint; at q = 0 every body frame is aligned with the
//! world (x forward, z up). Points (`com`, `tip`, joint `origin`, named points) are `[x, z]` in metres in the frame
//! of the body they belong to (a joint's `origin` is in its parent body's frame).

use serde::{Deserialize, Serialize};

/// A whole model file.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// A JSON Schema reference for editors (e.g. `"../../schemas/model.schema.json"`); ignored.
    #[serde(rename = "$schema", default, skip_serializing_if = "Option::is_none")]
    pub schema: Option<String>,
    /// Short identifier, used in outputs and as the URDF robot name.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Assumptions made where the source (the paper) is silent; echoed by `model show`.
    #[serde(default)]
    pub assumptions: Vec<String>,
    /// Magnitude of gravity along −z, m/s². Default 9.81.
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// How the tree is attached to the world.
    pub base: BaseSpec,
    /// The bodies (links), each with its mass properties; names unique.
    pub bodies: Vec<BodySpec>,
    /// The joints, one per body except a floating root; each names its parent and child body.
    pub joints: Vec<JointSpec>,
    /// Named points (frames) on bodies: contact points, the head tip, markers.
    #[serde(default)]
    pub points: Vec<PointSpec>,
    /// The two feet of a biped (needed for contact states); absent for manipulators.
    #[serde(default)]
    pub feet: Option<FeetSpec>,
    /// The head (the prior task's link); absent for manipulators, whose task point is named in the problem.
    #[serde(default)]
    pub head: Option<HeadSpec>,
    /// Where an imported model came from (`posture-opt import urdf`): the source file, the URDF joint behind each
    /// of our joints with its sign, and the joints locked. Informative for people; read by the Pinocchio check.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub import: Option<ImportSpec>,
}

/// Provenance of an imported model (see `model::import`).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImportSpec {
    /// `urdf`.
    pub format: String,
    /// The source file as given on the command line.
    pub file: String,
    /// The URDF's robot name.
    pub robot: String,
    /// The URDF link that became the floating base body.
    pub base_link: String,
    /// The robot's forward axis in the URDF's root frame (`+x`, `-x`, …), our +x.
    #[serde(default = "plus_x")]
    pub forward: String,
    /// The robot's up axis in the URDF's root frame, our +z.
    #[serde(default = "plus_z")]
    pub up: String,
    /// Largest angle between a kept joint's axis and ±y at the reference posture, rad.
    pub max_tilt: f64,
    /// The tolerance used for that angle (`--tilt-tolerance`), rad.
    pub tilt_tolerance: f64,
    /// Kept joints: our joint = `sign` × the URDF joint of the same name (sign −1 where the URDF axis is −y).
    pub joints: Vec<ImportedJoint>,
    /// Every other movable URDF joint, locked at `value` (rad or m) and folded into the fixed transforms.
    pub locked: Vec<LockedJoint>,
    /// Each of our bodies and the URDF links merged into it.
    pub bodies: Vec<MergedBody>,
}

fn plus_x() -> String {
    "+x".into()
}

fn plus_z() -> String {
    "+z".into()
}

/// A URDF joint kept as one of our joints.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ImportedJoint {
    /// The joint's name (in the URDF and here).
    pub name: String,
    /// Our angle = `sign` × the URDF angle: 1, or −1 where the URDF axis is −y.
    pub sign: f64,
    /// Angle between the joint's axis and ±y at the reference posture, rad.
    pub tilt: f64,
}

/// A movable URDF joint held at a value and folded into the fixed transforms.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LockedJoint {
    /// The URDF joint's name.
    pub name: String,
    /// Its value, rad (m for a prismatic joint).
    pub value: f64,
    /// Why: `not a pitch axis (tilt … rad)`, `--lock`, `prismatic`, `mimics …`.
    pub reason: String,
}

/// One of our bodies and the URDF links rigidly attached in it.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MergedBody {
    /// Our body's name.
    pub body: String,
    /// The URDF links merged into it.
    pub links: Vec<String>,
}

fn default_gravity() -> f64 {
    9.81
}

/// `floating`: the named root body gets three planar base joints `base_x` (prismatic x), `base_z` (prismatic z),
/// `base_pitch` (revolute about +y), in that order, at the front of q. `fixed`: joints may name `world` as parent.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, schemars::JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BaseKind {
    /// Three planar base joints at the front of q.
    Floating,
    /// Attached to the world by joints naming `world` as parent.
    Fixed,
}

/// The `base` section.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// `floating` or `fixed`.
    #[serde(rename = "type")]
    pub kind: BaseKind,
    /// Root body of a floating base (ignored for a fixed base).
    #[serde(default)]
    pub body: Option<String>,
}

/// One body (link).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Unique name (not `world`, `base_x_link` or `base_z_link`).
    pub name: String,
    /// The paper's link length l_i, m (> 0). For a body whose extent is not sagittal (the waist's hip width) it
    /// is informative only; the geometry comes from `tip` and the joint origins.
    pub length: f64,
    /// Mass, kg (> 0).
    pub mass: f64,
    /// Centre of mass `[x, z]` in the body frame, m.
    pub com: [f64; 2],
    /// Rotational inertia about the centre of mass, about +y, kg·m² (> 0).
    pub inertia: f64,
    /// The link tip `[x, z]` in the body frame, m: where its ellipse is drawn and its URDF frame `<name>_tip` sits.
    pub tip: [f64; 2],
    /// Free text (e.g. where the numbers come from).
    #[serde(default)]
    pub note: String,
}

/// Joint type. Sagittal revolute joints rotate about +y.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, schemars::JsonSchema, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum JointType {
    /// Rotation about +y, rad.
    Revolute,
    /// Translation along `axis`, m.
    Prismatic,
}

fn default_joint_type() -> JointType {
    JointType::Revolute
}

/// One joint.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Unique name (not `base_x`, `base_z` or `base_pitch` with a floating base).
    pub name: String,
    /// `revolute` (about +y, rad) or `prismatic` (along `axis`, m). Default `revolute`.
    #[serde(rename = "type", default = "default_joint_type")]
    pub kind: JointType,
    /// Parent body name, or `world` for a fixed-base model.
    pub parent: String,
    /// Child body name (the body this joint moves).
    pub child: String,
    /// Joint location `[x, z]` in the parent body's frame, m.
    pub origin: [f64; 2],
    /// Unit axis `[x, z]` in the parent frame for a prismatic joint.
    #[serde(default)]
    pub axis: Option<[f64; 2]>,
    /// The paper's joint number (Fig. 3), for the right foot as support foot.
    #[serde(default)]
    pub paper_number: Option<u32>,
    /// Viscous friction d_i, N·m·s/rad (≥ 0). Default 0.
    #[serde(default)]
    pub damping: f64,
    /// Lower position limit, rad (or m), `lower ≤ upper`.
    pub lower: f64,
    /// Upper position limit, rad (or m).
    pub upper: f64,
    /// Torque limit, N·m (> 0).
    pub effort: f64,
}

/// A named point (frame) on a body.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// Unique name, not a body's or joint's, not `<body>_tip`.
    pub name: String,
    /// The body carrying it.
    pub body: String,
    /// `[x, z]` in the body frame, m.
    pub position: [f64; 2],
}

/// The `feet` section.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FeetSpec {
    /// The right foot.
    pub right: FootSpec,
    /// The left foot.
    pub left: FootSpec,
}

/// One foot: the foot body, its toe segment if it has one, and three named contact points.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FootSpec {
    /// Foot body (from the ankle).
    pub foot: String,
    /// Toe segment body (hinged at the ball). Absent for a rigid foot without a toe joint (most robots): the
    /// toe tip is then on the foot, and the contact kind `toe` (toe segment flat, foot rolling) does not exist.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub toe: Option<String>,
    /// Name of the heel point (on the foot).
    pub heel: String,
    /// Name of the ball point (on the foot, at the toe joint).
    pub ball: String,
    /// Name of the toe-tip point (on the toe, or on the foot without a toe).
    pub toe_tip: String,
}

/// The `head` section.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HeadSpec {
    /// The head body.
    pub body: String,
    /// Name of the head-tip point (the prior task's point).
    pub point: String,
}
