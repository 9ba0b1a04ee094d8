//! The `optimize` section: decision variables, the head task, the ZMP constraint, foot placement and the solver.
//! Every field has a documented unit and default; `validate` names the offending field.

use crate::error::{Error, Result};
use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Smallest `solver.feasibility_tolerance`, m or rad.
pub const MIN_FEASIBILITY_TOLERANCE: f64 = 1e-14;

/// `[lower, upper]` bounds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower bound (m or rad, as the bounded variable).
    pub lower: f64,
    /// Upper bound (m or rad, as the bounded variable).
    pub upper: f64,
}

/// The head task (the paper's work-1: keep the head at its desired height).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct HeadTaskSpec {
    /// Desired head-tip height (world z), m. Default: the nominal posture's head height.
    pub height: Option<f64>,
    /// Desired head-tip x (world), m. Default: free.
    pub x: Option<f64>,
}

/// How the ZMP is computed for the constraint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum ZmpMode {
    /// Standing still: the ZMP is the ground projection of the CoM. Default.
    #[default]
    Static,
    /// With a given CoM acceleration `[a_x, a_z]`: x_zmp = x_c − (z_c − h) a_x / (g + a_z), h the support height.
    ComAcceleration,
}

/// The ZMP constraint: the ZMP stays inside the support polygon shrunk by `margin`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ZmpSpec {
    /// How the ZMP is computed. Default `static`.
    pub mode: ZmpMode,
    /// Distance the ZMP must keep from the support polygon's edges, m (≥ 0). Default 0.02.
    pub margin: f64,
    /// CoM acceleration `[a_x, a_z]` for `com_acceleration` mode, m/s². Default `[0, 0]`.
    pub com_acceleration: [f64; 2],
}

impl Default for ZmpSpec {
    fn default() -> Self {
        ZmpSpec {
            mode: ZmpMode::Static,
            margin: 0.02,
            com_acceleration: [0.0, 0.0],
        }
    }
}

/// Where the feet stand (the contact state itself is `posture.contacts`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct StanceSpec {
    /// x of the support foot's reference point (ball for `surface`, toe tip for `toe`/`toe_tip`, heel for
    /// `heel`), m. Default 0.
    pub support_x: f64,
    /// In double support: x distance from the support foot's reference point to the other foot's, m.
    /// Default: where the nominal posture puts it.
    pub step_length: Option<f64>,
    /// In single support: the lifted foot's contact points must stay this far above the terrain, m. Default 0.02.
    pub swing_clearance: f64,
}

impl Default for StanceSpec {
    fn default() -> Self {
        StanceSpec {
            support_x: 0.0,
            step_length: None,
            swing_clearance: 0.02,
        }
    }
}

/// The optimisation method (`optimize.solver.method`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Sequential quadratic programming: central-difference gradient, constraints linearised, each step a
    /// clarabel QP with a trust region, equality constraints restored by projection. Default.
    #[default]
    Sqp,
    /// argmin's Nelder–Mead over the free variables, each point projected on the equality constraints,
    /// inequalities by an exact (ℓ1) penalty.
    NelderMead,
}

impl std::str::FromStr for Method {
    type Err = String;

    /// `sqp` or `nelder_mead` (also `nelder-mead`), as `--method` and Python's `method=` take them; the error
    /// lists the values (the CLI and Python parse with this, so they cannot drift).
    fn from_str(s: &str) -> std::result::Result<Method, String> {
        match s {
            "sqp" => Ok(Method::Sqp),
            "nelder_mead" | "nelder-mead" => Ok(Method::NelderMead),
            _ => Err(format!("unknown method {s:?}; expected sqp or nelder_mead")),
        }
    }
}

/// The SQP's Hessian of the Lagrangian.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum HessianKind {
    /// Forward differences of the Lagrangian gradient, eigenvalues floored to keep it positive definite.
    /// Default: DRMSI is strongly curved, and BFGS builds that curvature up too slowly.
    #[default]
    FiniteDifference,
    /// Damped BFGS updates from the identity.
    Bfgs,
}

/// How the SQP differentiates DRMSI (its gradient, and so the finite-difference Hessian built from gradients).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum GradientKind {
    /// The exact gradient (reverse mode through M_c⁻¹, the task projector and the singular values): one
    /// gradient costs about three DRMSI evaluations. Default.
    #[default]
    Analytic,
    /// Central differences with step `fd_step` (2·n evaluations per gradient), kept for cross-checking.
    FiniteDifference,
}

