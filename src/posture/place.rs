//! Base placement: a posture's support foot put on the ground, the nominal q of a problem, and q written back
//! out as a posture.

use super::{BasePose, PostureSpec, BASE_PITCH, BASE_X, WAIST_HEIGHT};
use crate::dynamics::contact::Contact;
use crate::dynamics::{kinematics, Data};
use crate::model::Model;
use crate::terrain::TerrainSpec;
use std::collections::BTreeMap;

/// Sets the floating base of `q` (q order; the actuated joints are kept) so that the support body is level
/// (world pitch 0) and its contact reference point (ball for `surface`, toe tip for `toe`/`toe_tip`, heel for
/// `heel`) sits at the world origin. Without a support contact the base is zeroed.
pub fn place_on_ground(model: &Model, q: &mut [f64], support: Option<&Contact>) {
    let mut d = Data::new(model);
    q[BASE_X] = 0.0;
    q[WAIST_HEIGHT] = 0.0;
    q[BASE_PITCH] = 0.0;
    let Some(c) = support else { return };
    let (body, point) = c.body_and_point(model);
    kinematics::forward_kinematics(model, &mut d, q);
    q[BASE_PITCH] = -d.angle[body];
    kinematics::forward_kinematics(model, &mut d, q);
    let p = d.point_position(model, point);
    q[BASE_X] = -p[0];
    q[WAIST_HEIGHT] = -p[1];
}

/// The nominal configuration (q order) of a posture: [`PostureSpec::to_q`], and when the posture gives no base
/// pose, the support foot's reference point moved from the origin to world x = `support_x` (m, the
/// `optimize.stance.support_x` of the problem) on the terrain's height there. Assumes
/// [`PostureSpec::validate`] passed.
pub fn nominal_q(model: &Model, posture: &PostureSpec, terrain: &TerrainSpec, support_x: f64) -> Vec<f64> {
    // `to_q` has already placed the support foot at the origin (see `place_on_ground`).
    let mut q = posture.to_q(model);
    if model.floating_base && posture.base.is_none() {
        q[BASE_X] += support_x;
        q[WAIST_HEIGHT] += terrain.height(support_x);
    }
    q
}

/// Inverse of [`PostureSpec::to_q`]: a posture with every actuated joint (rad) and, for a floating base, the
/// base pose written out; `contacts` is its contact state, support foot first.
pub fn posture_from_q(model: &Model, q: &[f64], contacts: &[Contact]) -> PostureSpec {
    let joints = (0..model.nv)
        .filter(|&i| model.actuated[i])
        .map(|i| (model.joint_name[i].clone(), q[i]))
        .collect();
    PostureSpec {
        contacts: contacts.to_vec(),
        joints,
        joints_deg: BTreeMap::new(),
        base: model.floating_base.then(|| BasePose {
            x: q[BASE_X],
            z: q[WAIST_HEIGHT],
            pitch: q[BASE_PITCH],
        }),
        waist_ratio: None,
        stance_length: None,
    }
}
