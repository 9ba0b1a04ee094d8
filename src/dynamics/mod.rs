//! Rigid-body dynamics of the planar tree, one module per quantity (Pinocchio style): a read-only
//! [`Model`] and this reusable [`Data`] workspace. After `Data::new` no function here allocates, except the
//! [`configuration`] helpers (reference configurations, run once per model), which build their own `Data`.
//!
//! Conventions: q = v (nq = nv, no quaternions in the plane); every spatial quantity is in world coordinates
//! (see [`spatial`]). Equation of motion (the paper's Eq. 1):
//! `M(q) q̈ + h(q, q̇) + g(q) + D q̇ = τ + Σ J_kᵀ F_k` with `F_k` external point forces.

pub mod aba;
pub mod com;
pub mod configuration;
pub mod contact;
pub mod contact_consistent;
pub mod crba;
pub mod dense;
pub mod derivatives;
pub mod jacobian;
pub mod kinematics;
pub mod ltdl;
pub mod rnea;
pub mod spatial;
pub mod zmp;

use crate::model::Model;
pub use configuration::{check_standing, neutral, standing_height};
use nalgebra::{DMatrix, DVector};
pub use spatial::{Force, Inertia, Motion, Sym3};

/// Mutable workspace for one model. Fields are filled by the functions of the sibling modules; each function's
/// doc says which fields it reads and writes.
#[derive(Clone, Debug)]
pub struct Data {
    /// World angle of each body frame (rad, about +y).
    pub angle: Vec<f64>,
    /// `(cos, sin)` of `angle`.
    pub cs: Vec<(f64, f64)>,
    /// World position of each body frame's origin (its parent joint), m.
    pub origin: Vec<[f64; 2]>,
    /// Joint motion subspace of each dof, world frame.
    pub s: Vec<Motion>,
    /// Body spatial inertia, world frame.
    pub inertia: Vec<Inertia>,
    /// Body spatial velocity.
    pub v: Vec<Motion>,
    /// Body spatial acceleration (including the fictitious gravity acceleration where a function says so).
    pub a: Vec<Motion>,
    /// Body spatial force (RNEA) / articulated bias force (ABA).
    pub f: Vec<Force>,
    /// Composite (subtree) inertia.
    pub composite: Vec<Inertia>,
    /// Joint-space inertia matrix M(q) (CRBA), full symmetric.
    pub m: DMatrix<f64>,
    /// Generalised forces: output of RNEA.
    pub tau: DVector<f64>,
    /// Joint accelerations: output of ABA.
    pub qdd: DVector<f64>,
    /// Sparse LᵀDL factor of M (see [`ltdl`]), same sparsity as M.
    pub ltdl: DMatrix<f64>,
    /// Inverse of the factor's diagonal D.
    pub ltdl_dinv: Vec<f64>,
    // ABA scratch.
    pub(crate) ia: Vec<Sym3>,
    pub(crate) u: Vec<Force>,
    pub(crate) dinv: Vec<f64>,
    pub(crate) uu: Vec<f64>,
    pub(crate) c: Vec<Motion>,
}

impl Data {
    /// A workspace sized for `model` (every entry zero, rotations identity). The only allocation of this module.
    pub fn new(model: &Model) -> Data {
        let n = model.nv;
        Data {
            angle: vec![0.0; n],
            cs: vec![(1.0, 0.0); n],
            origin: vec![[0.0; 2]; n],
            s: vec![Motion::ZERO; n],
            inertia: vec![Inertia::ZERO; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            composite: vec![Inertia::ZERO; n],
            m: DMatrix::zeros(n, n),
            tau: DVector::zeros(n),
            qdd: DVector::zeros(n),
            ltdl: DMatrix::zeros(n, n),
            ltdl_dinv: vec![0.0; n],
            ia: vec![Sym3::default(); n],
            u: vec![Force::ZERO; n],
            dinv: vec![0.0; n],
            uu: vec![0.0; n],
            c: vec![Motion::ZERO; n],
        }
    }

    /// World position of a body-fixed point given in body `b`'s frame (after forward kinematics).
    #[inline]
    pub fn body_point(&self, b: usize, local: [f64; 2]) -> [f64; 2] {
        let r = spatial::rotate(self.cs[b], local);
        [self.origin[b][0] + r[0], self.origin[b][1] + r[1]]
    }

    /// World position of named point `p` (index into `model.points`).
    #[inline]
    pub fn point_position(&self, model: &Model, p: usize) -> [f64; 2] {
        let pt = &model.points[p];
        self.body_point(pt.body, pt.local)
    }
}
