//! Dynamic reconfiguration manipulability (Eqs. 7–25) for any contact state, through the contact-consistent
//! inverse inertia:
//!
//! ```text
//! B_j = J_j M_c⁻¹ Sᵀ [T]          link-tip acceleration per actuated torque (T = diag τ_max if normalised)
//! A   = B_task                     prior task (head tip x, z [, pitch])
//! P   = I − A⁺A                    computed as I − Q Qᵀ, Q an orthonormal basis of A's row space
//! Λ_j = B_j P                      configuration-change matrix (Eq. 13), rows x, z
//! σ_j = sv(Λ_j), w_j = Π_{i≤a_j} s σ_{j,i},  V_j = c · w_j,  DRMSI = Σ_j a_j V_j
//! ```
//!
//! With a surface- or toe-fixed support foot, M_c⁻¹ restricted to the remaining joints is exactly the fixed-base
//! M⁻¹ of the paper (checked in tests against a model rooted at the support foot). Singular values of each 2×n
//! Λ_j come from its thin QR (two Gram–Schmidt passes): σ₁σ₂ = |r₁₁ r₂₂| exactly, so a vanishing σ₂ is resolved
//! to round-off of σ₁, as the numeric rank test needs.

use super::chain::Chain;
use super::failure::DrmFailure;
/// A generic posture (see [`super::generic_posture`]), also reachable here.
pub use super::kernels::generic_posture;
use super::kernels::{axpy, dot, sv2, write_point_rows};
use super::settings::{unit_ball_volume, IndexSettings, RankMode, TaskComponent, VolumeConstant};
use crate::dynamics::contact::{constraint_rows, ConstrainedInertia, Contact};
use crate::dynamics::{crba, ltdl, Data};
use crate::error::{Error, Result};
use crate::model::Model;
use nalgebra::{DMatrix, DVector};

/// Result for one link (or the task link).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinkDrm {
    /// Tip position, world [x, z], m.
    pub tip: [f64; 2],
    /// Singular values of Λ_j, descending (unscaled), m/s² per N·m (or per unit normalised torque).
    pub sigma: [f64; 2],
    /// Angle of the major axis from +x towards +z, rad.
    pub angle: f64,
    /// Rank used for w_j (structural or numeric, per the settings).
    pub rank: usize,
    /// Numeric rank at this posture.
    pub numeric_rank: usize,
    /// DRMM w_j = Π s σ (Eq. 21).
    pub w: f64,
    /// Volume V_j = c w_j (Eq. 22).
    pub volume: f64,
    /// a_j V_j.
    pub weighted: f64,
    /// Dynamic manipulability (Eq. 8, no prior task): singular values of B_j.
    pub dme_sigma: [f64; 2],
    /// Major-axis angle of the DME, rad from +x towards +z.
    pub dme_angle: f64,
}

/// Reusable workspace: construct once per (model, settings, contact state), then [`DrmWorkspace::evaluate`]
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct DrmWorkspace {
    /// The resolved index chain and prior task.
    pub chain: Chain,
    /// The index settings (validated).
    pub settings: IndexSettings,
    /// The contact state, support foot first.
    pub contacts: Vec<Contact>,
    /// Kinematics and the joint-space inertia's LᵀDL factor at the last evaluation.
    pub data: Data,
    /// Stacked Jacobian rows J (R × n): 2 per link (x, z), the task rows, then the contact rows.
    pub(super) jr: DMatrix<f64>,
    /// J M⁻¹ (R × n), solved in place for all rows at once.
    pub(super) w: DMatrix<f64>,
    /// Jᵀ (n × R).
    pub(super) jt: DMatrix<f64>,
    /// Columns: M⁻¹ Jᵀ, then (after the contact correction) M_c⁻¹ Jᵀ; rows `nbase..` of a column are
    /// Bᵀ's column (Sᵀ selects the actuated joints), scaled by the torque limits when normalising.
    pub(super) wt: DMatrix<f64>,
    /// The contact correction M⁻¹ Jᵀ → M_c⁻¹ Jᵀ: the Cholesky factor of G = J_c M⁻¹ J_cᵀ and the coefficients
    /// G⁻¹ J_c M⁻¹ J_rᵀ of each link/task row r, kept for the gradient.
    pub(super) ci: ConstrainedInertia,
    /// Gradient scratch (see [`super::gradient`]).
    pub(super) grad: super::grad_scratch::GradScratch,
    /// Orthonormal basis of the task's row space (na × ≤3) and its rank.
    pub(super) q: DMatrix<f64>,
    pub(super) task_rank: usize,
    pub(super) u: DVector<f64>,
    pub(super) v: DVector<f64>,
    pub(super) nbase: usize,
    pub(super) ncontact: usize,
    /// Structural rank of each link.
    pub structural_rank: Vec<usize>,
    /// Results of the last evaluation, one per chain link (task link last).
    pub links: Vec<LinkDrm>,
    /// DRMSI of the last evaluation.
    pub drmsi: f64,
    /// Also compute the drawing geometry: DMEs (Eq. 8) and ellipse orientations. Default true; an optimiser
    /// that needs only the index turns it off (σ, ranks, volumes and DRMSI are unaffected).
    pub geometry: bool,
}

