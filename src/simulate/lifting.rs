//! The `visual_lifting` controller mode: Eq. 27 is what holds the head up.
//!
//! Torque law on every actuated joint i:
//!
//! `τ_i = kp_i (q_ref,i − q_i) + kd_i (q̇_ref,i − q̇_i) + m_i τ_ff,i + τ_h,i`, clamped to the joint's `effort`,
//!
//! * q_ref: the gait's joint references (the posture's, from the whole-body IK of the plan: they are not
//!   corrected for the sag, so the PD pulls towards the posture and gravity pulls the head below it);
//! * kp, kd: the group gains, except the `compliant` joints (default the knees), whose kp is scaled by the
//!   one factor s that makes the effective vertical stiffness of the joint PD at the head, k_PD,z = 1/C_zz,
//!   C = J_h K⁻¹ J_hᵀ, equal `head_stiffness_target` at the first plan sample (kd scaled by √s, which keeps
//!   the damping ratio of each joint);
//! * m_i = 0 on the chain from the support to the head: the ancestors of the head (trunk, neck) and of every
//!   foot that carries planned load (weight > 0: the stance leg, both legs in double support); m_i = 1
//!   elsewhere (the swing leg in flight and the arms keep the plan's inverse-dynamics feed-forward, so the
//!   swing foot still reaches its footstep);
//! * τ_h = J_hᵀ K_p δψ: the head error to a target of constant height above the support ground (the posture's
//!   head height above the ground level of the plan) whose x advances with the walk, see [`super::controller`].
//!
//! With no gravity feed-forward on the chain, the weight is carried by PD deflection: the head sits below its
//! target by about δz ≈ F_eq / (k_PD,z + k_z), F_eq the weight carried by the compliant joints, so k_z changes
//! the head height (and the waist height) when k_PD,z is of the order of k_z.

use super::controller::Controller;
use super::walk::WalkResult;
use crate::dynamics::contact::Side;
use crate::dynamics::{kinematics, Data, Force};
use crate::error::{Error, Result};
use crate::gait::plan::Phase;
use crate::model::{Model, NONE};

/// Planned load weight below which a leg counts as (partly) swinging, see [`load_share`].
pub const LOAD_RAMP: f64 = 0.3;

/// How much a leg with planned load weight `w` is treated as support: 0 (swing: stiff group gains, the
/// plan's feed-forward, joint-space hip reference) … 1 (support: compliant gains, no feed-forward, the hip
/// holding the waist pitch), a smoothstep of w / [`LOAD_RAMP`] (so the gains, references and feed-forward
/// change continuously through the double support).
pub fn load_share(w: f64) -> f64 {
    let u = (w / LOAD_RAMP).clamp(0.0, 1.0);
    u * u * (3.0 - 2.0 * u)
}

/// Head-tip (x, z) Jacobian columns over the support chain with the support body fixed, into `jx`, `jz` (nv;
/// 0 off the chain and on unactuated dofs). `data` holds the kinematics.
pub fn head_jacobian(model: &Model, data: &Data, support_body: usize, jx: &mut [f64], jz: &mut [f64]) {
    jx.fill(0.0);
    jz.fill(0.0);
    let Some((head_body, head_point)) = model.head else {
        return;
    };
    let ph = data.point_position(model, head_point);
    let (fx, fz) = (Force::at_point(ph, [1.0, 0.0]), Force::at_point(ph, [0.0, 1.0]));
    for (start, sign) in [(head_body, 1.0), (support_body, -1.0)] {
        let mut j = start;
        while j != NONE {
            if model.actuated[j] {
                jx[j] += sign * data.s[j].dot(fx);
                jz[j] += sign * data.s[j].dot(fz);
            }
            j = model.parent[j];
        }
    }
}

/// k_PD,z = 1/C_zz, C = J_h K⁻¹ J_hᵀ over the support chain (support foot `side` fixed), N/m. A chain joint with
/// kp = 0 and a nonzero column makes it 0. Allocation-free given the scratch `jx`, `jz` (nv).
pub fn head_vertical_stiffness(
    model: &Model,
    data: &Data,
    side: Side,
    kp: &[f64],
    jx: &mut [f64],
    jz: &mut [f64],
) -> f64 {
    let Some(feet) = model.feet else {
        return f64::NAN;
    };
    head_jacobian(model, data, feet[side.index()].foot, jx, jz);
    let mut c = 0.0;
    for i in 0..model.nv {
        if jz[i] != 0.0 {
            if kp[i] <= 0.0 {
                return 0.0;
            }
            c += jz[i] * jz[i] / kp[i];
        }
    }
    if c > 0.0 {
        1.0 / c
    } else {
        f64::INFINITY
    }
}

