//! Centre of mass and its Jacobian.

use super::Data;
use crate::model::{Model, NONE};
use nalgebra::DMatrix;

/// Whole-body centre of mass `[x, z]`, world frame, m. Needs forward kinematics.
pub fn center_of_mass(model: &Model, data: &Data) -> [f64; 2] {
    let (mut m, mut hx, mut hz) = (0.0, 0.0, 0.0);
    for i in 0..model.nv {
        let ine = data.inertia[i];
        m += ine.m;
        hx += ine.hx;
        hz += ine.hz;
    }
    [hx / m, hz / m]
}

/// CoM Jacobian, rows x, z, into a 2×nv `out`. Column j is the linear momentum of the subtree of joint j under a
/// unit rate of joint j divided by the total mass: `(I^c_j S_j)_lin / m`. Writes `data.composite`.
pub fn com_jacobian(model: &Model, data: &mut Data, out: &mut DMatrix<f64>) {
    let n = model.nv;
    super::crba::composite_inertias(model, data);
    let mtot: f64 = (0..n)
        .filter(|&i| model.parent[i] == NONE)
        .map(|i| data.composite[i].m)
        .sum();
    for j in 0..n {
        let f = data.composite[j].momentum(data.s[j]);
        out[(0, j)] = f.x / mtot;
        out[(1, j)] = f.z / mtot;
    }
}