impl DrmWorkspace {
    /// Resolves the chain and computes structural ranks (one evaluation at a generic posture). `settings` must
    /// have passed [`IndexSettings::validate`]; `file` names the problem file in errors. Users that need the same
    /// contact state repeatedly take it from a [`super::DrmCache`] instead.
    pub fn new(model: &Model, settings: &IndexSettings, contacts: &[Contact], file: &str) -> Result<DrmWorkspace> {
        for (k, c) in contacts.iter().enumerate() {
            c.check(model, file, &format!("contacts[{k}]"))?;
        }
        let chain = Chain::resolve(model, settings, contacts, file)?;
        let nbase = if model.floating_base { 3 } else { 0 };
        let na = model.nv - nbase;
        let nl = chain.links.len();
        let ncontact = constraint_rows(contacts);
        let cols = 2 * nl + chain.task_components.len() + ncontact;
        let mut col_body = Vec::with_capacity(cols);
        for l in &chain.links {
            col_body.extend([l.body, l.body]);
        }
        col_body.extend(std::iter::repeat_n(chain.task_body, chain.task_components.len()));
        for c in contacts {
            col_body.extend(std::iter::repeat_n(c.body_and_point(model).0, c.kind.rows()));
        }
        let mut ws = DrmWorkspace {
            settings: settings.clone(),
            contacts: contacts.to_vec(),
            data: Data::new(model),
            jr: DMatrix::zeros(cols, model.nv),
            w: DMatrix::zeros(cols, model.nv),
            jt: DMatrix::zeros(model.nv, cols),
            wt: DMatrix::zeros(model.nv, cols),
            ci: ConstrainedInertia::new(ncontact, cols - ncontact),
            grad: super::grad_scratch::GradScratch::new(model.nv, na, cols, ncontact),
            q: DMatrix::zeros(na, 3),
            task_rank: 0,
            u: DVector::zeros(na),
            v: DVector::zeros(na),
            nbase,
            ncontact,
            structural_rank: vec![0; nl],
            links: vec![LinkDrm::default(); nl],
            drmsi: 0.0,
            geometry: true,
            chain,
        };
        // Structural rank: the numeric rank at a generic posture (irrational-looking offsets inside the limits).
        let qg = generic_posture(model);
        let mut generic = ws.clone();
        generic.settings.rank = RankMode::Numeric;
        generic.settings.tolerance = 1e-7;
        generic
            .evaluate(model, &qg)
            .map_err(|e| Error::invalid(file, "posture.contacts", e))?;
        ws.structural_rank = generic.links.iter().map(|l| l.numeric_rank).collect();
        Ok(ws)
    }

    /// Evaluates every link's DRME and the DRMSI at configuration `q` (q order). Returns the DRMSI (Eq. 25).
    /// Errors ([`DrmFailure`]) only if M or the contact projection is numerically singular. Allocates nothing.
    pub fn evaluate(&mut self, model: &Model, q: &[f64]) -> std::result::Result<f64, DrmFailure> {
        crba::crba(model, &mut self.data, q);
        if !ltdl::factor(model, &mut self.data) {
            return Err(DrmFailure::InertiaNotPositiveDefinite);
        }
        self.stack_jacobians(model);
        self.constrained_rows(model)?;
        self.task_basis(model.nv);
        let sig_max = self.link_ellipses(model.nv);
        let total = self.volumes(sig_max);
        self.drmsi = total;
        Ok(total)
    }

