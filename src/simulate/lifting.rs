//! The `visual_lifting` controller mode: Eq. 27 is what holds the head up.
//!
//! Torque law on every actuated joint: `τ = kp (q_ref − q) + kd (q̇_ref − q̇) + τ_ff' + τ_soft + τ_h`, clamped to
//! the joint's `effort`, with the stiff group gains kp, kd (integrated implicitly by the plant), the plan's
//! feed-forward τ_ff' with its component along each loaded leg's squat direction n removed, the explicit rank-one
//! softening τ_soft that makes the loaded leg soft along n only (k_PD,z at the head = `head_stiffness_target`),
//! and τ_h = J_hᵀ K_p δψ (Eq. 27, see [`super::controller`]); the swing leg's references are re-solved from the
//! actual base pose so that the swing foot follows the plan's stride and clearance. The details and the formulas
//! are in [`super::squat`]. Gravity then squats the robot straight down (waist, trunk and head together, the
//! trunk upright) until the soft PD and k_z δz carry the weight the feed-forward no longer carries:
//! δz ≈ F_eq / (k_PD,z + k_z).

use super::record::WalkRecord;
use crate::dynamics::contact::Side;
use crate::dynamics::{kinematics, Data, Force};
use crate::model::{Model, NONE};

/// The lifting design of a walk (`visual_lifting`): the servo's vertical stiffness at the head and the share of
/// the weight that visual lifting carries when the designed posture is the loaded equilibrium at k_z*.
///
/// The servo (k_s) and the lifting (k_z*) are springs in parallel at the head; sharing the weight W = m g in
/// proportion to their stiffness, the lifting carries F* = W k_z* / (k_s + k_z*). The controller's
/// feed-forward is the plan's less J_hᵀ (0, F*) and the setpoint ψ_d sits F*/k_z* above the planned head,
/// so at k_z = k_z* the posture walked is the posture planned; at another k_z the head settles by
/// ≈ (k_z − k_z*)(F*/k_z*) / (k_s + k_z) higher. In `tracking` mode force and offset are 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LiftDesign {
    /// The servo's vertical stiffness at the head, k_s = m (2π f_s)², N/m.
    pub servo_stiffness: f64,
    /// The design gain k_z*, N/m.
    pub design_gain: f64,
    /// The design lifting force F*, N (0 in `tracking` mode).
    pub force: f64,
    /// ψ_d,z − the planned head height, F*/k_z*, m (0 in `tracking` mode).
    pub offset: f64,
    /// F* / (m g): the share of the weight the lifting carries at the design.
    pub share: f64,
    /// The robot's weight m g, N.
    pub weight: f64,
}

impl LiftDesign {
    /// The design for `model` with the `control` section `spec` at design gain `kz` (N/m).
    pub fn new(model: &Model, spec: &super::ControlSpec, kz: f64) -> LiftDesign {
        let m = model.total_mass();
        let w = 2.0 * std::f64::consts::PI * spec.servo_frequency;
        let ks = m * w * w;
        let mut d = LiftDesign {
            servo_stiffness: ks,
            design_gain: kz,
            weight: m * model.gravity,
            ..LiftDesign::default()
        };
        if spec.mode == super::ControlMode::VisualLifting && kz > 0.0 {
            d.share = kz / (ks + kz);
            d.force = d.share * m * model.gravity;
            d.offset = d.force / kz;
        }
        d
    }
}

/// Planned load weight below which a leg counts as (partly) swinging, see [`load_share`].
pub const LOAD_RAMP: f64 = 0.3;

/// How much a leg with planned load weight `w` is treated as support: 0 (swing: stiff, the plan's full
/// feed-forward, references squatted with the robot) … 1 (support: soft along the squat direction, no
/// feed-forward along it, the plan's references), a smoothstep of w / [`LOAD_RAMP`] (so the stiffness, the
/// references and the feed-forward change continuously through the double support).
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
    chain_torque(
        model,
        data,
        head_body,
        support_body,
        Force::at_point(ph, [1.0, 0.0]),
        jx,
    );
    chain_torque(
        model,
        data,
        head_body,
        support_body,
        Force::at_point(ph, [0.0, 1.0]),
        jz,
    );
}

/// Adds to `out` the generalised force of the spatial force `f` applied to `head_body` and −`f` applied to
/// `support_body` (on the actuated dofs): `J_hᵀ F` with the support body fixed, the base rows cancelling.
pub fn chain_torque(model: &Model, data: &Data, head_body: usize, support_body: usize, f: Force, out: &mut [f64]) {
    for (start, sign) in [(head_body, 1.0), (support_body, -1.0)] {
        let mut j = start;
        while j != NONE {
            if model.actuated[j] {
                out[j] += sign * data.s[j].dot(f);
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

/// Means over the surface-contact samples (single support, support foot flat, other foot in the air) of a walk.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct SurfaceMeans {
    /// |planned head − ψ| (the head task's error, against the designed head), m.
    pub head_error: f64,
    /// ψ_d,z − ψ_z, the lifting error (k_z times it is the lifting force), m.
    pub head_sag: f64,
    /// Planned head z − ψ_z (positive: the head below its designed height), m.
    pub head_below_design: f64,
    /// Lifting force k_z (ψ_d,z − ψ_z), N.
    pub lifting_force: f64,
    /// Waist (base body origin) height above the terrain under the support foot, m.
    pub waist_height: f64,
    /// Mean DRMSI over the finite surface-contact samples.
    pub drmsi: f64,
    /// Number of surface-contact samples.
    pub count: usize,
}

/// [`SurfaceMeans`] of a run's record (the samples the summary's `drmsi.surface_contact` is taken over), for
/// lifting gain `gain` (the setpoint's offset above the planned head is the record's).
pub fn surface_means(model: &Model, r: &WalkRecord, gain: [f64; 3]) -> SurfaceMeans {
    let offset = r.head_setpoint_offset;
    let waist = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(0);
    let mut data = Data::new(model);
    let mut q = vec![0.0; model.nv];
    let (mut n, mut he, mut sag, mut wh, mut dr, mut nd) = (0usize, 0.0, 0.0, 0.0, 0.0, 0usize);
    for i in 0..r.len() {
        if !r.surface_contact(i) {
            continue;
        }
        let s = r.scalars(i);
        q.copy_from_slice(r.q(i));
        kinematics::forward_kinematics(model, &mut data, &q);
        n += 1;
        he += s.head_err[0].hypot(s.head_err[1] - offset);
        sag += s.head_err[1];
        wh += data.origin[waist][1] - s.zmp_plane_z;
        if s.drmsi.is_finite() {
            dr += s.drmsi;
            nd += 1;
        }
    }
    let k = n.max(1) as f64;
    SurfaceMeans {
        head_error: he / k,
        head_sag: sag / k,
        head_below_design: sag / k - offset,
        lifting_force: gain[2] * sag / k,
        waist_height: wh / k,
        drmsi: dr / nd.max(1) as f64,
        count: n,
    }
}
