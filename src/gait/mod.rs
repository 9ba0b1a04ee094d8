//! Gait generation: footsteps over the terrain, ZMP reference, CoM by preview control of the linear inverted
//! pendulum (Kajita et al. 2003), swing-foot trajectories, whole-body IK with the head task.
//!
//! The pipeline ([`plan::GaitPlan::build`]):
//!
//! 1. [`footsteps`]: both feet start together at `start_x`; each step moves the swing foot `step_length` ahead
//!    of the stance foot, shifted to the nearest foothold whose whole sole (plus `edge_margin`) lies on one
//!    tread.
//! 2. Timeline: an initial stand, then per step a single-support phase (the swing) and a double-support phase
//!    (weight transfer), then a final stand.
//! 3. ZMP reference: piecewise constant at the centre of the support foot's sole in single support, moved
//!    linearly to the next support foot through double support ([`plan`]).
//! 4. [`preview`]: the CoM x trajectory from preview control of the cart-table model (Kajita 2003), with the CoM
//!    height of the chosen posture.
//! 5. [`swing`]: swing-foot ankle trajectories whose apex clears the highest terrain under the swept sole by
//!    `swing_clearance`.
//! 6. [`ik`]: whole-body IK (damped Gauss–Newton on the floating-base model) for the feet poses, the CoM x, the
//!    waist height and pitch and the head position of the posture, arms and toes held at the posture, trunk and
//!    neck regularised towards it; joint limits enforced.

pub mod footsteps;
pub mod ik;
mod layout;
pub mod plan;
mod plan_parts;
pub mod preview;
pub mod swing;
mod whole_body;

use crate::dynamics::contact::Side;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Smallest preview weight (`gait.preview.q_error`, `r_input`): 1e-300 left the Riccati iteration unconverged.
pub const MIN_PREVIEW_WEIGHT: f64 = 1e-12;
/// Largest preview weight: 1e30 left the Riccati iteration unconverged, 1e308 overflowed it (exit 4, no field).
pub const MAX_PREVIEW_WEIGHT: f64 = 1e12;

/// The `gait` section. Every field is optional; defaults are documented per field.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct GaitSpec {
    /// Distance from the stance foot to the next footstep, m. Default 0.30. Must be in (0, 1].
    pub step_length: f64,
    /// Duration of one step (single support + double support), s. Default 0.8. Must be in [0.2, 5].
    pub step_period: f64,
    /// Fraction of each step spent in double support. Default 0.2. Must be in (0, 0.9).
    pub double_support_fraction: f64,
    /// Number of steps (swings). Default 8. Must be in [1, 200].
    pub steps: usize,
    /// x of both ankles at the start (feet together), m. Default 0.
    pub start_x: f64,
    /// The foot that swings first. Default `right`.
    pub first_swing: Side,
    /// Standing time before the first step, s. Default 1.0 (with the default period the first weight shift is
    /// then beyond the 1.6 s preview horizon at t = 0, so the CoM starts from rest smoothly). Must be in [0, 10].
    pub initial_stand: f64,
    /// Standing time after the last step, s. Default 1.0. Must be in [0, 10].
    pub final_stand: f64,
    /// Height of the swing apex above the highest terrain under the swept sole, m. Default 0.05. Must be in
    /// (0, 0.5].
    pub swing_clearance: f64,
    /// Minimum distance from a foothold's sole to a riser edge, m. Default 0.02. Must be in [0, 0.2].
    pub edge_margin: f64,
    /// Step lengths the footstep planner may use when it has to move a footstep off an edge, [min, max] m.
    /// Default [0.05, 0.45]. Must satisfy 0 < min ≤ step_length ≤ max ≤ 1.
    pub step_range: [f64; 2],
    /// Preview control of the ZMP.
    pub preview: PreviewSpec,
    /// Whole-body inverse kinematics.
    pub ik: IkSpec,
}

impl Default for GaitSpec {
    fn default() -> Self {
        GaitSpec {
            step_length: 0.30,
            step_period: 0.8,
            double_support_fraction: 0.2,
            steps: 8,
            start_x: 0.0,
            first_swing: Side::Right,
            initial_stand: 1.0,
            final_stand: 1.0,
            swing_clearance: 0.05,
            edge_margin: 0.02,
            step_range: [0.05, 0.45],
            preview: PreviewSpec::default(),
            ik: IkSpec::default(),
        }
    }
}

/// The `gait.preview` section (Kajita et al. 2003, with Katayama's incremental formulation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct PreviewSpec {
    /// Sample time of the cart-table model and of the gait plan, s. Default 0.005. Must be in [0.001, 0.05].
    pub sample_time: f64,
    /// Preview horizon, s. Default 1.6. Must be in [0.1, 5].
    pub horizon: f64,
    /// Weight Q_e of the ZMP tracking error (m⁻²). Default 1. Must be in [1e-12, 1e12].
    pub q_error: f64,
    /// Weight R of the CoM jerk input. Default 1e-6. Must be in [1e-12, 1e12].
    pub r_input: f64,
    /// Passes of Kajita's second-stage correction (the multibody ZMP error of the planned motion fed back
    /// through the preview controller into the CoM trajectory). Default 3. Must be in [0, 20].
    pub corrections: usize,
}

impl Default for PreviewSpec {
    fn default() -> Self {
        PreviewSpec {
            sample_time: 0.005,
            horizon: 1.6,
            q_error: 1.0,
            r_input: 1e-6,
            corrections: 3,
        }
    }
}

