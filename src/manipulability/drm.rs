//! Dynamic reconfiguration manipulability (Eqs. 7–25) for any contact state, through the contact-consistent
//! inverse inertia (DESIGN.md §4):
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
use super::settings::{unit_ball_volume, IndexSettings, RankMode, TaskComponent, VolumeConstant};
use crate::dynamics::contact::{constraint_rows, Contact};
use crate::dynamics::{crba, ltdl, Data};
use crate::model::NONE;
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
    pub dme_angle: f64,
}

/// Reusable workspace: construct once per (model, settings, contact state), then [`DrmWorkspace::evaluate`]
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct DrmWorkspace {
    pub chain: Chain,
    pub settings: IndexSettings,
    pub contacts: Vec<Contact>,
    pub data: Data,
    /// Columns: Jacobian rows transposed (n × R): 2 per link (x, z), the task rows, then the contact rows.
    jt: DMatrix<f64>,
    /// Columns: M⁻¹ Jᵀ, then (after the contact correction) M_c⁻¹ Jᵀ; rows `nbase..` of a column are
    /// Bᵀ's column (Sᵀ selects the actuated joints), scaled by the torque limits when normalising.
    wt: DMatrix<f64>,
    /// Body of each Jacobian column (start of the sparse solve).
    col_body: Vec<usize>,
    /// Contact Gram matrix J_c M⁻¹ J_cᵀ (Cholesky factor) and scratch.
    g: DMatrix<f64>,
    h: DVector<f64>,
    /// Orthonormal basis of the task's row space (na × ≤3) and its rank.
    q: DMatrix<f64>,
    task_rank: usize,
    u: DVector<f64>,
    v: DVector<f64>,
    nbase: usize,
    ncontact: usize,
    /// Structural rank of each link.
    pub structural_rank: Vec<usize>,
    /// Results of the last evaluation, one per chain link (task link last).
    pub links: Vec<LinkDrm>,
    /// DRMSI of the last evaluation.
    pub drmsi: f64,
}

