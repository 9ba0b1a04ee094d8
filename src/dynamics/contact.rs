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

/// The contact-consistent inverse inertia applied to stacked Jacobian rows, without forming M⁻¹ or M_c⁻¹:
/// with `Y = M⁻¹ J_cᵀ` and `G = J_c M⁻¹ J_cᵀ` (k × k, Cholesky-factored in place),
///
/// ```text
/// M_c⁻¹ J_rᵀ = M⁻¹ J_rᵀ − Y G⁻¹ (J_c M⁻¹ J_rᵀ),   M_c⁻¹ = M⁻¹ − M⁻¹J_cᵀ (J_c M⁻¹ J_cᵀ)⁻¹ J_c M⁻¹
/// ```
///
/// for every non-contact row r (the paper's constrained dynamics behind Eqs. 9–13, generalised to any contact
/// state). Sized once for `k` contact rows and `c0` other rows; [`ConstrainedInertia::correct`] then allocates
/// nothing.
#[derive(Clone, Debug)]
pub struct ConstrainedInertia {
    /// Cholesky factor of G = J_c M⁻¹ J_cᵀ (lower triangle of the leading k × k block).
    g: DMatrix<f64>,
    /// Scratch column of length k.
    h: Vec<f64>,
    /// G⁻¹ J_c M⁻¹ J_rᵀ for each non-contact row r (k × c0): the correction's coefficients.
    hc: DMatrix<f64>,
    /// Contact rows k.
    rows: usize,
}

impl ConstrainedInertia {
    /// A workspace for `rows` contact rows (k, 0 for none) and `cols` non-contact rows (c0).
    pub fn new(rows: usize, cols: usize) -> Self {
        ConstrainedInertia {
            g: DMatrix::zeros(rows.max(1), rows.max(1)),
            h: vec![0.0; rows.max(1)],
            hc: DMatrix::zeros(rows.max(1), cols),
            rows,
        }
    }

    /// Turns the columns `0..c0` of `wt` (n × (c0 + k), column-major: M⁻¹ J_rᵀ for the non-contact rows, then
    /// Y = M⁻¹ J_cᵀ) into M_c⁻¹ J_rᵀ in place; `jt` holds Jᵀ in the same column order. Returns false if G is not
    /// positive definite (redundant contacts at this posture). A no-op without contacts.
    pub fn correct(&mut self, jt: &[f64], wt: &mut [f64], n: usize, c0: usize) -> bool {
        let k = self.rows;
        if k == 0 {
            return true;
        }
        for a in 0..k {
            for b in 0..k {
                self.g[(a, b)] =
                    super::dense::dot(&jt[(c0 + a) * n..(c0 + a + 1) * n], &wt[(c0 + b) * n..(c0 + b + 1) * n]);
            }
        }
        if !ltdl::dense_cholesky_in_place(&mut self.g, k) {
            return false;
        }
        let (head, tail) = wt.split_at_mut(c0 * n);
        for col in 0..c0 {
            let wc = &mut head[col * n..(col + 1) * n];
            for a in 0..k {
                self.h[a] = super::dense::dot(&jt[(c0 + a) * n..(c0 + a + 1) * n], wc);
            }
            ltdl::dense_cholesky_solve(&self.g, k, &mut self.h[..k]);
            for a in 0..k {
                let ha = self.h[a];
                self.hc[(a, col)] = ha;
                let ya = &tail[a * n..(a + 1) * n];
                for i in 0..n {
                    wc[i] -= ha * ya[i];
                }
            }
        }
        true
    }

    /// Number of contact rows k.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The Cholesky factor of G = J_c M⁻¹ J_cᵀ at the last [`ConstrainedInertia::correct`] (k × k block).
    pub fn factor(&self) -> &DMatrix<f64> {
        &self.g
    }

    /// G⁻¹ J_c M⁻¹ J_rᵀ (k × c0) at the last [`ConstrainedInertia::correct`]: entry (a, r) is the coefficient of
    /// contact column a in row r's correction.
    pub fn coefficients(&self) -> &DMatrix<f64> {
        &self.hc
    }
}