    /// Stacks the Jacobian rows J of the links (x, z each), the task components and the contacts into `jr`
    /// (world frame; needs the kinematics in `data`).
    fn stack_jacobians(&mut self, model: &Model) {
        let nl = self.chain.links.len();
        let ntask = self.chain.task_components.len();
        let t0 = 2 * nl;
        let c0 = t0 + ntask;
        // Jacobian rows of links, task and contacts, stacked.
        self.jr.as_mut_slice().fill(0.0);
        for (k, l) in self.chain.links.iter().enumerate() {
            write_point_rows(
                model,
                &self.data,
                l.body,
                l.local,
                &mut self.jr,
                [Some(2 * k), Some(2 * k + 1), None],
            );
        }
        let mut rows = [None; 3];
        for (r, c) in self.chain.task_components.iter().enumerate() {
            let slot = match c {
                TaskComponent::X => 0,
                TaskComponent::Z => 1,
                TaskComponent::Pitch => 2,
            };
            rows[slot] = Some(t0 + r);
        }
        write_point_rows(
            model,
            &self.data,
            self.chain.task_body,
            self.chain.task_local,
            &mut self.jr,
            rows,
        );
        let mut r = c0;
        for c in &self.contacts {
            let (body, p) = c.body_and_point(model);
            let local = model.points[p].local;
            let pitch = (c.kind.rows() == 3).then_some(r + 2);
            write_point_rows(
                model,
                &self.data,
                body,
                local,
                &mut self.jr,
                [Some(r), Some(r + 1), pitch],
            );
            r += c.kind.rows();
        }
    }

    /// B rows: `wt`'s columns become M_c⁻¹ Jᵀ (J M⁻¹ by the sparse LᵀDL, then the contact correction), rows
    /// `nbase..` scaled by the torque limits when normalising (Eqs. 9–13: B_j = J_j M_c⁻¹ Sᵀ, times T).
    fn constrained_rows(&mut self, model: &Model) -> std::result::Result<(), DrmFailure> {
        let n = model.nv;
        let nl = self.chain.links.len();
        let ntask = self.chain.task_components.len();
        let t0 = 2 * nl;
        let c0 = t0 + ntask;
        // J M⁻¹ for all rows at once (sparse LᵀDL), then transposed: columns of `wt` are M⁻¹ Jᵀ.
        self.w.as_mut_slice().copy_from_slice(self.jr.as_slice());
        let ncols = self.w.nrows();
        ltdl::solve_rows_in_place(model, &self.data, self.w.as_mut_slice(), ncols);
        self.w.transpose_to(&mut self.wt);
        self.jr.transpose_to(&mut self.jt);
        // Contact correction: M_c⁻¹ Jᵀ = M⁻¹ Jᵀ − Y G⁻¹ (J_c M⁻¹ Jᵀ), Y = M⁻¹ J_cᵀ, G = J_c M⁻¹ J_cᵀ.
        if !self.ci.correct(self.jt.as_slice(), self.wt.as_mut_slice(), n, c0) {
            return Err(DrmFailure::RedundantContacts);
        }
        let na = n - self.nbase;
        let nb = self.nbase;
        if self.settings.normalize_torques {
            for col in 0..c0 {
                for c in 0..na {
                    self.wt[(nb + c, col)] *= model.effort[nb + c];
                }
            }
        }
        Ok(())
    }

    /// The orthonormal basis Q of the prior task's row space (A = B_task, Eq. 10) and its rank, so that the
    /// projector of Eq. (13) is P = I − Q Qᵀ.
    fn task_basis(&mut self, n: usize) {
        let nl = self.chain.links.len();
        let ntask = self.chain.task_components.len();
        let t0 = 2 * nl;
        let (na, nb) = (n - self.nbase, self.nbase);
        let wt = self.wt.as_slice();
        let bcol = |c: usize| &wt[c * n + nb..(c + 1) * n];
        let (u, qb) = (self.u.as_mut_slice(), self.q.as_mut_slice());
        // Orthonormal basis Q of the task's row space (Gram–Schmidt twice, rank-revealing).
        let mut rank = 0;
        let mut amax: f64 = 0.0;
        for r in 0..ntask {
            amax = amax.max(dot(bcol(t0 + r), bcol(t0 + r)).sqrt());
        }
        for r in 0..ntask {
            u.copy_from_slice(bcol(t0 + r));
            for _ in 0..2 {
                for j in 0..rank {
                    let qj = &qb[j * na..(j + 1) * na];
                    axpy(-dot(qj, u), qj, u);
                }
            }
            let nrm = dot(u, u).sqrt();
            if nrm > 1e-12 * amax && nrm > 0.0 {
                for (dst, src) in qb[rank * na..(rank + 1) * na].iter_mut().zip(u.iter()) {
                    *dst = src / nrm;
                }
                rank += 1;
            }
        }
        self.task_rank = rank;
    }

