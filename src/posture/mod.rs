//! The posture layer: a posture spec (joint angles by name, the base pose, the contact state), its validation,
//! and the configuration vector q it stands for — including the nominal q of a problem ([`nominal_q`]: the file's
//! posture with its support foot placed on the terrain).
//!
//! Sits above the dynamics (it places the base by forward kinematics) and below the manipulability index and
//! the optimiser; it imports neither these nor the problem file.

pub mod derive;
mod place;
mod validate;

use crate::dynamics::contact::Contact;
use crate::error::{from_json_str, read_file, Result};
use crate::model::Model;
pub use place::{nominal_q, place_on_ground, posture_from_q};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// q index of a floating base's x (world, m).
pub const BASE_X: usize = 0;
/// q index of a floating base's z (world, m): the hip point's height, called the waist height in the optimiser
/// (`optimize.waist_height`, seeds' `waist_height`) and in sweeps.
pub const WAIST_HEIGHT: usize = 1;
/// q index of a floating base's pitch (rad, about +y: positive turns +z towards +x).
pub const BASE_PITCH: usize = 2;

/// Pose of a floating base (the root body's joint): x, z in m, pitch in rad.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BasePose {
    /// World x of the base (hip point), m.
    pub x: f64,
    /// World z of the base (hip point: the waist height), m.
    pub z: f64,
    /// Base pitch about +y, rad.
    pub pitch: f64,
}

/// The `posture` section (also the format of a `--posture FILE`).
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct PostureSpec {
    /// Contact state, support foot first: `[{"side": "right", "kind": "surface"}, …]`. Kinds: `surface`,
    /// `toe` (toe segment flat, the paper's Fig. 4b), `toe_tip`, `heel`. Empty for a fixed-base model.
    pub contacts: Vec<Contact>,
    /// Actuated joint angles by name, rad. Joints not named are 0, or the nearer limit where 0 is outside their
    /// limits (`Model::rest_angle`).
    pub joints: BTreeMap<String, f64>,
    /// The same in degrees (a joint may appear in one of the two maps only).
    pub joints_deg: BTreeMap<String, f64>,
    /// Base pose. Default: placed so that the support body is level and its contact reference point (ball for
    /// `surface`, toe tip for `toe`/`toe_tip`, heel for `heel`) is at the origin, on the ground z = 0.
    pub base: Option<BasePose>,
    /// Only for a derived posture (no joint angle given, see [`derive`]): the hip joints' height above the soles
    /// over the leg length L (1 = straight legs). Default [`DEFAULT_WAIST_RATIO`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waist_ratio: Option<f64>,
    /// Only for a derived posture: ankle x of the second foot minus the support foot's, m. Default half of
    /// `gait.step_length`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stance_length: Option<f64>,
}

/// Default [`PostureSpec::waist_ratio`] of a derived posture: the hips at 92 % of the leg length (knees bent by
/// about 0.8 rad on a leg of two equal segments), low enough for the gait's steps and swing.
pub const DEFAULT_WAIST_RATIO: f64 = 0.92;

impl PostureSpec {
    /// True when the posture names no joint angle and no base pose: the tool derives it ([`derive`]).
    pub fn is_derived(&self) -> bool {
        self.joints.is_empty() && self.joints_deg.is_empty() && self.base.is_none()
    }
}

impl PostureSpec {
    /// Reads a posture file (JSON, the format of the `posture` section); not validated.
    pub fn load(path: &std::path::Path) -> Result<PostureSpec> {
        let file = path.display().to_string();
        from_json_str(&file, &read_file(path)?)
    }

    /// The configuration vector (q order: base x, z in m and pitch in rad for a floating base, then the joints in
    /// rad); without a base pose the support foot is placed at the origin ([`place_on_ground`]). Assumes
    /// [`PostureSpec::validate`] passed.
    pub fn to_q(&self, model: &Model) -> Vec<f64> {
        let mut q: Vec<f64> = (0..model.nv).map(|i| model.rest_angle(i)).collect();
        for (name, &v) in &self.joints {
            if let Some(i) = model.joint_index(name) {
                q[i] = v;
            }
        }
        for (name, &v) in &self.joints_deg {
            if let Some(i) = model.joint_index(name) {
                q[i] = v.to_radians();
            }
        }
        if !model.floating_base {
            return q;
        }
        match self.base {
            Some(b) => {
                q[BASE_X] = b.x;
                q[WAIST_HEIGHT] = b.z;
                q[BASE_PITCH] = b.pitch;
            }
            None => place_on_ground(model, &mut q, self.contacts.first()),
        }
        q
    }
}
