//! A point of the posture problem evaluated for reports: DRMSI, waist height, head, CoM, ZMP and the worst
//! constraint.

use super::posture::PostureProblem;
use super::problem;
use crate::posture::WAIST_HEIGHT;
use serde::Serialize;

/// A point of the posture problem, evaluated for reports.
#[derive(Clone, Debug, Serialize)]
pub struct PointReport {
    /// q in URDF joint order (q order: base x, z in m, pitch in rad, then joints in rad).
    pub q: Vec<f64>,
    /// DRMSI (Eq. 25), raw (unscaled).
    pub drmsi: f64,
    /// Base z (the hip point), m; NaN (JSON null) for a fixed base.
    pub waist_height: f64,
    /// Head-tip (task point) world position [x, z], m.
    pub head: [f64; 2],
    /// Head-tip height minus its target, m.
    pub head_error: f64,
    /// Centre of mass, world [x, z], m.
    pub com: [f64; 2],
    /// ZMP x (per `optimize.zmp.mode`), world, m.
    pub zmp: f64,
    /// Distance from the ZMP to the nearest support-polygon edge (positive inside), m.
    pub zmp_margin: Option<f64>,
    /// Largest constraint violation, m or rad.
    pub max_violation: f64,
    /// The constraint violated most.
    pub worst_constraint: String,
}

/// Evaluates decision vector `x` of `p` for reports (one DRMSI evaluation counted).
pub fn evaluate_point(p: &PostureProblem, x: &[f64]) -> PointReport {
    let q = p.q_of(x);
    let drmsi = p.drmsi(x);
    let head = p.head_position(x);
    let (com, zmp) = p.com_zmp(x);
    let (max_violation, worst_constraint) = problem::violation(p, x);
    PointReport {
        waist_height: if p.model.floating_base {
            q[WAIST_HEIGHT]
        } else {
            f64::NAN
        },
        q,
        drmsi,
        head,
        head_error: head[1] - p.head_target(),
        com,
        zmp,
        zmp_margin: p.zmp_margin(x),
        max_violation,
        worst_constraint,
    }
}