/// A start point: partial posture overrides of the nominal.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct Seed {
    /// Joint angles by name, rad.
    pub joints: BTreeMap<String, f64>,
    /// Waist (hip-point) height, m.
    pub waist_height: Option<f64>,
}

/// The solver settings (`optimize.solver`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSpec {
    /// The method. Default `sqp`.
    pub method: Method,
    /// Iteration limit, in [1, 100000]. Default 200. SQP: iterations. Nelder–Mead: each of its 8 restarts runs
    /// max(5 × this, 60 × free variables) iterations.
    pub max_iterations: usize,
    /// Stop when the step is below this (∞-norm, rad or m). Default 1e-7.
    pub step_tolerance: f64,
    /// Constraint violation accepted as feasible, m or rad. Default 1e-9. Must be ≥ [`MIN_FEASIBILITY_TOLERANCE`]:
    /// below it the round-off of the constraints themselves (≈ 1e-16 m) would decide feasibility.
    pub feasibility_tolerance: f64,
    /// Initial trust-region radius (∞-norm), rad or m. Default 0.1.
    pub trust_radius: f64,
    /// Central-difference step for the DRMSI gradient when `gradient` is `finite_difference`, and the fallback
    /// at postures where the exact gradient is undefined (a rank-deficient prior task). Default 1e-5.
    pub fd_step: f64,
    /// Extra start points given explicitly (the nominal is always one), at most 1000. Default none.
    pub seeds: Vec<Seed>,
    /// Total number of generated starts: the nominal plus `starts − 1` deterministic perturbations of it (each
    /// free joint moved uniformly within ±`start_spread` rad, inside its bounds). Default 8. DRMSI has several
    /// local maxima; the best of all starts is reported. In [1, 1000].
    pub starts: usize,
    /// Spread of the generated starts, rad. Default 0.3.
    pub start_spread: f64,
    /// Seed of the generated starts (change it to draw a different set). Default 1.
    pub start_seed: u64,
    /// SQP Hessian. Default `finite_difference`.
    pub hessian: HessianKind,
    /// DRMSI gradient: `analytic` (default) or `finite_difference`.
    pub gradient: GradientKind,
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            method: Method::Sqp,
            max_iterations: 200,
            step_tolerance: 1e-7,
            feasibility_tolerance: 1e-9,
            trust_radius: 0.1,
            fd_step: 1e-5,
            seeds: Vec::new(),
            starts: 8,
            start_spread: 0.3,
            start_seed: 1,
            hessian: HessianKind::FiniteDifference,
            gradient: GradientKind::Analytic,
        }
    }
}

/// The `optimize` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct OptimizeSpec {
    /// Joints held at their nominal value. Default: the arm joints (shoulders, elbows, wrists).
    pub frozen: Option<Vec<String>>,
    /// Bounds of the waist (hip-point) height, world z, m. Default [0.55, 0.95].
    pub waist_height: Bounds,
    /// Tighter joint bounds by name, rad (within the model's limits).
    pub joint_bounds: BTreeMap<String, Bounds>,
    /// The head task (the paper's prior task kept as equality constraints).
    pub head: HeadTaskSpec,
    /// The ZMP constraint.
    pub zmp: ZmpSpec,
    /// Where the feet stand.
    pub stance: StanceSpec,
    /// Solver settings and start points.
    pub solver: SolverSpec,
}

impl Default for OptimizeSpec {
    fn default() -> Self {
        OptimizeSpec {
            frozen: None,
            waist_height: Bounds {
                lower: 0.55,
                upper: 0.95,
            },
            joint_bounds: BTreeMap::new(),
            head: HeadTaskSpec::default(),
            zmp: ZmpSpec::default(),
            stance: StanceSpec::default(),
            solver: SolverSpec::default(),
        }
    }
}

impl OptimizeSpec {
    /// Frozen joint names (the default: every joint whose name contains shoulder, elbow or wrist).
    pub fn frozen_joints(&self, model: &Model) -> Vec<String> {
        match &self.frozen {
            Some(v) => v.clone(),
            None => (0..model.nv)
                .filter(|&i| model.actuated[i])
                .map(|i| model.joint_name[i].clone())
                .filter(|n| ["shoulder", "elbow", "wrist"].iter().any(|w| n.contains(w)))
                .collect(),
        }
    }

