//! Point Jacobians in the world frame and the drift term J̇q̇.
//!
//! Row order everywhere: `x`, `z`, then (optionally) `pitch` (rotation about +y). Columns follow q.

use super::spatial::{cross_wr, Motion};
use super::Data;
use crate::model::{Model, NONE};
use nalgebra::DMatrix;

/// Writes the Jacobian of the body-fixed point `local` (body frame) on body `b` into rows `r0..r0+2` (x, z) and,
/// if `with_pitch`, row `r0+2` (pitch) of `out`; all other columns of those rows are zeroed.
/// Needs [`forward_kinematics`](super::kinematics::forward_kinematics).
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    b: usize,
    local: [f64; 2],
    with_pitch: bool,
    r0: usize,
    out: &mut DMatrix<f64>,
) {
    let rows = if with_pitch { 3 } else { 2 };
    for r in r0..r0 + rows {
        out.row_mut(r).fill(0.0);
    }
    write_chain_columns(model, data, b, data.body_point(b, local), with_pitch, r0, out);
}

/// Writes the ancestor columns of a point's Jacobian rows (the others are left as they are).
fn write_chain_columns(
    model: &Model,
    data: &Data,
    b: usize,
    p: [f64; 2],
    with_pitch: bool,
    r0: usize,
    out: &mut DMatrix<f64>,
) {
    let mut j = b;
    while j != NONE {
        let s = data.s[j];
        let v = s.point_velocity(p);
        out[(r0, j)] = v[0];
        out[(r0 + 1, j)] = v[1];
        if with_pitch {
            out[(r0 + 2, j)] = s.w;
        }
        j = model.parent[j];
    }
}

/// Jacobian of named point `p` (index into `model.points`), rows x, z (and pitch).
pub fn named_point_jacobian(model: &Model, data: &Data, p: usize, with_pitch: bool, r0: usize, out: &mut DMatrix<f64>) {
    let pt = &model.points[p];
    point_jacobian(model, data, pt.body, pt.local, with_pitch, r0, out);
}

/// Computes positions, velocities and the velocity-product accelerations `a_i = Σ (v_j × S_j) q̇_j` (q̈ = 0, no
/// gravity) that [`point_jdot_qdot`] reads.
pub fn compute_drift(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) {
    super::kinematics::forward_kinematics_vel(model, data, q, qd);
    for i in 0..model.nv {
        let p = model.parent[i];
        let ap = if p == NONE { Motion::ZERO } else { data.a[p] };
        data.a[i] = ap.add_scaled(data.v[i].cross_motion(data.s[i]), qd[i]);
    }
}

/// `J̇ q̇` of the body-fixed point (rows x, z, pitch) after [`compute_drift`]: the point's acceleration at q̈ = 0.
pub fn point_jdot_qdot(data: &Data, b: usize, local: [f64; 2]) -> [f64; 3] {
    let p = data.body_point(b, local);
    let (a, v) = (data.a[b], data.v[b]);
    let wp = cross_wr(a.w, p);
    let wv = cross_wr(v.w, v.point_velocity(p));
    [a.x + wp[0] + wv[0], a.z + wp[1] + wv[1], a.w]
}

/// Jacobians of every body's tip, stacked: rows `3i..3i+3` (x, z, pitch) belong to body `i`'s tip
/// (`model.tip[i]`). `out` is (3·nv)×nv; it is zeroed once, then only ancestor columns are written.
/// Needs forward kinematics.
pub fn link_tip_jacobians(model: &Model, data: &Data, out: &mut DMatrix<f64>) {
    out.as_mut_slice().fill(0.0);
    for b in 0..model.nv {
        write_chain_columns(model, data, b, data.body_point(b, model.tip[b]), true, 3 * b, out);
    }
}
