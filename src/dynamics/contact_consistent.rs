//! The contact-consistent solve: joint torques that realise a required ground wrench through the feet in
//! support (used by the gait plan's feed-forward and by the controller's gravity compensation).
//!
//! Frames: world, x forward, z up; forces in N, moments in N·m about the world origin (see [`super::spatial`]).

use super::{Data, Force};
use crate::model::{Model, NONE};

/// Below this vertical wrench force (N) the centres of pressure are not shifted: the moment cannot be balanced
/// by moving them, and the foot centres are used as they are.
pub const MIN_VERTICAL_FORCE: f64 = 1e-12;

/// Contact-consistent joint torques for a required ground wrench: `τ = τ_rnea − Σ_s J_sᵀ F_s`, where the ground
/// wrench `w` (world, moment about the origin: what the contacts must supply, e.g. the root force of RNEA) is
/// shared by the feet with `weights` (right, left; Σ = 1); foot s carries the force `w_s·(w.x, w.z)` at a point
/// of its sole, the foot centres (mid heel–toe tip, at the current kinematics in `data`) shifted by one common
/// offset so that the moments add up to `w.n`. Writes `out` (nv; base rows are left as computed, ≈ 0) and
/// returns the largest |base row| (the static/dynamic consistency residual, N or N·m). Allocation-free.
pub fn contact_consistent(
    model: &Model,
    data: &Data,
    tau_rnea: &[f64],
    w: Force,
    weights: [f64; 2],
    out: &mut [f64],
) -> f64 {
    out.copy_from_slice(tau_rnea);
    let Some(feet) = model.feet else {
        return 0.0;
    };
    let mut c = [[0.0; 2]; 2];
    for s in 0..2 {
        let h = data.point_position(model, feet[s].heel);
        let t = data.point_position(model, feet[s].toe_tip);
        c[s] = [0.5 * (h[0] + t[0]), 0.5 * (h[1] + t[1])];
    }
    let mut shift = 0.0;
    if w.z.abs() > MIN_VERTICAL_FORCE {
        let mut acc = 0.0;
        for s in 0..2 {
            acc += weights[s] * (c[s][1] * w.x - c[s][0] * w.z);
        }
        shift = (acc - w.n) / w.z;
    }
    for s in 0..2 {
        if weights[s] == 0.0 {
            continue;
        }
        let p = [c[s][0] + shift, c[s][1]];
        let f = Force::at_point(p, [weights[s] * w.x, weights[s] * w.z]);
        let mut j = feet[s].foot;
        while j != NONE {
            out[j] -= data.s[j].dot(f);
            j = model.parent[j];
        }
    }
    (0..model.nv)
        .filter(|&i| !model.actuated[i])
        .map(|i| out[i].abs())
        .fold(0.0, f64::max)
}
