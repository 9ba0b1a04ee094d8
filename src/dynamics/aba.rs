//! Forward dynamics by the articulated-body algorithm (Featherstone), world coordinates.

use super::kinematics::forward_kinematics;
use super::spatial::{Force, Motion};
use super::Data;
use crate::model::{Model, NONE};
use nalgebra::DVector;

/// Joint accelerations `q̈ = M⁻¹ (τ − h − g + Σ J_kᵀ F_k)` into `data.qdd`; `fext[i]` is the external spatial force
/// on body `i` (world, moment about the origin; empty slice for none). Friction is not added here: pass
/// `τ − D q̇` (see [`passive_torque`]) for the paper's Eq. (1). Writes kinematics and `v`, `a` (with gravity).
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    fext: &[Force],
) -> &'a DVector<f64> {
    forward_kinematics(model, data, q);
    aba_from_kinematics(model, data, qd, tau, fext);
    &data.qdd
}

/// ABA reusing the kinematics already in `data`.
pub fn aba_from_kinematics(model: &Model, data: &mut Data, qd: &[f64], tau: &[f64], fext: &[Force]) {
    aba_with_armature(model, data, qd, tau, fext, &[]);
}

/// ABA with a diagonal armature: `q̈ = (M + diag(armature))⁻¹ (τ − h − g + Σ J_kᵀ F_k)` into `data.qdd`, the
/// armature added to each joint's `D_i = S_iᵀ U_i` (an empty slice for none). Reuses the kinematics in `data`.
/// The simulator's implicit PD and viscous friction enter this way.
pub fn aba_with_armature(model: &Model, data: &mut Data, qd: &[f64], tau: &[f64], fext: &[Force], armature: &[f64]) {
    let n = model.nv;
    // Pass 1: velocities, velocity-product accelerations c_i, bias forces p_i.
    for i in 0..n {
        let p = model.parent[i];
        let vp = if p == NONE { Motion::ZERO } else { data.v[p] };
        let s = data.s[i];
        let v = vp.add_scaled(s, qd[i]);
        data.v[i] = v;
        data.c[i] = v.cross_motion(s).scale(qd[i]);
        let inertia = data.inertia[i];
        data.ia[i] = inertia.to_sym();
        let mut pb = v.cross_force(inertia.momentum(v));
        if !fext.is_empty() {
            pb = pb - fext[i];
        }
        data.f[i] = pb;
    }
    // Pass 2: articulated inertias, leaves to root.
    for i in (0..n).rev() {
        let s = data.s[i];
        let u = data.ia[i].momentum(s);
        let d = s.dot(u) + armature.get(i).copied().unwrap_or(0.0);
        let dinv = 1.0 / d;
        let uu = tau[i] - s.dot(data.f[i]);
        data.u[i] = u;
        data.dinv[i] = dinv;
        data.uu[i] = uu;
        let p = model.parent[i];
        if p != NONE {
            let ia = data.ia[i].sub_outer(u, dinv);
            let pa = data.f[i] + ia.momentum(data.c[i]).add_scaled(u, uu * dinv);
            data.ia[p].add_assign(&ia);
            data.f[p] = data.f[p] + pa;
        }
    }
    // Pass 3: accelerations, root to leaves.
    let a0 = Motion::new(0.0, 0.0, model.gravity);
    for i in 0..n {
        let p = model.parent[i];
        let ap = if p == NONE { a0 } else { data.a[p] };
        let a = ap + data.c[i];
        let qdd = (data.uu[i] - a.dot(data.u[i])) * data.dinv[i];
        data.qdd[i] = qdd;
        data.a[i] = a.add_scaled(data.s[i], qdd);
    }
}

/// Viscous joint friction torque `−D q̇` (the paper's Eq. 1 term), written into `out`.
pub fn passive_torque(model: &Model, qd: &[f64], out: &mut [f64]) {
    for i in 0..model.nv {
        out[i] = -model.damping[i] * qd[i];
    }
}