/// In `visual_lifting` mode, checks that the model has the two three-joint legs the squat needs
/// ([`super::squat`]); nothing in `tracking` mode.
pub fn prepare(ctrl: &Controller, file: &str) -> Result<()> {
    if ctrl.lifting_mode && !ctrl.squat.valid {
        return Err(Error::invalid(
            file,
            "simulation.control.mode",
            "visual_lifting needs two legs of three actuated joints (hip, knee, ankle) between the base and each foot",
        ));
    }
    Ok(())
}

/// Running mean of k_PD,z over a walk's output samples (allocation-free per sample).
pub struct StiffnessMeter {
    jx: Vec<f64>,
    jz: Vec<f64>,
    sum: f64,
    n: usize,
}

impl StiffnessMeter {
    pub fn new(nv: usize) -> Self {
        StiffnessMeter {
            jx: vec![0.0; nv],
            jz: vec![0.0; nv],
            sum: 0.0,
            n: 0,
        }
    }
    /// Adds k_PD,z at the kinematics in `data` with foot `side` in support: the diagonal group gains' in
    /// `tracking` mode, the squat-softened chain's (the last control step's) in `visual_lifting`.
    pub fn sample(&mut self, model: &Model, data: &Data, side: Side, ctrl: &Controller) {
        let k = if ctrl.lifting_mode {
            ctrl.squat.k_pd
        } else {
            head_vertical_stiffness(model, data, side, &ctrl.gains.kp, &mut self.jx, &mut self.jz)
        };
        if k.is_finite() {
            self.sum += k;
            self.n += 1;
        }
    }
    /// Mean, N/m (NaN before any sample).
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            self.sum / self.n as f64
        }
    }
}

/// Means over the surface-contact samples (single support, support foot flat, other foot in the air) of a walk.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SurfaceMeans {
    /// |ψ_d − ψ| (head-tip position error), m.
    pub head_error: f64,
    /// ψ_d,z − ψ_z (positive: the head below its target), m.
    pub head_sag: f64,
    /// Waist (base body origin) height above the terrain under the support foot, m.
    pub waist_height: f64,
    pub drmsi: f64,
    pub count: usize,
}

/// [`SurfaceMeans`] of a run (the samples the summary's `drmsi.surface_contact` is taken over).
pub fn surface_means(model: &Model, r: &WalkResult) -> SurfaceMeans {
    use super::contact::FootState;
    let waist = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(0);
    let c = |n: &str| r.column(n).expect("walk column");
    let (ex, ez, plane, d) = (c("head_err_x"), c("head_err_z"), c("zmp_plane_z"), c("drmsi"));
    let w = r.columns.len();
    let mut data = Data::new(model);
    let mut q = vec![0.0; model.nv];
    let (mut n, mut he, mut sag, mut wh, mut dr, mut nd) = (0usize, 0.0, 0.0, 0.0, 0.0, 0usize);
    for (i, m) in r.meta.iter().enumerate() {
        let s = m.support.index();
        if !(m.phase == Phase::Single && m.states[s] == FootState::Surface && m.states[1 - s] == FootState::None) {
            continue;
        }
        let row = &r.rows[i * w..(i + 1) * w];
        q.copy_from_slice(&row[1..1 + model.nv]);
        kinematics::forward_kinematics(model, &mut data, &q);
        n += 1;
        he += row[ex].hypot(row[ez]);
        sag += row[ez];
        wh += data.origin[waist][1] - row[plane];
        if row[d].is_finite() {
            dr += row[d];
            nd += 1;
        }
    }
    let k = n.max(1) as f64;
    SurfaceMeans {
        head_error: he / k,
        head_sag: sag / k,
        waist_height: wh / k,
        drmsi: dr / nd.max(1) as f64,
        count: n,
    }
}
