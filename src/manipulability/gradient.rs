//! The exact gradient of DRMSI with respect to q, by reverse-mode differentiation of the evaluation in
//! [`super::drm`] (same rows, same factors, no allocation after the workspace is built).
//!
//! Notation as in [`super::drm`]: rows r of the stacked Jacobian J (links' x, z; task; contacts), B_r = T S M_c⁻¹ J_rᵀ,
//! A = B_task (full row rank), P = I − A⁺A, Λ_j = B_j P with rows (x, z), W = Σ_j κ_j w_j with κ_j = a_j c_j.
//!
//! 1. **Singular-value products.** For a rank-2 link w = s² σ₁σ₂ = s² r₁₁ r₂₂, the determinant of the thin QR
//!    Λ = L Q̃ᵀ (L lower triangular). Its differential is d(σ₁σ₂) = ⟨Λ̄, dΛ⟩ with Λ̄ = [r₂₂ q₁ − r₁₂ q₂ ; r₁₁ q₂]
//!    (rows), which equals σ₁σ₂ (ΛΛᵀ)⁻¹Λ = U diag(σ₂, σ₁) Vᵀ but stays bounded as σ₂ → 0 and is exact at
//!    ties σ₁ = σ₂ (the product is smooth there). For a rank-1 link w = s σ₁ and dσ₁ = u₁ᵀ dΛ v₁, i.e.
//!    Λ̄ = e eᵀ Λ / σ₁ with e the major-axis direction of ΛΛᵀ. At a tie σ₁ = σ₂ of a rank-1 link σ₁ is not
//!    differentiable: the axis that `atan2` picks gives one element of its subdifferential. At σ₁ = 0
//!    (rank-1) or r₂₂ = 0 (rank-2: σ₂ = 0 exactly, where σ₁σ₂ has a kink like |x|) the gradient returned is the
//!    one-sided one with that factor's direction dropped (q₂ = 0). Structural rank 0 contributes nothing.
//!    In numeric rank mode the rank is held at its value at q (the index jumps where it changes).
//! 2. **Projector.** dP = −(P dAᵀ A⁺ᵀ + A⁺ dA P) for full row rank A. Since Λ̄ P = Λ̄,
//!    ⟨Λ̄, d(B P)⟩ = ⟨Λ̄, dB⟩ − ⟨(Λ̄A⁺)ᵀΛ + (BA⁺)ᵀΛ̄, dA⟩, with A⁺ = Q C⁻¹, C = AQ (Q from the evaluation).
//!    A rank-deficient task (P jumps there) is reported as an error.
//! 3. **Contact-consistent inverse inertia.** From the inverse of the KKT matrix [[M, J_cᵀ], [J_c, 0]],
//!    dM_c⁻¹ = −(M_c⁻¹ dM M_c⁻¹ + Y dJ_c M_c⁻¹ + M_c⁻¹ dJ_cᵀ Yᵀ), Y = M⁻¹J_cᵀG⁻¹, G = J_c M⁻¹ J_cᵀ. With
//!    Ē_r = Sᵀ T B̄_r and F_r = M_c⁻¹ Ē_r, the B-adjoints become Jacobian-row adjoints J̄_r = F_r (link and
//!    task rows) and J̄_a = −Σ_r (h_ra F_r + h'_ra M_c⁻¹J_rᵀ) (contact rows; h_r = G⁻¹J_c M⁻¹J_rᵀ,
//!    h'_r = G⁻¹J_c M⁻¹Ē_r), and an inertia adjoint H = −Σ_r F_r (M_c⁻¹J_rᵀ)ᵀ.
//! 4. **Tree recursions.** ∂W/∂q_i = Σ_rows ⟨J̄, ∂J/∂q_i⟩ + ⟨H, ∂M/∂q_i⟩ by
//!    [`crate::dynamics::derivatives`].
//!
//! Cost: one more multi-right-hand-side solve with M's sparse factor and the two recursions, ≈ 3–4 evaluations.

use super::drm::DrmWorkspace;
pub use super::grad_scratch::GradScratch;
use super::kernels::{axpy, dot};
use super::settings::{unit_ball_volume, TaskComponent, VolumeConstant};
use crate::dynamics::derivatives::{inertia_derivative_contract, point_jacobian_derivative_contract};
use crate::dynamics::ltdl;
use crate::model::Model;
use nalgebra::Matrix3;