/// The `gait.ik` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct IkSpec {
    /// Gauss–Newton iterations at most per plan sample. Default 50. Must be in [1, 1000].
    pub max_iterations: usize,
    /// Convergence: the largest task residual, m or rad. Default 1e-9. Must be > 0.
    pub tolerance: f64,
    /// Levenberg–Marquardt damping λ (added to JᵀJ). Default 1e-8. Must be ≥ 0.
    pub damping: f64,
    /// Weight of the trunk and neck regularisation towards the posture, relative to the tasks (weight 1).
    /// Default 1e-3. Must be > 0.
    pub posture_weight: f64,
    /// A plan whose task residual exceeds this anywhere is rejected (the gait cannot be realised), m.
    /// Default 1e-3. Must be > 0.
    pub max_residual: f64,
}

impl Default for IkSpec {
    fn default() -> Self {
        IkSpec {
            max_iterations: 50,
            tolerance: 1e-9,
            damping: 1e-8,
            posture_weight: 1e-3,
            max_residual: 1e-3,
        }
    }
}

fn check(file: &str, field: &str, ok: bool, v: impl std::fmt::Debug, allowed: &str) -> Result<()> {
    Error::check(file, "gait", field, ok, v, allowed)
}

impl GaitSpec {
    /// Checks every field; errors name the field as `gait.<field>`. Called once, where the problem file is
    /// loaded; [`plan::GaitPlan::build`] takes the section as valid.
    pub fn validate(&self, file: &str) -> Result<()> {
        let fin = |v: f64| v.is_finite();
        let s = self;
        check(
            file,
            "step_length",
            fin(s.step_length) && s.step_length > 0.0 && s.step_length <= 1.0,
            s.step_length,
            "in (0, 1] m",
        )?;
        check(
            file,
            "step_period",
            fin(s.step_period) && (0.2..=5.0).contains(&s.step_period),
            s.step_period,
            "in [0.2, 5] s",
        )?;
        check(
            file,
            "double_support_fraction",
            fin(s.double_support_fraction) && s.double_support_fraction > 0.0 && s.double_support_fraction < 0.9,
            s.double_support_fraction,
            "in (0, 0.9)",
        )?;
        check(file, "steps", (1..=200).contains(&s.steps), s.steps, "in [1, 200]")?;
        check(file, "start_x", fin(s.start_x), s.start_x, "finite (m)")?;
        check(
            file,
            "initial_stand",
            fin(s.initial_stand) && (0.0..=10.0).contains(&s.initial_stand),
            s.initial_stand,
            "in [0, 10] s",
        )?;
        check(
            file,
            "final_stand",
            fin(s.final_stand) && (0.0..=10.0).contains(&s.final_stand),
            s.final_stand,
            "in [0, 10] s",
        )?;
        check(
            file,
            "swing_clearance",
            fin(s.swing_clearance) && s.swing_clearance > 0.0 && s.swing_clearance <= 0.5,
            s.swing_clearance,
            "in (0, 0.5] m",
        )?;
        check(
            file,
            "edge_margin",
            fin(s.edge_margin) && (0.0..=0.2).contains(&s.edge_margin),
            s.edge_margin,
            "in [0, 0.2] m",
        )?;
        let [lo, hi] = s.step_range;
        check(
            file,
            "step_range",
            fin(lo) && fin(hi) && lo > 0.0 && lo <= s.step_length && s.step_length <= hi && hi <= 1.0,
            s.step_range,
            "[min, max] with 0 < min ≤ step_length ≤ max ≤ 1 m",
        )?;
        let p = &s.preview;
        check(
            file,
            "preview.sample_time",
            fin(p.sample_time) && (0.001..=0.05).contains(&p.sample_time),
            p.sample_time,
            "in [0.001, 0.05] s",
        )?;
        check(
            file,
            "preview.horizon",
            fin(p.horizon) && (0.1..=5.0).contains(&p.horizon),
            p.horizon,
            "in [0.1, 5] s",
        )?;
        check(
            file,
            "preview.q_error",
            fin(p.q_error) && (MIN_PREVIEW_WEIGHT..=MAX_PREVIEW_WEIGHT).contains(&p.q_error),
            p.q_error,
            "in [1e-12, 1e12]",
        )?;
        check(
            file,
            "preview.r_input",
            fin(p.r_input) && (MIN_PREVIEW_WEIGHT..=MAX_PREVIEW_WEIGHT).contains(&p.r_input),
            p.r_input,
            "in [1e-12, 1e12]",
        )?;
        check(
            file,
            "preview.corrections",
            p.corrections <= 20,
            p.corrections,
            "in [0, 20]",
        )?;
        let k = &s.ik;
        check(
            file,
            "ik.max_iterations",
            (1..=1000).contains(&k.max_iterations),
            k.max_iterations,
            "in [1, 1000]",
        )?;
        check(
            file,
            "ik.tolerance",
            fin(k.tolerance) && k.tolerance > 0.0,
            k.tolerance,
            "> 0",
        )?;
        check(file, "ik.damping", fin(k.damping) && k.damping >= 0.0, k.damping, "≥ 0")?;
        check(
            file,
            "ik.posture_weight",
            fin(k.posture_weight) && k.posture_weight > 0.0,
            k.posture_weight,
            "> 0",
        )?;
        check(
            file,
            "ik.max_residual",
            fin(k.max_residual) && k.max_residual > 0.0,
            k.max_residual,
            "> 0 m",
        )?;
        Ok(())
    }

    /// Duration of the single-support part of a step, s.
    pub fn single_support(&self) -> f64 {
        self.step_period * (1.0 - self.double_support_fraction)
    }

    /// Duration of the double-support part of a step, s.
    pub fn double_support(&self) -> f64 {
        self.step_period * self.double_support_fraction
    }
}
