//! Contact constraints and the contact-consistent inverse inertia.
//!
//! A contact state is a list of foot contacts. Each contact constrains body-fixed quantities to rest:
//!
//! | kind      | constrained body | point       | rows            |
//! |-----------|------------------|-------------|-----------------|
//! | `surface` | foot             | ball        | x, z, pitch (3) |
//! | `toe`     | toe segment      | toe tip     | x, z, pitch (3) |
//! | `toe_tip` | toe segment      | toe tip     | x, z (2)        |
//! | `heel`    | foot             | heel        | x, z (2)        |
//!
//! `toe` is the paper's Fig. 4(b) state: the toe segment flat on the ground and the foot rolling about the toe
//! joint. `toe_tip` and `heel` are point contacts. The projection below depends only on the row space of J_c, so
//! the choice of reference point for the 3-row kinds does not change any result.

use super::jacobian::named_point_jacobian;
use super::{ltdl, Data};
use crate::model::Model;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// A foot of a biped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The right foot (`model.feet[0]`).
    Right,
    /// The left foot (`model.feet[1]`).
    Left,
}

impl Side {
    /// Index into `model.feet` and every per-foot pair: right 0, left 1.
    pub fn index(self) -> usize {
        match self {
            Side::Right => 0,
            Side::Left => 1,
        }
    }
    /// The other foot.
    pub fn other(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }
    /// `right` or `left`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }
}

/// How a foot touches the ground (the module table gives the constrained body, point and rows).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ContactKind {
    /// The sole flat on the ground (3 rows).
    Surface,
    /// The toe segment flat, the foot rolling about the toe joint (3 rows; Fig. 4(b)).
    Toe,
    /// The toe tip alone, a point contact (2 rows).
    ToeTip,
    /// The heel alone, a point contact (2 rows).
    Heel,
}

impl ContactKind {
    /// Number of constraint rows.
    pub fn rows(self) -> usize {
        match self {
            ContactKind::Surface | ContactKind::Toe => 3,
            ContactKind::ToeTip | ContactKind::Heel => 2,
        }
    }
    /// `surface`, `toe`, `toe_tip` or `heel`.
    pub fn name(self) -> &'static str {
        match self {
            ContactKind::Surface => "surface",
            ContactKind::Toe => "toe",
            ContactKind::ToeTip => "toe_tip",
            ContactKind::Heel => "heel",
        }
    }
}

/// One foot contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Contact {
    /// Which foot.
    pub side: Side,
    /// How it touches.
    pub kind: ContactKind,
}

impl Contact {
    /// Checks that the model can take this contact: it has feet, and a `toe` contact needs a toe segment (a
    /// rigid foot without a toe joint — most robots — takes `surface`, `toe_tip` and `heel`).
    pub fn check(&self, model: &Model, file: &str, field: &str) -> crate::Result<()> {
        let Some(feet) = model.feet else {
            return Err(crate::Error::invalid(file, field, "the model declares no feet"));
        };
        if self.kind == ContactKind::Toe && !feet[self.side.index()].has_toe() {
            return Err(crate::Error::invalid(
                file,
                field,
                format!(
                    "contact kind `toe` needs a toe joint, and the {} foot of model {:?} has none (a rigid foot); use `surface`, `toe_tip` or `heel`",
                    self.side.name(),
                    model.name
                ),
            ));
        }
        Ok(())
    }

    /// The constrained body and the named point used as reference (index into `model.points`).
    /// Panics if the model has no feet; callers validate that first.
    pub fn body_and_point(&self, model: &Model) -> (usize, usize) {
        let f = model.feet.expect("contact needs a model with feet")[self.side.index()];
        match self.kind {
            ContactKind::Surface => (f.foot, f.ball),
            ContactKind::Toe | ContactKind::ToeTip => (f.toe, f.toe_tip),
            ContactKind::Heel => (f.foot, f.heel),
        }
    }
}

/// Total number of constraint rows of a contact state.
pub fn constraint_rows(contacts: &[Contact]) -> usize {
    contacts.iter().map(|c| c.kind.rows()).sum()
}