impl DrmWorkspace {
    /// Evaluates DRMSI at `q` (as [`DrmWorkspace::evaluate`], whose results it leaves in the workspace) and
    /// writes its exact gradient ∂DRMSI/∂q into `grad` (length nv, q order; per rad or m of each coordinate).
    /// Allocation-free. Errors as `evaluate`, and when the prior task's Jacobian is rank-deficient.
    pub fn value_and_gradient(&mut self, model: &Model, q: &[f64], grad: &mut [f64]) -> Result<f64, super::DrmFailure> {
        let value = self.evaluate(model, q)?;
        let n = model.nv;
        let nb = self.nbase;
        let na = n - nb;
        let nl = self.chain.links.len();
        let ntask = self.chain.task_components.len();
        let (t0, c0, k) = (2 * nl, 2 * nl + ntask, self.ncontact);
        if self.task_rank < ntask {
            return Err(super::DrmFailure::TaskRankDeficient);
        }
        let gs = &mut self.grad;
        let wt = self.wt.as_slice();
        let jt = self.jt.as_slice();
        let qb = self.q.as_slice();
        let bcol = |c: usize| &wt[c * n + nb..(c + 1) * n];
        let qcol = |j: usize| &qb[j * na..(j + 1) * na];
        // C = A Q (lower triangular, ntask ≤ 3) and its inverse, padded with the identity.
        let mut cm = Matrix3::identity();
        for r in 0..ntask {
            for j in 0..ntask {
                cm[(r, j)] = dot(bcol(t0 + r), qcol(j));
            }
        }
        let cinv = cm.try_inverse().ok_or(super::DrmFailure::TaskRankDeficient)?;
        // Y A⁺ for the two rows y₀, y₁: (yₐ · q_j) C⁻¹.
        let times_pinv = |y0: &[f64], y1: &[f64]| {
            let mut out = [[0.0; 3]; 2];
            for (a, y) in [y0, y1].into_iter().enumerate() {
                let yq: [f64; 3] = std::array::from_fn(|j| if j < ntask { dot(y, qcol(j)) } else { 0.0 });
                for r in 0..ntask {
                    out[a][r] = (0..ntask).map(|j| yq[j] * cinv[(j, r)]).sum();
                }
            }
            out
        };
        // 1–2: adjoints of the B rows.
        gs.bbar.fill(0.0);
        let s = self.settings.scale;
        for l in 0..nl {
            let link = &self.links[l];
            let c = match (self.settings.volume_constant, link.rank) {
                (_, 0) => 0.0,
                (VolumeConstant::Spanned, a) => unit_ball_volume(a),
                (VolumeConstant::Paper, _) => unit_ball_volume(2),
            };
            let coef = self.chain.links[l].weight * c;
            if !(l + 1 < nl || self.settings.include_task_link) || coef == 0.0 {
                continue;
            }
            let (rank, sigma1) = (link.rank, link.sigma[0]);
            let rows = gs.rows.as_mut_slice();
            let (lu, rest) = rows.split_at_mut(na);
            let (lv, rest) = rest.split_at_mut(na);
            let (q1, rest) = rest.split_at_mut(na);
            let (q2, rest) = rest.split_at_mut(na);
            let (b1, b2) = rest.split_at_mut(na);
            lu.copy_from_slice(bcol(2 * l));
            lv.copy_from_slice(bcol(2 * l + 1));
            for _ in 0..2 {
                for j in 0..ntask {
                    axpy(-dot(qcol(j), lu), qcol(j), lu);
                    axpy(-dot(qcol(j), lv), qcol(j), lv);
                }
            }
            let r11 = dot(lu, lu).sqrt();
            if r11 == 0.0 {
                continue;
            }
            for (d, x) in q1.iter_mut().zip(lu.iter()) {
                *d = x / r11;
            }
            q2.copy_from_slice(lv);
            let mut r12 = 0.0;
            for _ in 0..2 {
                let d = dot(q1, q2);
                axpy(-d, q1, q2);
                r12 += d;
            }
            let r22 = dot(q2, q2).sqrt();
            if r22 > 0.0 {
                q2.iter_mut().for_each(|x| *x /= r22);
            } else {
                q2.fill(0.0);
            }
            if rank >= 2 {
                let c2 = coef * s * s;
                for i in 0..na {
                    b1[i] = c2 * (r22 * q1[i] - r12 * q2[i]);
                    b2[i] = c2 * r11 * q2[i];
                }
            } else {
                if sigma1 == 0.0 {
                    continue;
                }
                let (g11, g12, g22) = (r11 * r11, r11 * r12, r12 * r12 + r22 * r22);
                let th = 0.5 * (2.0 * g12).atan2(g11 - g22);
                let (e0, e1) = (th.cos(), th.sin());
                let c1 = coef * s / sigma1;
                for i in 0..na {
                    let v = e0 * lu[i] + e1 * lv[i];
                    b1[i] = c1 * e0 * v;
                    b2[i] = c1 * e1 * v;
                }
            }
            let ya = times_pinv(b1, b2);
            let yb = times_pinv(bcol(2 * l), bcol(2 * l + 1));
            let bb = gs.bbar.as_mut_slice();
            axpy(1.0, b1, &mut bb[2 * l * na..(2 * l + 1) * na]);
            axpy(1.0, b2, &mut bb[(2 * l + 1) * na..(2 * l + 2) * na]);
            for r in 0..ntask {
                let col = &mut bb[(t0 + r) * na..(t0 + r + 1) * na];
                axpy(-ya[0][r], lu, col);
                axpy(-ya[1][r], lv, col);
                axpy(-yb[0][r], b1, col);
                axpy(-yb[1][r], b2, col);
            }
        }
        // 3: Ē_r = Sᵀ T B̄_r as right-hand-side rows, then F_r = M_c⁻¹ Ē_r.
        let norm = self.settings.normalize_torques;
        gs.ebar.fill(0.0);
        for r in 0..c0 {
            for c in 0..na {
                let t = if norm { model.effort[nb + c] } else { 1.0 };
                gs.ebar[(r, nb + c)] = t * gs.bbar[(c, r)];
            }
        }
        ltdl::solve_rows_in_place(model, &self.data, gs.ebar.as_mut_slice(), c0);
        gs.ebar.transpose_to(&mut gs.f);
        gs.mw.copy_from_slice(&wt[..c0 * n]);
        if norm {
            for r in 0..c0 {
                for c in 0..na {
                    gs.mw[(nb + c, r)] /= model.effort[nb + c];
                }
            }
        }
        let fs = gs.f.as_mut_slice();
        let jb = gs.jbar.as_mut_slice();
        jb.fill(0.0);
        for r in 0..c0 {
            let fr = &mut fs[r * n..(r + 1) * n];
            if k > 0 {
                for a in 0..k {
                    gs.tmp[a] = dot(&jt[(c0 + a) * n..(c0 + a + 1) * n], fr);
                }
                ltdl::dense_cholesky_solve(self.ci.factor(), k, gs.tmp.as_mut_slice());
                for a in 0..k {
                    gs.hp[(a, r)] = gs.tmp[a];
                    axpy(-gs.tmp[a], &wt[(c0 + a) * n..(c0 + a + 1) * n], fr);
                }
            }
            jb[r * n..(r + 1) * n].copy_from_slice(fr);
        }
        let mw = gs.mw.as_slice();
        for a in 0..k {
            let ja = &mut jb[(c0 + a) * n..(c0 + a + 1) * n];
            for r in 0..c0 {
                axpy(-self.ci.coefficients()[(a, r)], &fs[r * n..(r + 1) * n], ja);
                axpy(-gs.hp[(a, r)], &mw[r * n..(r + 1) * n], ja);
            }
        }
        // H = −Σ_r F_r (M_c⁻¹J_rᵀ)ᵀ on ancestor pairs.
        gs.f.transpose_to(&mut gs.fr);
        gs.mw.transpose_to(&mut gs.mr);
        let (fr, mr) = (gs.fr.as_slice(), gs.mr.as_slice());
        for i in 0..n {
            let mut pair = |a: usize, b: usize| {
                gs.hm[(a, b)] = -dot(&fr[a * c0..(a + 1) * c0], &mr[b * c0..(b + 1) * c0]);
            };
            pair(i, i);
            for &j in model.ancestors_of(i) {
                pair(i, j);
                pair(j, i);
            }
        }
        // 4: tree recursions.
        inertia_derivative_contract(model, &self.data, &gs.hm, &mut gs.motions, &mut gs.out);
        let jbm = &gs.jbar;
        let row = |body: usize, local: [f64; 2], comp: usize, r: usize, out: &mut [f64]| {
            let jr = &jbm.as_slice()[r * n..(r + 1) * n];
            point_jacobian_derivative_contract(model, &self.data, body, local, comp, jr, out);
        };
        for (l, link) in self.chain.links.iter().enumerate() {
            row(link.body, link.local, 0, 2 * l, &mut gs.out);
            row(link.body, link.local, 1, 2 * l + 1, &mut gs.out);
        }
        for (r, c) in self.chain.task_components.iter().enumerate() {
            let comp = match c {
                TaskComponent::X => 0,
                TaskComponent::Z => 1,
                TaskComponent::Pitch => continue,
            };
            row(self.chain.task_body, self.chain.task_local, comp, t0 + r, &mut gs.out);
        }
        let mut r = c0;
        for c in &self.contacts {
            let (body, p) = c.body_and_point(model);
            let local = model.points[p].local;
            row(body, local, 0, r, &mut gs.out);
            row(body, local, 1, r + 1, &mut gs.out);
            r += c.kind.rows();
        }
        grad[..n].copy_from_slice(&gs.out);
        Ok(value)
    }
}
