//! Zero-moment point, from the model's momentum rate or from contact forces.
//!
//! Both reduce to the ground-reaction wrench `W = (n_O, F_x, F_z)` (world, moment about the origin about +y); the
//! ZMP on the horizontal plane z = h is the point where W has no moment: `x = (h F_x − n_O) / F_z`.

use super::rnea::rnea;
use super::spatial::Force;
use super::Data;
use crate::model::{Model, NONE};

/// ZMP x on the plane `z = h` for wrench `w`; `None` when the normal force `F_z ≤ 0` (no support, ZMP undefined).
pub fn zmp_of_wrench(w: Force, h: f64) -> Option<f64> {
    if w.z > 0.0 {
        Some((h * w.x - w.n) / w.z)
    } else {
        None
    }
}

/// Ground-reaction wrench needed for joint accelerations `qdd`: the total rate of change of spatial momentum minus
/// the gravity wrench (`Σ I_i a_i + v_i ×* I_i v_i` with the gravity base acceleration). Runs RNEA.
pub fn required_wrench(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) -> Force {
    rnea(model, data, q, qd, qdd, &[]);
    let mut w = Force::ZERO;
    for i in 0..model.nv {
        if model.parent[i] == NONE {
            w = w + data.f[i];
        }
    }
    w
}

/// ZMP on plane `z = h` from accelerations (the momentum-rate form).
pub fn zmp_from_accelerations(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    h: f64,
) -> Option<f64> {
    zmp_of_wrench(required_wrench(model, data, q, qd, qdd), h)
}

/// Centre of pressure on plane `z = h` of point forces `(position, force)` (world): the ZMP from contact forces.
pub fn zmp_from_contact_forces(forces: &[([f64; 2], [f64; 2])], h: f64) -> Option<f64> {
    let w = forces.iter().fold(Force::ZERO, |w, (p, f)| w + Force::at_point(*p, *f));
    zmp_of_wrench(w, h)
}
