//! Inverse dynamics by the recursive Newton–Euler algorithm, world coordinates, gravity as a fictitious base
//! acceleration `a_0 = (0, 0, +g)`.

use super::kinematics::forward_kinematics;
use super::spatial::{Force, Motion};
use super::Data;
use crate::model::{Model, NONE};
use nalgebra::DVector;

/// `τ = M(q) q̈ + h(q, q̇) + g(q) − Σ J_kᵀ F_k`, with `fext[i]` the external spatial force on body `i` (world,
/// moment about the origin; empty slice for none). Viscous friction D q̇ is not included (see
/// [`crate::dynamics::aba::passive_torque`]). Result in `data.tau`; writes kinematics, `v`, `a` (with gravity), `f`.
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    fext: &[Force],
) -> &'a DVector<f64> {
    forward_kinematics(model, data, q);
    recursion(model, data, Some(qd), Some(qdd), fext);
    &data.tau
}

/// RNEA reusing the kinematics already in `data`.
pub fn rnea_from_kinematics(model: &Model, data: &mut Data, qd: &[f64], qdd: &[f64], fext: &[Force]) {
    recursion(model, data, Some(qd), Some(qdd), fext);
}

/// Bias forces `h(q, q̇) + g(q)` (RNEA with q̈ = 0) into `data.tau`.
pub fn bias<'a>(model: &Model, data: &'a mut Data, q: &[f64], qd: &[f64]) -> &'a DVector<f64> {
    forward_kinematics(model, data, q);
    recursion(model, data, Some(qd), None, &[]);
    &data.tau
}

/// [`bias`] reusing the kinematics in `data`.
pub fn bias_from_kinematics(model: &Model, data: &mut Data, qd: &[f64]) {
    recursion(model, data, Some(qd), None, &[]);
}

/// Gravity torques g(q) (RNEA with q̇ = q̈ = 0) into `data.tau`.
pub fn gravity<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DVector<f64> {
    forward_kinematics(model, data, q);
    recursion(model, data, None, None, &[]);
    &data.tau
}

/// The two passes; `None` stands for a zero vector.
fn recursion(model: &Model, data: &mut Data, qd: Option<&[f64]>, qdd: Option<&[f64]>, fext: &[Force]) {
    let n = model.nv;
    let a0 = Motion::new(0.0, 0.0, model.gravity);
    for i in 0..n {
        let p = model.parent[i];
        let (vp, ap) = if p == NONE {
            (Motion::ZERO, a0)
        } else {
            (data.v[p], data.a[p])
        };
        let s = data.s[i];
        let (mut v, mut a) = (vp, ap);
        if let Some(qd) = qd {
            v = vp.add_scaled(s, qd[i]);
            a = a.add_scaled(v.cross_motion(s), qd[i]);
        }
        if let Some(qdd) = qdd {
            a = a.add_scaled(s, qdd[i]);
        }
        data.v[i] = v;
        data.a[i] = a;
        let inertia = data.inertia[i];
        let mut f = inertia.momentum(a);
        if qd.is_some() {
            f = f + v.cross_force(inertia.momentum(v));
        }
        if !fext.is_empty() {
            f = f - fext[i];
        }
        data.f[i] = f;
    }
    for i in (0..n).rev() {
        data.tau[i] = data.s[i].dot(data.f[i]);
        let p = model.parent[i];
        if p != NONE {
            let fi = data.f[i];
            data.f[p] = data.f[p] + fi;
        }
    }
}
