//! Forward kinematics: body poses, joint axes and world inertias; velocities; accelerations.

use super::spatial::{rotate, Inertia, Motion};
use super::Data;
use crate::model::{JointKind, Model, NONE};

/// Positions only. Writes `angle`, `cs`, `origin`, `s` (joint axes) and `inertia` (world body inertias).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) {
    debug_assert_eq!(q.len(), model.nv);
    for i in 0..model.nv {
        joint_pose(model, data, q, i);
        let c = data.body_point(i, model.com[i]);
        data.inertia[i] = Inertia::from_body(model.mass[i], c, model.inertia[i]);
    }
}

/// Positions of the bodies of `chain` only (dof indices, each after its parent: a root-first path such as a
/// leg's, [`chain_to_root`] reversed). Writes `angle`, `cs`, `origin` and `s` of those bodies, the same numbers
/// as [`forward_kinematics`]; bodies off the chain and `inertia` are left as they were.
pub fn forward_kinematics_chain(model: &Model, data: &mut Data, q: &[f64], chain: &[usize]) {
    for &i in chain {
        joint_pose(model, data, q, i);
    }
}

/// The dofs from `body` up to the root, `body` first.
pub fn chain_to_root(model: &Model, body: usize) -> Vec<usize> {
    let mut chain = Vec::new();
    let mut j = body;
    while j != NONE {
        chain.push(j);
        j = model.parent[j];
    }
    chain
}

/// Pose and joint axis of body `i` from its parent's (already computed).
#[inline]
fn joint_pose(model: &Model, data: &mut Data, q: &[f64], i: usize) {
    let p = model.parent[i];
    let (pang, pcs, porg) = if p == NONE {
        (0.0, (1.0, 0.0), [0.0, 0.0])
    } else {
        (data.angle[p], data.cs[p], data.origin[p])
    };
    let o = rotate(pcs, model.joint_origin[i]);
    let mut org = [porg[0] + o[0], porg[1] + o[1]];
    match model.joint_kind[i] {
        JointKind::Revolute => {
            let ang = pang + q[i];
            data.angle[i] = ang;
            data.cs[i] = (ang.cos(), ang.sin());
            data.origin[i] = org;
            // Unit rotation about the joint point p: v_O = −ω × p = (−p_z, p_x).
            data.s[i] = Motion::new(1.0, -org[1], org[0]);
        }
        JointKind::Prismatic(axis) => {
            let a = rotate(pcs, axis);
            org[0] += a[0] * q[i];
            org[1] += a[1] * q[i];
            data.angle[i] = pang;
            data.cs[i] = pcs;
            data.origin[i] = org;
            data.s[i] = Motion::new(0.0, a[0], a[1]);
        }
    }
}

/// Positions and velocities: [`forward_kinematics`] plus body spatial velocities `v`.
pub fn forward_kinematics_vel(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) {
    forward_kinematics(model, data, q);
    update_velocities(model, data, qd);
}

/// Velocities from the current joint axes (needs [`forward_kinematics`] first). Writes `v`.
pub fn update_velocities(model: &Model, data: &mut Data, qd: &[f64]) {
    for i in 0..model.nv {
        let p = model.parent[i];
        let vp = if p == NONE { Motion::ZERO } else { data.v[p] };
        data.v[i] = vp.add_scaled(data.s[i], qd[i]);
    }
}

/// Positions, velocities and spatial accelerations `a` for joint accelerations `qdd`, **without** gravity
/// (the true accelerations). `a_i = a_λ + S_i q̈_i + (v_i × S_i) q̇_i`.
pub fn forward_kinematics_acc(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) {
    forward_kinematics_vel(model, data, q, qd);
    for i in 0..model.nv {
        let p = model.parent[i];
        let ap = if p == NONE { Motion::ZERO } else { data.a[p] };
        data.a[i] = ap
            .add_scaled(data.s[i], qdd[i])
            .add_scaled(data.v[i].cross_motion(data.s[i]), qd[i]);
    }
}

/// Classical linear acceleration (world, m/s²) of the point at body-frame `local` on body `b`, from `v` and `a`
/// of [`forward_kinematics_acc`]: `p̈ = a_O + ω̇ × p + ω × ṗ`.
pub fn point_acceleration(data: &Data, b: usize, local: [f64; 2]) -> [f64; 2] {
    let p = data.body_point(b, local);
    let a = data.a[b];
    let v = data.v[b];
    let vp = v.point_velocity(p);
    let wp = super::spatial::cross_wr(a.w, p);
    let wv = super::spatial::cross_wr(v.w, vp);
    [a.x + wp[0] + wv[0], a.z + wp[1] + wv[1]]
}

/// Linear velocity (world, m/s) of a body-fixed point (needs `v`).
pub fn point_velocity(data: &Data, b: usize, local: [f64; 2]) -> [f64; 2] {
    data.v[b].point_velocity(data.body_point(b, local))
}