impl DrmWorkspace {
    /// Resolves the chain and computes structural ranks. `file` names the problem file in errors.
    pub fn new(model: &Model, settings: &IndexSettings, contacts: &[Contact], file: &str) -> Result<DrmWorkspace> {
        validate(settings, file)?;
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
            jt: DMatrix::zeros(model.nv, cols),
            wt: DMatrix::zeros(model.nv, cols),
            col_body,
            g: DMatrix::zeros(ncontact.max(1), ncontact.max(1)),
            h: DVector::zeros(ncontact.max(1)),
            q: DMatrix::zeros(na, 3),
            task_rank: 0,
            u: DVector::zeros(na),
            v: DVector::zeros(na),
            nbase,
            ncontact,
            structural_rank: vec![0; nl],
            links: vec![LinkDrm::default(); nl],
            drmsi: 0.0,
            chain,
        };
        // Structural rank: the numeric rank at a generic posture (irrational-looking offsets inside the limits).
        let qg = generic_posture(model);
        let mut generic = ws.clone();
        generic.settings.rank = RankMode::Numeric;
        generic.settings.tolerance = 1e-7;
        generic.evaluate(model, &qg).map_err(|e| Error::invalid(file, "posture.contacts", e))?;
        ws.structural_rank = generic.links.iter().map(|l| l.numeric_rank).collect();
        Ok(ws)
    }

    /// Evaluates every link's DRME and the DRMSI at configuration `q` (q order). Returns the DRMSI.
    /// Errors (as text) only if M or the contact projection is numerically singular.
    pub fn evaluate(&mut self, model: &Model, q: &[f64]) -> std::result::Result<f64, String> {
        let n = model.nv;
        crba::crba(model, &mut self.data, q);
        if !ltdl::factor(model, &mut self.data) {
            return Err("the joint-space inertia matrix is not positive definite".into());
        }
        let nl = self.chain.links.len();
        let ntask = self.chain.task_components.len();
        let t0 = 2 * nl;
        let c0 = t0 + ntask;
        // Jacobian rows, transposed into columns of `jt`.
        self.jt.fill(0.0);
        for (k, l) in self.chain.links.iter().enumerate() {
            write_point_columns(model, &self.data, l.body, l.local, &mut self.jt, 2 * k, Some(2 * k + 1), None);
        }
        let (mut cx, mut cz, mut cp) = (None, None, None);
        for (r, c) in self.chain.task_components.iter().enumerate() {
            match c {
                TaskComponent::X => cx = Some(t0 + r),
                TaskComponent::Z => cz = Some(t0 + r),
                TaskComponent::Pitch => cp = Some(t0 + r),
            }
        }
        write_point_columns_opt(model, &self.data, self.chain.task_body, self.chain.task_local, &mut self.jt, cx, cz, cp);
        let mut r = c0;
        for c in &self.contacts {
            let (body, p) = c.body_and_point(model);
            let local = model.points[p].local;
            let pitch = (c.kind.rows() == 3).then_some(r + 2);
            write_point_columns(model, &self.data, body, local, &mut self.jt, r, Some(r + 1), pitch);
            r += c.kind.rows();
        }
        // M⁻¹ Jᵀ, one sparse solve per column.
        self.wt.copy_from(&self.jt);
        let ncols = self.wt.ncols();
        for col in 0..ncols {
            let x = &mut self.wt.as_mut_slice()[col * n..(col + 1) * n];
            ltdl::solve_in_place_chain(model, &self.data, x, self.col_body[col]);
        }
        // Contact correction: M_c⁻¹ Jᵀ = M⁻¹ Jᵀ − Y G⁻¹ (J_c M⁻¹ Jᵀ), Y = M⁻¹ J_cᵀ, G = J_c M⁻¹ J_cᵀ.
        let k = self.ncontact;
        if k > 0 {
            for a in 0..k {
                for b in 0..k {
                    self.g[(a, b)] = self.jt.column(c0 + a).dot(&self.wt.column(c0 + b));
                }
            }
            if !cholesky_in_place(&mut self.g, k) {
                return Err("the contact constraints are redundant at this posture".into());
            }
            for col in 0..c0 {
                for a in 0..k {
                    self.h[a] = self.jt.column(c0 + a).dot(&self.wt.column(col));
                }
                cholesky_solve(&self.g, k, &mut self.h);
                for a in 0..k {
                    let ha = self.h[a];
                    let s = self.wt.as_mut_slice();
                    for i in 0..n {
                        s[col * n + i] -= ha * s[(c0 + a) * n + i];
                    }
                }
            }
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
        // Orthonormal basis Q of the task's row space (Gram–Schmidt twice, rank-revealing).
        let mut rank = 0;
        let mut amax: f64 = 0.0;
        for r in 0..ntask {
            amax = amax.max(self.wt.view((nb, t0 + r), (na, 1)).norm());
        }
        for r in 0..ntask {
            self.u.copy_from(&self.wt.view((nb, t0 + r), (na, 1)));
            for _ in 0..2 {
                for j in 0..rank {
                    let d = self.q.column(j).dot(&self.u);
                    self.u.axpy(-d, &self.q.column(j), 1.0);
                }
            }
            let nrm = self.u.norm();
            if nrm > 1e-12 * amax && nrm > 0.0 {
                let mut col = self.q.column_mut(rank);
                col.copy_from(&self.u);
                col.unscale_mut(nrm);
                rank += 1;
            }
        }
        self.task_rank = rank;
        // Each link: DME from B_j, DRME from B_j P (projection of both rows), thin QR, singular values.
        let mut sig_max: f64 = 0.0;
        for k in 0..nl {
            self.u.copy_from(&self.wt.view((nb, 2 * k), (na, 1)));
            self.v.copy_from(&self.wt.view((nb, 2 * k + 1), (na, 1)));
            let (dme_sigma, dme_angle) = sv2(&mut self.u, &mut self.v);
            self.u.copy_from(&self.wt.view((nb, 2 * k), (na, 1)));
            self.v.copy_from(&self.wt.view((nb, 2 * k + 1), (na, 1)));
            for _ in 0..2 {
                for j in 0..self.task_rank {
                    let qj = self.q.column(j);
                    let du = qj.dot(&self.u);
                    let dv = qj.dot(&self.v);
                    self.u.axpy(-du, &qj, 1.0);
                    self.v.axpy(-dv, &qj, 1.0);
                }
            }
            let (sigma, angle) = sv2(&mut self.u, &mut self.v);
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
        self.drmsi = total;
        Ok(total)
    }

    /// Rank of the prior task's Jacobian A at the last evaluation (2 for a regular head-position task).
    pub fn task_rank(&self) -> usize {
        self.task_rank
    }

    /// B_j = J_j M_c⁻¹ Sᵀ [T] of link k (2 × n_actuated) at the last evaluation (allocates).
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

/// Writes the transposed Jacobian rows (x, z[, pitch]) of a body-fixed point into columns `cx`, `cz`, `cp` of
/// `jt` (already zeroed).
#[allow(clippy::too_many_arguments)]
fn write_point_columns(
    model: &Model,
    data: &Data,
    body: usize,
    local: [f64; 2],
    jt: &mut DMatrix<f64>,
    cx: usize,
    cz: Option<usize>,
    cp: Option<usize>,
) {
    write_point_columns_opt(model, data, body, local, jt, Some(cx), cz, cp);
}

#[allow(clippy::too_many_arguments)]
fn write_point_columns_opt(
    model: &Model,
    data: &Data,
    body: usize,
    local: [f64; 2],
    jt: &mut DMatrix<f64>,
    cx: Option<usize>,
    cz: Option<usize>,
    cp: Option<usize>,
) {
    let p = data.body_point(body, local);
    let mut j = body;
    while j != NONE {
        let s = data.s[j];
        let v = s.point_velocity(p);
        if let Some(c) = cx {
            jt[(j, c)] = v[0];
        }
        if let Some(c) = cz {
            jt[(j, c)] = v[1];
        }
        if let Some(c) = cp {
            jt[(j, c)] = s.w;
        }
        j = model.parent[j];
    }
}

/// In-place Cholesky of the leading k×k block (lower triangle overwritten). False if not positive definite.
fn cholesky_in_place(g: &mut DMatrix<f64>, k: usize) -> bool {
    for j in 0..k {
        let mut d = g[(j, j)];
        for p in 0..j {
            d -= g[(j, p)] * g[(j, p)];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        g[(j, j)] = d;
        for i in j + 1..k {
            let mut s = g[(i, j)];
            for p in 0..j {
                s -= g[(i, p)] * g[(j, p)];
            }
            g[(i, j)] = s / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place (first k entries) with the factor of [`cholesky_in_place`].
fn cholesky_solve(l: &DMatrix<f64>, k: usize, b: &mut DVector<f64>) {
    for i in 0..k {
        let mut s = b[i];
        for p in 0..i {
            s -= l[(i, p)] * b[p];
        }
        b[i] = s / l[(i, i)];
    }
    for i in (0..k).rev() {
        let mut s = b[i];
        for p in i + 1..k {
            s -= l[(p, i)] * b[p];
        }
        b[i] = s / l[(i, i)];
    }
}

/// Singular values (descending) and major-axis angle of the 2×n matrix with rows `u`, `v`, via thin QR.
/// Overwrites `v`.
fn sv2(u: &mut DVector<f64>, v: &mut DVector<f64>) -> ([f64; 2], f64) {
    let r11 = u.norm();
    if r11 == 0.0 {
        let n = v.norm();
        return ([n, 0.0], std::f64::consts::FRAC_PI_2);
    }
    let mut r12 = 0.0;
    for _ in 0..2 {
        let d = u.dot(v) / r11;
        v.axpy(-d / r11, u, 1.0);
        r12 += d;
    }
    let r22 = v.norm();
    // G = Λ Λᵀ = Rᵀ R with R = [[r11, r12], [0, r22]].
    let (g11, g12, g22) = (r11 * r11, r11 * r12, r12 * r12 + r22 * r22);
    let f = g11 + g22;
    let det = (r11 * r22).abs();
    let disc = ((g11 - g22) * (g11 - g22) + 4.0 * g12 * g12).sqrt();
    let s1 = ((f + disc) / 2.0).sqrt();
    let s2 = if s1 > 0.0 { det / s1 } else { 0.0 };
    let angle = 0.5 * (2.0 * g12).atan2(g11 - g22);
    ([s1, s2], angle)
}

/// A deterministic posture away from singularities: every actuated joint at an irrational-looking fraction of
/// its range, the base pitched slightly.
pub fn generic_posture(model: &Model) -> Vec<f64> {
    let mut q = model.neutral();
    for i in 0..model.nv {
        if model.actuated[i] {
            let (lo, hi) = (model.lower[i], model.upper[i]);
            let t = 0.5 + 0.35 * ((i as f64) * 2.399_963 + 0.7).sin();
            q[i] = lo + t * (hi - lo);
        } else if model.floating_base && i == 2 {
            q[i] = 0.137;
        }
    }
    q
}

/// Checks the numeric settings; `file` names the problem file.
pub fn validate(s: &IndexSettings, file: &str) -> Result<()> {
    if !(s.scale.is_finite() && s.scale > 0.0) {
        return Err(Error::invalid(file, "index.scale", format!("must be finite and > 0 (got {})", s.scale)));
    }
    if !(s.tolerance.is_finite() && (0.0..1.0).contains(&s.tolerance)) {
        return Err(Error::invalid(file, "index.tolerance", format!("must be ≥ 0 and < 1 (got {})", s.tolerance)));
    }
    Ok(())
}
