//! The problem file's `index` section: which links, the prior task, scale, rank mode, tolerance, weights.
//! Every default is the paper's choice.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How the rank a_j of Λ_j (the number of singular values multiplied in Eq. 21) is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum RankMode {
    /// The link's generic rank for the contact state and task (its rank at generic postures), so that w_j falls
    /// continuously to 0 as a posture turns singular. Default.
    #[default]
    Structural,
    /// The numeric rank at the current posture (the paper's literal reading): singular values above
    /// `tolerance · σ_max`. DRMSI jumps at singular postures.
    Numeric,
}

/// The constant c of the volume V_j = c · w_j (Eqs. 22–23).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum VolumeConstant {
    /// c by the dimension a actually spanned: c₁ = 2 (segment length), c₂ = π (ellipse area), c₃ = 4π/3. Default.
    #[default]
    Spanned,
    /// The paper's literal c_m of Eq. (23) with m the task-space dimension of the link tip (2 in the plane),
    /// whatever the rank.
    Paper,
}

/// A component of the prior task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TaskComponent {
    /// World x of the task point (m/s² row of A).
    X,
    /// World z of the task point (m/s² row of A).
    Z,
    /// World pitch of the task link (rad/s² row of A).
    Pitch,
}

/// The prior task (Eqs. 9–10): an acceleration of a point of the task link, by default the head tip's
/// position (x, z).
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct PriorTask {
    /// Task link (body) name. Default: the model's head body.
    pub link: Option<String>,
    /// Named point on the task link. Default: the link's tip (`<link>_tip`), or the model's head point.
    pub point: Option<String>,
    /// Constrained components, in row order. Default `["x", "z"]`; `["x", "z", "pitch"]` adds head pitch.
    pub components: Vec<TaskComponent>,
}

impl Default for PriorTask {
    fn default() -> Self {
        PriorTask {
            link: None,
            point: None,
            components: vec![TaskComponent::X, TaskComponent::Z],
        }
    }
}

/// The `index` section.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct IndexSettings {
    /// Links whose DRMEs enter the index, from the support foot to the task link (which must come last). Empty
    /// (default): every body on the tree path from the support body (excluded) to the task link, skipping a
    /// body whose tip coincides with the previous link's tip at every posture (the waist, which has no sagittal
    /// length in the default model).
    pub links: Vec<String>,
    /// The prior task (Eqs. 9–10). Default: the head tip's x and z.
    pub prior_task: PriorTask,
    /// Singular-value scale s of Eq. (21): the paper's "enlarged a hundredfold". Default 100. Must be > 0.
    pub scale: f64,
    /// How the rank a_j of Eq. (21) is chosen. Default `structural`.
    pub rank: RankMode,
    /// Relative tolerance of the numeric rank: σ_{j,i} counts if > tolerance · σ_{j,1}, and a link counts at all
    /// if σ_{j,1} > tolerance · max_k σ_{k,1}. Default 1e-9. Must be ≥ 0 and < 1.
    pub tolerance: f64,
    /// The constant c of Eq. (22). Default `spanned`.
    pub volume_constant: VolumeConstant,
    /// Weight a_j per link name (numeric value of a_j, unit m^-rank). Default 1 for every link (Eq. 25).
    pub weights: BTreeMap<String, f64>,
    /// Include the task link's own ellipse in the sum. The paper excludes it (the head keeps its position): false.
    pub include_task_link: bool,
    /// Normalise torques by the joint torque limits: τ̃ = T u, T = diag(effort), ‖u‖ ≤ 1 (beyond the paper).
    /// Default false (the paper's ‖τ̃‖ ≤ 1 in N·m).
    pub normalize_torques: bool,
}

impl Default for IndexSettings {
    fn default() -> Self {
        IndexSettings {
            links: Vec::new(),
            prior_task: PriorTask::default(),
            scale: 100.0,
            rank: RankMode::Structural,
            tolerance: 1e-9,
            volume_constant: VolumeConstant::Spanned,
            weights: BTreeMap::new(),
            include_task_link: false,
            normalize_torques: false,
        }
    }
}

impl IndexSettings {
    /// Checks the numeric settings (the scale s > 0, the rank tolerance in [0, 1)); `file` names the problem
    /// file. Called once, where the problem is loaded; the workspaces assume it passed.
    pub fn validate(&self, file: &str) -> Result<()> {
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(Error::invalid(
                file,
                "index.scale",
                format!("must be finite and > 0 (got {})", crate::error::num(self.scale)),
            ));
        }
        if !(self.tolerance.is_finite() && (0.0..1.0).contains(&self.tolerance)) {
            return Err(Error::invalid(
                file,
                "index.tolerance",
                format!("must be ≥ 0 and < 1 (got {})", crate::error::num(self.tolerance)),
            ));
        }
        Ok(())
    }
}

/// c_a for an ellipsoid spanning `a` dimensions: 0 (a point), 2, π, 4π/3 (Eq. 23 evaluated at m = a).
pub fn unit_ball_volume(a: usize) -> f64 {
    match a {
        0 => 0.0,
        1 => 2.0,
        2 => std::f64::consts::PI,
        3 => 4.0 * std::f64::consts::PI / 3.0,
        _ => {
            // Eq. (23) for general m.
            let m = a;
            let two_pi = 2.0 * std::f64::consts::PI;
            if m % 2 == 1 {
                let den: f64 = (1..=m).step_by(2).map(|k| k as f64).product();
                2.0 * two_pi.powi(((m - 1) / 2) as i32) / den
            } else {
                let den: f64 = (2..=m).step_by(2).map(|k| k as f64).product();
                two_pi.powi((m / 2) as i32) / den
            }
        }
    }
}
