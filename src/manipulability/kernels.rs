//! Small allocation-free kernels of the DRM evaluation: Jacobian rows of a body point, dot and axpy, the
//! singular values of a 2 × n matrix, and a generic posture for structural ranks.

use crate::dynamics::Data;
use crate::model::{Model, NONE};
use crate::posture::BASE_PITCH;
use nalgebra::DMatrix;

/// Writes the Jacobian rows of a body-fixed point into rows `rows = [x, z, pitch]` of `jr` (already zeroed);
/// `None` skips a component.
pub(super) fn write_point_rows(
    model: &Model,
    data: &Data,
    body: usize,
    local: [f64; 2],
    jr: &mut DMatrix<f64>,
    rows: [Option<usize>; 3],
) {
    let p = data.body_point(body, local);
    let mut j = body;
    while j != NONE {
        let s = data.s[j];
        let v = s.point_velocity(p);
        for (slot, val) in [v[0], v[1], s.w].into_iter().enumerate() {
            if let Some(r) = rows[slot] {
                jr[(r, j)] = val;
            }
        }
        j = model.parent[j];
    }
}

pub(super) use crate::dynamics::dense::dot;

/// `y += a x`.
#[inline]
pub(super) fn axpy(a: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

/// Singular values (descending) and major-axis angle of the 2×n matrix with rows `u`, `v`, via thin QR.
/// Overwrites `v`. The angle (an atan2) is computed only if `with_angle`.
pub(super) fn sv2(u: &[f64], v: &mut [f64], with_angle: bool) -> ([f64; 2], f64) {
    let r11 = dot(u, u).sqrt();
    if r11 == 0.0 {
        let n = dot(v, v).sqrt();
        return ([n, 0.0], std::f64::consts::FRAC_PI_2);
    }
    let mut r12 = 0.0;
    for _ in 0..2 {
        let d = dot(u, v) / r11;
        axpy(-d / r11, u, v);
        r12 += d;
    }
    let r22 = dot(v, v).sqrt();
    // G = Λ Λᵀ = Rᵀ R with R = [[r11, r12], [0, r22]].
    let (g11, g12, g22) = (r11 * r11, r11 * r12, r12 * r12 + r22 * r22);
    let f = g11 + g22;
    let det = (r11 * r22).abs();
    let disc = ((g11 - g22) * (g11 - g22) + 4.0 * g12 * g12).sqrt();
    let s1 = ((f + disc) / 2.0).sqrt();
    let s2 = if s1 > 0.0 { det / s1 } else { 0.0 };
    let angle = if with_angle {
        0.5 * (2.0 * g12).atan2(g11 - g22)
    } else {
        0.0
    };
    ([s1, s2], angle)
}

/// A deterministic posture away from singularities: every actuated joint at an irrational-looking fraction of
/// its range, the base pitched slightly.
pub fn generic_posture(model: &Model) -> Vec<f64> {
    let mut q = crate::dynamics::neutral(model);
    for i in 0..model.nv {
        if model.actuated[i] {
            let (lo, hi) = (model.lower[i], model.upper[i]);
            let t = 0.5 + 0.35 * ((i as f64) * 2.399_963 + 0.7).sin();
            q[i] = lo + t * (hi - lo);
        } else if model.floating_base && i == BASE_PITCH {
            q[i] = 0.137;
        }
    }
    q
}