/// Writes the stacked constraint Jacobian J_c (world frame; per contact rows x, z[, pitch] in list order) into
/// the first rows of `out` (≥ rows × nv) and returns the number of rows. Needs forward kinematics.
pub fn constraint_jacobian(model: &Model, data: &Data, contacts: &[Contact], out: &mut DMatrix<f64>) -> usize {
    let mut r = 0;
    for c in contacts {
        let (_, p) = c.body_and_point(model);
        named_point_jacobian(model, data, p, c.kind.rows() == 3, r, out);
        r += c.kind.rows();
    }
    r
}

/// Workspace for `M_c⁻¹ = M⁻¹ − M⁻¹J_cᵀ (J_c M⁻¹ J_cᵀ)⁻¹ J_c M⁻¹`. Allocated once for at most `max_rows`
/// constraint rows; [`ConstrainedInertia::compute`] then allocates nothing.
#[derive(Clone, Debug)]
pub struct ConstrainedInertia {
    /// M⁻¹ (n×n).
    pub minv: DMatrix<f64>,
    /// J_c in its first `rows` rows (max_rows × n).
    pub jc: DMatrix<f64>,
    /// The result M_c⁻¹ (n×n), symmetric positive semi-definite with null space spanned by J_cᵀ's range ⟂ …
    pub mcinv: DMatrix<f64>,
    /// J_c M⁻¹ (max_rows × n).
    y: DMatrix<f64>,
    /// (J_c M⁻¹ J_cᵀ)⁻¹ J_c M⁻¹ (max_rows × n).
    x: DMatrix<f64>,
    g: DMatrix<f64>,
    pub rows: usize,
}

impl ConstrainedInertia {
    pub fn new(model: &Model, max_rows: usize) -> Self {
        let n = model.nv;
        ConstrainedInertia {
            minv: DMatrix::zeros(n, n),
            jc: DMatrix::zeros(max_rows.max(1), n),
            mcinv: DMatrix::zeros(n, n),
            y: DMatrix::zeros(max_rows.max(1), n),
            x: DMatrix::zeros(max_rows.max(1), n),
            g: DMatrix::zeros(max_rows.max(1), max_rows.max(1)),
            rows: 0,
        }
    }

    /// Computes M_c⁻¹ at the configuration whose kinematics and M (CRBA) are in `data`. Returns false if M is not
    /// positive definite or J_c M⁻¹ J_cᵀ is singular (redundant contacts).
    pub fn compute(&mut self, model: &Model, data: &mut Data, contacts: &[Contact]) -> bool {
        if !ltdl::factor(model, data) {
            return false;
        }
        ltdl::inverse(model, data, &mut self.minv);
        let k = constraint_jacobian(model, data, contacts, &mut self.jc);
        self.rows = k;
        self.mcinv.as_mut_slice().copy_from_slice(self.minv.as_slice());
        if k == 0 {
            return true;
        }
        let n = model.nv;
        let jc = self.jc.rows(0, k);
        // Z = J_c M⁻¹ (k×n), G = Z J_cᵀ (k×k), X = G⁻¹ Z, M_c⁻¹ = M⁻¹ − Zᵀ X.
        let mut z = self.y.rows_mut(0, k);
        z.gemm(1.0, &jc, &self.minv, 0.0);
        for r in 0..k {
            for c in 0..k {
                let mut acc = 0.0;
                for i in 0..n {
                    acc += z[(r, i)] * jc[(c, i)];
                }
                self.g[(r, c)] = acc;
            }
        }
        if !ltdl::dense_cholesky_in_place(&mut self.g, k) {
            return false;
        }
        let mut x = self.x.rows_mut(0, k);
        x.copy_from(&z);
        let mut col = [0.0; 6];
        for c in 0..n {
            for r in 0..k {
                col[r] = x[(r, c)];
            }
            ltdl::dense_cholesky_solve(&self.g, k, &mut col[..k]);
            for r in 0..k {
                x[(r, c)] = col[r];
            }
        }
        self.mcinv.gemm_tr(-1.0, &z, &x, 1.0);
        true
    }
}
