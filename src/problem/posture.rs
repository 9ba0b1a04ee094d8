//! A posture: joint angles by name, the base pose, and the contact state.

use crate::dynamics::contact::Contact;
use crate::dynamics::{kinematics, Data};
use crate::error::{from_json_str, read_file, Error, Result};
use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Pose of a floating base (the root body's joint): x, z in m, pitch in rad.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BasePose {
    pub x: f64,
    pub z: f64,
    pub pitch: f64,
}

/// The `posture` section (also the format of a `--posture FILE`).
#[derive(Clone, Debug, Default, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct PostureSpec {
    /// Contact state, support foot first: `[{"side": "right", "kind": "surface"}, …]`. Kinds: `surface`,
    /// `toe` (toe segment flat, the paper's Fig. 4b), `toe_tip`, `heel`. Empty for a fixed-base model.
    pub contacts: Vec<Contact>,
    /// Actuated joint angles by name, rad. Joints not named are 0.
    pub joints: BTreeMap<String, f64>,
    /// The same in degrees (a joint may appear in one of the two maps only).
    pub joints_deg: BTreeMap<String, f64>,
    /// Base pose. Default: placed so that the support body is level and its contact reference point (ball for
    /// `surface`, toe tip for `toe`/`toe_tip`, heel for `heel`) is at the origin, on the ground z = 0.
    pub base: Option<BasePose>,
}

impl PostureSpec {
    /// Reads a posture file.
    pub fn load(path: &std::path::Path) -> Result<PostureSpec> {
        let file = path.display().to_string();
        from_json_str(&file, &read_file(path)?)
    }

    /// Checks names, values and limits; `prefix` is the JSON path of this section.
    pub fn validate(&self, model: &Model, file: &str, prefix: &str) -> Result<()> {
        let allowed = || model.actuated_joint_list();
        for (map, key, to_rad) in [
            (&self.joints, "joints", 1.0),
            (&self.joints_deg, "joints_deg", std::f64::consts::PI / 180.0),
        ] {
            for (name, &v) in map {
                let field = format!("{prefix}.{key}.{name}");
                let Some(i) = model.joint_index(name).filter(|&i| model.actuated[i]) else {
                    return Err(Error::invalid(
                        file,
                        field,
                        format!("unknown joint {name:?}; expected one of {}", allowed()),
                    ));
                };
                if key == "joints_deg" && self.joints.contains_key(name) {
                    return Err(Error::invalid(
                        file,
                        field,
                        "the joint is also given in `joints`; give it once",
                    ));
                }
                let r = v * to_rad;
                if !r.is_finite() || r < model.lower[i] - 1e-12 || r > model.upper[i] + 1e-12 {
                    return Err(Error::invalid(
                        file,
                        field,
                        format!(
                            "{v} is outside the joint limits [{}, {}] rad",
                            model.lower[i], model.upper[i]
                        ),
                    ));
                }
            }
        }
        if let Some(b) = &self.base {
            if !model.floating_base {
                return Err(Error::invalid(
                    file,
                    format!("{prefix}.base"),
                    "the model has a fixed base",
                ));
            }
            for (k, v) in [("x", b.x), ("z", b.z), ("pitch", b.pitch)] {
                if !v.is_finite() {
                    return Err(Error::invalid(
                        file,
                        format!("{prefix}.base.{k}"),
                        format!("must be finite (got {v})"),
                    ));
                }
            }
        }
        if !self.contacts.is_empty() && model.feet.is_none() {
            return Err(Error::invalid(
                file,
                format!("{prefix}.contacts"),
                "the model declares no feet",
            ));
        }
        if model.floating_base && self.contacts.is_empty() {
            return Err(Error::invalid(
                file,
                format!("{prefix}.contacts"),
                "a floating-base model needs a support contact, e.g. [{\"side\": \"right\", \"kind\": \"surface\"}]",
            ));
        }
        for (k, c) in self.contacts.iter().enumerate() {
            c.check(model, file, &format!("{prefix}.contacts[{k}].kind"))?;
        }
        if self.contacts.len() > 2 {
            return Err(Error::invalid(
                file,
                format!("{prefix}.contacts"),
                "at most two contacts (one per foot)",
            ));
        }
        if self.contacts.len() == 2 && self.contacts[0].side == self.contacts[1].side {
            return Err(Error::invalid(
                file,
                format!("{prefix}.contacts"),
                "the two contacts must be on different feet",
            ));
        }
        Ok(())
    }

    /// The configuration vector (q order). Assumes [`PostureSpec::validate`] passed.
    pub fn to_q(&self, model: &Model) -> Vec<f64> {
        let mut q = vec![0.0; model.nv];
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
                q[0] = b.x;
                q[1] = b.z;
                q[2] = b.pitch;
            }
            None => place_on_ground(model, &mut q, self.contacts.first()),
        }
        q
    }
}

/// Sets the base so that the support body is level and its reference point sits at the origin.
pub fn place_on_ground(model: &Model, q: &mut [f64], support: Option<&Contact>) {
    let mut d = Data::new(model);
    q[0] = 0.0;
    q[1] = 0.0;
    q[2] = 0.0;
    let Some(c) = support else { return };
    let (body, point) = c.body_and_point(model);
    kinematics::forward_kinematics(model, &mut d, q);
    q[2] = -d.angle[body];
    kinematics::forward_kinematics(model, &mut d, q);
    let p = d.point_position(model, point);
    q[0] = -p[0];
    q[1] = -p[1];
}

/// Inverse of [`PostureSpec::to_q`]: a posture with every actuated joint and the base written out.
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
            x: q[0],
            z: q[1],
            pitch: q[2],
        }),
    }
}
