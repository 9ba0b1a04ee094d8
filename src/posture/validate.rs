//! [`PostureSpec::validate`]: joint names, values and limits, the base pose, the contact state.

use super::PostureSpec;
use crate::error::{Error, Result};
use crate::model::Model;

impl PostureSpec {
    /// Checks joint names, values (rad, within the model's limits), the base pose (finite, floating base only)
    /// and the contact state (at most one contact per foot, a support contact for a floating base); `file`
    /// names the file and `prefix` is the JSON path of this section in errors.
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
        self.validate_derive(file, prefix)?;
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
                        format!("must be finite (got {})", crate::error::num(v)),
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

    /// `waist_ratio` in [0.5, 1] and `stance_length` in [−1, 1] m, and only on a derived posture.
    fn validate_derive(&self, file: &str, prefix: &str) -> Result<()> {
        for (key, v, lo, hi, unit) in [
            ("waist_ratio", self.waist_ratio, 0.5, 1.0, ""),
            ("stance_length", self.stance_length, -1.0, 1.0, " m"),
        ] {
            let Some(v) = v else { continue };
            let field = format!("{prefix}.{key}");
            if !self.is_derived() {
                return Err(Error::invalid(
                    file,
                    field,
                    "applies only to a derived posture (one without joints, joints_deg and base); remove it or the \
                     joint angles",
                ));
            }
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(Error::invalid(
                    file,
                    field,
                    format!("must be in [{lo}, {hi}]{unit} (got {})", crate::error::num(v)),
                ));
            }
        }
        Ok(())
    }
}
