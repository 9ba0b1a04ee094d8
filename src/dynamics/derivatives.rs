//! Exact first derivatives with respect to q of the joint-space inertia matrix M(q) and of point Jacobians,
//! contracted with adjoints (reverse mode), so that a gradient never forms the n×n×n tensor ∂M/∂q.
//!
//! Everything is in world coordinates (see [`super::spatial`]). Moving q_i moves every body b below it (i ≼ b,
//! "ancestor or self") rigidly with the twist s_i, which gives the three identities the recursions use:
//!
//! ```text
//! ∂s_k/∂q_i = s_i ×ₘ s_k                   (i ≼ k; 0 otherwise)      joint axis of dof k
//! ∂p/∂q_i   = s_i.point_velocity(p)         (i ≼ b; 0 otherwise)      point p fixed on body b
//! ∂I_b/∂q_i = s_i ×* I_b − I_b (s_i ×ₘ ·)   (i ≼ b; 0 otherwise)      world spatial inertia of body b
//! ```
//!
//! With the composite inertias I^c_l and f_l = I^c_l s_l, CRBA's M_kl = s_k · f_l (k ≼ l) then differentiates to
//! (using m·(v ×* f) = −(v ×ₘ m)·f, which cancels the ∂s_l term against part of ∂I^c_l):
//!
//! ```text
//! ∂M_kl/∂q_i = −(s_i ×ₘ s_k) · f_l                                       k ≺ i ≼ l
//!            = −(s_i ×ₘ s_k) · I^c_i s_l − s_k · I^c_i (s_i ×ₘ s_l)     l ≺ i (i in the subtree of l)
//!            = 0                                                       otherwise (i ≼ k among them)
//! ```
//!
//! This is the planar, world-frame form of the tree recursions of Pinocchio's derivative algorithms
//! (Carpentier & Mansard, RSS 2018). Cost: O(n·d²) for M, O(d) per Jacobian row (d = tree depth).

use super::spatial::{cross_wr, Motion};
use super::Data;
use crate::model::Model;
use nalgebra::DMatrix;

/// `out[i] = Σ_{k,l} H_kl ∂M_kl/∂q_i` for every dof i (overwrites `out`, length n). Needs `data.s` and
/// `data.composite` of [`super::crba::crba`] at the posture. Only the entries of `h` on ancestor pairs (k ≼ l
/// or l ≼ k) are read: the others multiply structural zeros of M. `m_acc` is scratch of length n.
pub fn inertia_derivative_contract(
    model: &Model,
    data: &Data,
    h: &DMatrix<f64>,
    m_acc: &mut [Motion],
    out: &mut [f64],
) {
    let n = model.nv;
    out[..n].fill(0.0);
    let s = &data.s;
    // m_l = Σ_{k ≼ l} Hs_kl s_k with Hs the symmetrised weights (each unordered pair once).
    for l in 0..n {
        let mut m = s[l].scale(h[(l, l)]);
        for &k in model.ancestors_of(l) {
            m = m.add_scaled(s[k], h[(k, l)] + h[(l, k)]);
        }
        m_acc[l] = m;
    }
    for l in 0..n {
        let f_l = data.composite[l].momentum(s[l]);
        let anc = model.ancestors_of(l);
        // k ≺ i ≼ l: i runs over l and the ancestors strictly below k.
        for (t, &k) in anc.iter().enumerate() {
            let c = h[(k, l)] + h[(l, k)];
            if c == 0.0 {
                continue;
            }
            out[l] -= c * s[l].cross_motion(s[k]).dot(f_l);
            for &i in &anc[..t] {
                out[i] -= c * s[i].cross_motion(s[k]).dot(f_l);
            }
        }
    }
    // l ≺ i: summed over k ≼ l through m_l.
    for i in 0..n {
        let ic = data.composite[i];
        let mut acc = 0.0;
        for &l in model.ancestors_of(i) {
            let m = m_acc[l];
            acc -= s[i].cross_motion(m).dot(ic.momentum(s[l])) + m.dot(ic.momentum(s[i].cross_motion(s[l])));
        }
        out[i] += acc;
    }
}

/// `out[i] += Σ_k jbar[k] ∂J_k/∂q_i` for one row of the Jacobian of the point `local` (body frame) of body
/// `body`: component 0 = world x, 1 = world z (the rows of [`super::jacobian::point_jacobian`]). A pitch row is
/// constant (its entries are the joints' unit rates) and has no derivative. Needs `data.s`, `data.cs`,
/// `data.origin` of the forward kinematics.
///
/// J_k = s_k.point_velocity(p) = v_k + ω_k × p for the ancestors-or-self k of the body, so
/// ∂J_k/∂q_i = [i ≺ k] (s_i ×ₘ s_k).point_velocity(p) + ω_k × s_i.point_velocity(p) for i ≼ body; both sums
/// over k are linear, so one upward walk with a running sum evaluates them for every i.
pub fn point_jacobian_derivative_contract(
    model: &Model,
    data: &Data,
    body: usize,
    local: [f64; 2],
    component: usize,
    jbar: &[f64],
    out: &mut [f64],
) {
    let p = data.body_point(body, local);
    let s = &data.s;
    let mut wsum = jbar[body] * s[body].w;
    for &k in model.ancestors_of(body) {
        wsum += jbar[k] * s[k].w;
    }
    // Running Σ jbar[k] s_k over the dofs strictly below the current one on the path.
    let mut below = Motion::ZERO;
    let mut visit = |i: usize, below: &mut Motion| {
        let t1 = s[i].cross_motion(*below).point_velocity(p);
        let t2 = cross_wr(wsum, s[i].point_velocity(p));
        out[i] += t1[component] + t2[component];
        *below = below.add_scaled(s[i], jbar[i]);
    };
    visit(body, &mut below);
    for &i in model.ancestors_of(body) {
        visit(i, &mut below);
    }
}
