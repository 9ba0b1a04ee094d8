//! Size bounds and physical plausibility of a model, beyond the per-field checks of [`super::Model::from_spec`].
//! Every error names the model file (exit 2).
//!
//! * At most [`MAX_BODIES`] bodies, [`MAX_JOINTS`] joints and [`MAX_POINTS`] points (work grows as bodies²).
//! * Masses in (0, [`MAX_MASS`]] kg, inertias in (0, [`MAX_INERTIA`]] kg·m², lengths in (0, [`MAX_LENGTH`]] m,
//!   efforts ≤ [`MAX_EFFORT`] N·m, damping ≤ [`MAX_DAMPING`] N·m·s/rad, gravity ≤ [`MAX_GRAVITY`] m/s².
//! * Every named point, tip, centre of mass and child-joint origin within [`reach`] of its body's frame origin:
//!   max(3 × length, 0.3 m).
//!
//! The geometry of a biped at its neutral posture (feet below the hips, a positive standing height) needs
//! forward kinematics and is checked one layer up, by `dynamics::configuration::check_standing`.

use super::ModelSpec;
use crate::error::{Error, Result};

/// Most bodies in a model file.
pub const MAX_BODIES: usize = 256;
/// Most joints in a model file.
pub const MAX_JOINTS: usize = 256;
/// Most named points in a model file.
pub const MAX_POINTS: usize = 1024;
/// Largest body mass, kg.
pub const MAX_MASS: f64 = 1e5;
/// Largest body rotational inertia, kg·m².
pub const MAX_INERTIA: f64 = 1e5;
/// Largest link length, m.
pub const MAX_LENGTH: f64 = 100.0;
/// Largest joint effort (torque) limit, N·m.
pub const MAX_EFFORT: f64 = 1e7;
/// Largest joint viscous friction, N·m·s/rad.
pub const MAX_DAMPING: f64 = 1e7;
/// Largest gravity magnitude, m/s².
pub const MAX_GRAVITY: f64 = 1000.0;

/// How far from its body's frame origin a point of the body may lie, m: max(3 × length, 0.3).
pub fn reach(length: f64) -> f64 {
    (3.0 * length).max(0.3)
}

/// Counts and magnitudes, checked on the spec before the tree is built.
pub fn check_spec(file: &str, spec: &ModelSpec) -> Result<()> {
    let bad = |field: String, msg: String| Error::invalid(file, field, msg);
    for (f, n, max) in [
        ("bodies", spec.bodies.len(), MAX_BODIES),
        ("joints", spec.joints.len(), MAX_JOINTS),
        ("points", spec.points.len(), MAX_POINTS),
    ] {
        if n > max {
            return Err(bad(f.into(), format!("at most {max} are allowed (got {n})")));
        }
    }
    if spec.gravity > MAX_GRAVITY {
        return Err(bad(
            "gravity".into(),
            format!(
                "must be in [0, {MAX_GRAVITY}] m/s² (got {})",
                crate::error::num(spec.gravity)
            ),
        ));
    }
    let range = |field: String, v: f64, max: f64, unit: &str| -> Result<()> {
        if v > max {
            return Err(bad(field, format!("must be ≤ {max:e} {unit} (got {v:e})")));
        }
        Ok(())
    };
    for (k, b) in spec.bodies.iter().enumerate() {
        range(format!("bodies[{k}].mass"), b.mass, MAX_MASS, "kg")?;
        range(format!("bodies[{k}].inertia"), b.inertia, MAX_INERTIA, "kg·m²")?;
        range(format!("bodies[{k}].length"), b.length, MAX_LENGTH, "m")?;
    }
    for (k, j) in spec.joints.iter().enumerate() {
        range(format!("joints[{k}].effort"), j.effort, MAX_EFFORT, "N·m")?;
        range(format!("joints[{k}].damping"), j.damping, MAX_DAMPING, "N·m·s/rad")?;
    }
    let length_of = |name: &str| spec.bodies.iter().find(|b| b.name == name).map(|b| b.length);
    let near = |field: String, body: &str, v: [f64; 2]| -> Result<()> {
        // A length that is not positive is rejected by the field check that follows.
        let Some(len) = length_of(body).filter(|l| l.is_finite() && *l > 0.0) else {
            return Ok(());
        };
        let d = v[0].hypot(v[1]);
        if d.is_finite() && d > reach(len) {
            return Err(bad(
                field,
                format!(
                    "{v:?} is {d:.3} m from the origin of body {body:?}; a point of a body of length {len} m must lie \
                     within max(3 × length, 0.3 m) = {:.3} m of it",
                    reach(len)
                ),
            ));
        }
        Ok(())
    };
    for (k, b) in spec.bodies.iter().enumerate() {
        near(format!("bodies[{k}].tip"), &b.name, b.tip)?;
        near(format!("bodies[{k}].com"), &b.name, b.com)?;
    }
    for (k, j) in spec.joints.iter().enumerate() {
        near(format!("joints[{k}].origin"), &j.parent, j.origin)?;
    }
    for (k, p) in spec.points.iter().enumerate() {
        near(format!("points[{k}].position"), &p.body, p.position)?;
    }
    Ok(())
}