    /// Checks every field (names of joints against the model, finite values, bounds ordered and within the
    /// model's limits, counts ≥ 1); `file` names the problem file. Called once, where the problem is loaded.
    pub fn validate(&self, model: &Model, file: &str) -> Result<()> {
        let bad = |f: &str, m: String| Error::invalid(file, format!("optimize.{f}"), m);
        let joint = |name: &str| model.joint_index(name).filter(|&i| model.actuated[i]);
        let allowed = || model.actuated_joint_list();
        if let Some(fr) = &self.frozen {
            for (k, n) in fr.iter().enumerate() {
                if joint(n).is_none() {
                    return Err(bad(
                        &format!("frozen[{k}]"),
                        format!("unknown joint {n:?}; expected one of {}", allowed()),
                    ));
                }
            }
        }
        let w = self.waist_height;
        if !(w.lower.is_finite() && w.upper.is_finite() && w.lower < w.upper) {
            return Err(bad(
                "waist_height",
                format!("need finite lower < upper, m (got [{}, {}])", w.lower, w.upper),
            ));
        }
        for (n, b) in &self.joint_bounds {
            let Some(i) = joint(n) else {
                return Err(bad(
                    &format!("joint_bounds.{n}"),
                    format!("unknown joint {n:?}; expected one of {}", allowed()),
                ));
            };
            if !(b.lower.is_finite() && b.upper.is_finite() && b.lower <= b.upper) {
                return Err(bad(
                    &format!("joint_bounds.{n}"),
                    "need finite lower ≤ upper, rad".into(),
                ));
            }
            if b.lower < model.lower[i] - 1e-12 || b.upper > model.upper[i] + 1e-12 {
                return Err(bad(
                    &format!("joint_bounds.{n}"),
                    format!(
                        "must lie within the model's limits [{}, {}] rad",
                        model.lower[i], model.upper[i]
                    ),
                ));
            }
        }
        for (f, v) in [("head.height", self.head.height), ("head.x", self.head.x)] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(bad(f, format!("must be finite, m (got {})", crate::error::num(v))));
                }
            }
        }
        if !(self.zmp.margin.is_finite() && self.zmp.margin >= 0.0) {
            return Err(bad(
                "zmp.margin",
                format!("must be ≥ 0 m (got {})", crate::error::num(self.zmp.margin)),
            ));
        }
        if !self.zmp.com_acceleration.iter().all(|a| a.is_finite()) {
            return Err(bad("zmp.com_acceleration", "must be two finite numbers, m/s²".into()));
        }
        if !self.stance.support_x.is_finite() {
            return Err(bad("stance.support_x", "must be finite, m".into()));
        }
        if let Some(s) = self.stance.step_length {
            if !s.is_finite() {
                return Err(bad("stance.step_length", "must be finite, m".into()));
            }
        }
        if !(self.stance.swing_clearance.is_finite() && self.stance.swing_clearance >= 0.0) {
            return Err(bad("stance.swing_clearance", "must be ≥ 0 m".into()));
        }
        let s = &self.solver;
        if s.max_iterations == 0 {
            return Err(bad("solver.max_iterations", "must be ≥ 1".into()));
        }
        for (f, v) in [
            ("solver.step_tolerance", s.step_tolerance),
            ("solver.feasibility_tolerance", s.feasibility_tolerance),
            ("solver.trust_radius", s.trust_radius),
            ("solver.fd_step", s.fd_step),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(f, format!("must be finite and > 0 (got {})", crate::error::num(v))));
            }
        }
        if s.feasibility_tolerance < MIN_FEASIBILITY_TOLERANCE {
            return Err(bad(
                "solver.feasibility_tolerance",
                format!(
                    "must be ≥ {MIN_FEASIBILITY_TOLERANCE:e} m or rad, above the constraints' round-off (got {})",
                    crate::error::num(s.feasibility_tolerance)
                ),
            ));
        }
        if s.starts == 0 {
            return Err(bad("solver.starts", "must be ≥ 1 (the nominal)".into()));
        }
        if !(s.start_spread.is_finite() && s.start_spread >= 0.0) {
            return Err(bad(
                "solver.start_spread",
                format!("must be ≥ 0 rad (got {})", crate::error::num(s.start_spread)),
            ));
        }
        for (k, seed) in s.seeds.iter().enumerate() {
            for (n, v) in &seed.joints {
                if joint(n).is_none() {
                    return Err(bad(
                        &format!("solver.seeds[{k}].joints.{n}"),
                        format!("unknown joint; expected one of {}", allowed()),
                    ));
                }
                if !v.is_finite() {
                    return Err(bad(
                        &format!("solver.seeds[{k}].joints.{n}"),
                        "must be finite, rad".into(),
                    ));
                }
            }
            if let Some(h) = seed.waist_height {
                if !h.is_finite() {
                    return Err(bad(
                        &format!("solver.seeds[{k}].waist_height"),
                        "must be finite, m".into(),
                    ));
                }
            }
        }
        Ok(())
    }
}
