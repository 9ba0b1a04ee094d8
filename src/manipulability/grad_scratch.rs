//! The gradient's scratch ([`GradScratch`]), sized once with a [`super::drm::DrmWorkspace`] so that
//! [`super::drm::DrmWorkspace::value_and_gradient`] allocates nothing.

use crate::dynamics::Motion;
use nalgebra::{DMatrix, DVector};

/// Scratch of the gradient, sized once with the workspace.
#[derive(Clone, Debug)]
pub struct GradScratch {
    /// B̄ (n_actuated × link/task rows), column r the adjoint of B_r.
    pub(super) bbar: DMatrix<f64>,
    /// Ē as right-hand-side rows (link/task rows × n), solved in place to rows of M⁻¹Ē.
    pub(super) ebar: DMatrix<f64>,
    /// Columns F_r = M_c⁻¹ Ē_r (n × link/task rows).
    pub(super) f: DMatrix<f64>,
    /// Columns M_c⁻¹ J_rᵀ without the torque normalisation (n × link/task rows).
    pub(super) mw: DMatrix<f64>,
    /// h'_r per column (contacts × link/task rows).
    pub(super) hp: DMatrix<f64>,
    /// Adjoint of each Jacobian row (n × all rows).
    pub(super) jbar: DMatrix<f64>,
    /// F and M_c⁻¹Jᵀ transposed (link/task rows × n): a dof's entries over all rows contiguous.
    pub(super) fr: DMatrix<f64>,
    pub(super) mr: DMatrix<f64>,
    /// Inertia adjoint (n × n), filled on ancestor pairs only.
    pub(super) hm: DMatrix<f64>,
    /// Per-link vectors (n_actuated × 6): Λ rows u, v; QR directions q₁, q₂; Λ̄ rows.
    pub(super) rows: DMatrix<f64>,
    pub(super) motions: Vec<Motion>,
    pub(super) tmp: DVector<f64>,
    pub(super) out: Vec<f64>,
}

impl GradScratch {
    /// For `n` dofs, `na` actuated ones, `cols` stacked Jacobian rows of which `ncontact` are contact rows.
    pub fn new(n: usize, na: usize, cols: usize, ncontact: usize) -> GradScratch {
        let c0 = cols - ncontact;
        GradScratch {
            bbar: DMatrix::zeros(na, c0),
            ebar: DMatrix::zeros(c0, n),
            f: DMatrix::zeros(n, c0),
            mw: DMatrix::zeros(n, c0),
            hp: DMatrix::zeros(ncontact.max(1), c0),
            jbar: DMatrix::zeros(n, cols),
            fr: DMatrix::zeros(c0, n),
            mr: DMatrix::zeros(c0, n),
            hm: DMatrix::zeros(n, n),
            rows: DMatrix::zeros(na, 6),
            motions: vec![Motion::ZERO; n],
            tmp: DVector::zeros(ncontact.max(1)),
            out: vec![0.0; n],
        }
    }
}