    /// Each link's DME (Eq. 8, when `geometry`) and DRME Λ_j = B_j P (Eq. 13): singular values and axis angle.
    /// Returns the largest σ₁ over the links.
    fn link_ellipses(&mut self, n: usize) -> f64 {
        let nl = self.chain.links.len();
        let (na, nb) = (n - self.nbase, self.nbase);
        let rank = self.task_rank;
        let wt = self.wt.as_slice();
        let bcol = |c: usize| &wt[c * n + nb..(c + 1) * n];
        let (u, v, qb) = (self.u.as_mut_slice(), self.v.as_mut_slice(), self.q.as_mut_slice());
        // Each link: DME from B_j, DRME from B_j P (projection of both rows), thin QR, singular values.
        let mut sig_max: f64 = 0.0;
        for k in 0..nl {
            let (dme_sigma, dme_angle) = if self.geometry {
                u.copy_from_slice(bcol(2 * k));
                v.copy_from_slice(bcol(2 * k + 1));
                sv2(u, v, true)
            } else {
                ([0.0; 2], 0.0)
            };
            u.copy_from_slice(bcol(2 * k));
            v.copy_from_slice(bcol(2 * k + 1));
            for _ in 0..2 {
                for j in 0..rank {
                    let qj = &qb[j * na..(j + 1) * na];
                    axpy(-dot(qj, u), qj, u);
                    axpy(-dot(qj, v), qj, v);
                }
            }
            let (sigma, angle) = sv2(u, v, self.geometry);
            let l = &self.chain.links[k];
            sig_max = sig_max.max(sigma[0]);
            self.links[k] = LinkDrm {
                tip: self.data.body_point(l.body, l.local),
                sigma,
                angle,
                dme_sigma,
                dme_angle,
                ..LinkDrm::default()
            };
        }
        sig_max
    }

    /// Ranks, DRMMs w_j (Eq. 21), volumes V_j = c w_j (Eqs. 22–23) and their weighted sum, the DRMSI (Eq. 25).
    fn volumes(&mut self, sig_max: f64) -> f64 {
        let nl = self.chain.links.len();
        let tol = self.settings.tolerance;
        let s = self.settings.scale;
        let mut total = 0.0;
        for k in 0..nl {
            let link = &mut self.links[k];
            let sg = link.sigma;
            link.numeric_rank = if sg[0] == 0.0 || sg[0] <= tol * sig_max {
                0
            } else if sg[1] > tol * sg[0] {
                2
            } else {
                1
            };
            link.rank = match self.settings.rank {
                RankMode::Structural => self.structural_rank[k],
                RankMode::Numeric => link.numeric_rank,
            };
            link.w = match link.rank {
                0 => 0.0,
                1 => s * sg[0],
                _ => s * sg[0] * s * sg[1],
            };
            let c = match (self.settings.volume_constant, link.rank) {
                (_, 0) => 0.0,
                (VolumeConstant::Spanned, a) => unit_ball_volume(a),
                (VolumeConstant::Paper, _) => unit_ball_volume(2),
            };
            link.volume = c * link.w;
            link.weighted = self.chain.links[k].weight * link.volume;
            if k + 1 < nl || self.settings.include_task_link {
                total += link.weighted;
            }
        }
        total
    }

    /// Rank of the prior task's Jacobian A at the last evaluation (2 for a regular head-position task).
    pub fn task_rank(&self) -> usize {
        self.task_rank
    }

    /// B_j = J_j M_c⁻¹ Sᵀ (times T = diag τ_max when normalising) of link k (2 × n_actuated) at the last
    /// evaluation (allocates).
    pub fn link_b(&self, k: usize) -> DMatrix<f64> {
        self.b_rows(2 * k, 2)
    }

    /// The task matrix A (task components × n_actuated) at the last evaluation (allocates).
    pub fn task_a(&self) -> DMatrix<f64> {
        self.b_rows(2 * self.chain.links.len(), self.chain.task_components.len())
    }

    fn b_rows(&self, c: usize, count: usize) -> DMatrix<f64> {
        let na = self.wt.nrows() - self.nbase;
        self.wt.view((self.nbase, c), (na, count)).transpose()
    }

    /// Λ_j = B_j (I − Q Qᵀ) of link k (allocates; for tests and exports, not the hot path).
    pub fn lambda(&self, k: usize) -> DMatrix<f64> {
        let bj = self.link_b(k);
        let q = self.q.columns(0, self.task_rank);
        &bj - (&bj * q) * q.transpose()
    }
}
