//! Joint-space inertia matrix M(q) by the composite-rigid-body algorithm, in world coordinates:
//! `I^c_i = I_i + Σ_children I^c_k` and `M_ij = S_jᵀ I^c_i S_i` for every ancestor j of i.

use super::kinematics::forward_kinematics;
use super::Data;
use crate::model::{Model, NONE};

/// Computes M(q) into `data.m` (full symmetric, q order). Also writes the kinematics and `data.composite`.
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a nalgebra::DMatrix<f64> {
    forward_kinematics(model, data, q);
    crba_from_kinematics(model, data);
    &data.m
}

/// Composite (subtree) inertias `data.composite` from the world body inertias of the kinematics.
pub fn composite_inertias(model: &Model, data: &mut Data) {
    data.composite.copy_from_slice(&data.inertia);
    for i in (0..model.nv).rev() {
        let p = model.parent[i];
        if p != NONE {
            data.composite[p] = data.composite[p] + data.composite[i];
        }
    }
}

/// M(q) from already computed kinematics (joint axes and world inertias).
pub fn crba_from_kinematics(model: &Model, data: &mut Data) {
    let n = model.nv;
    composite_inertias(model, data);
    for i in (0..n).rev() {
        let f = data.composite[i].momentum(data.s[i]);
        data.m[(i, i)] = data.s[i].dot(f);
        let mut j = model.parent[i];
        while j != NONE {
            let mij = data.s[j].dot(f);
            data.m[(i, j)] = mij;
            data.m[(j, i)] = mij;
            j = model.parent[j];
        }
    }
    // Entries between non-ancestor pairs are structurally zero; `Data::new` zeroed them and nothing writes there.
}
