//! The posture problem: maximise DRMSI over the free variables (waist height = base z, base x and pitch, the
//! non-frozen joints) subject to
//!
//! * foot placement (equalities): each contact's reference point at its target on the terrain and the foot
//!   (or toe segment) level; in surface contact the toe segment lies flat too; in double support the second
//!   foot is the closed chain's other end;
//! * the head task (equalities): head-tip height (and x if given) at the desired values;
//! * the ZMP inside the support polygon shrunk by the margin (inequalities), and in single support the lifted
//!   foot above the terrain (inequalities);
//! * bounds: joint limits, waist-height bounds ([`build::BASE_X_BOUND`], [`build::BASE_PITCH_BOUND`] for the
//!   rest of the base).
//!
//! The cost handed to the solvers is `−DRMSI / DRMSI_nominal` (minimised, scaled to ≈ −1).

pub mod build;
mod constraints;

use super::spec::ZmpMode;
use crate::dynamics::contact::Contact;
use crate::dynamics::{com, kinematics, Data};
use crate::manipulability::DrmWorkspace;
use crate::model::Model;
use crate::terrain::TerrainSpec;
use nalgebra::DMatrix;
use std::cell::{Cell, RefCell};

/// What an equality row constrains: a world coordinate (m) of a body-fixed point (body index, point in the body
/// frame, m), or a body's world pitch (rad).
#[derive(Clone, Debug)]
enum EqKind {
    /// World x of a body point.
    X { body: usize, local: [f64; 2] },
    /// World z of a body point.
    Z { body: usize, local: [f64; 2] },
    /// World angle of a body.
    Pitch(usize),
}

/// One equality constraint: its kind, target (m or rad) and name for reports.
#[derive(Clone, Debug)]
struct EqRow {
    kind: EqKind,
    target: f64,
    name: String,
}

/// The posture optimisation problem (implements [`super::problem::ConstrainedProblem`]).
pub struct PostureProblem {
    /// The robot (the problem's model, unchanged).
    pub model: Model,
    /// Contact state, support foot first.
    pub contacts: Vec<Contact>,
    /// The ground.
    pub terrain: TerrainSpec,
    /// q indices of the decision variables.
    pub free: Vec<usize>,
    /// Full q holding the frozen values.
    pub q_fixed: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    eqs: Vec<EqRow>,
    /// Allowed ZMP interval (support polygon shrunk by the margin); `None` for a fixed base.
    pub zmp_interval: Option<[f64; 2]>,
    /// The full support polygon `[x_min, x_max]`, world x, m.
    pub polygon: Option<[f64; 2]>,
    /// Terrain height under the support foot, m.
    pub support_height: f64,
    zmp_mode: ZmpMode,
    com_acc: [f64; 2],
    /// Points of the lifted foot (single support) and their clearance above the terrain, m.
    swing_points: Vec<usize>,
    clearance: f64,
    /// DRMSI scale (nominal DRMSI): the cost is −DRMSI / f_scale.
    pub f_scale: f64,
    fd_step: f64,
    /// Exact DRMSI gradient (`solver.gradient = analytic`) instead of central differences.
    analytic_gradient: bool,
    grad_q: RefCell<Vec<f64>>,
    ws: RefCell<DrmWorkspace>,
    data: RefCell<Data>,
    jac: RefCell<DMatrix<f64>>,
    q_scratch: RefCell<Vec<f64>>,
    /// DRMSI evaluations so far (an exact gradient counts as one).
    pub evaluations: Cell<usize>,
    /// The task (head) body index (the index chain's task link).
    pub task_body: usize,
    /// The task point in the task body's frame, m.
    pub task_local: [f64; 2],
    /// URDF frame whose origin is the task point.
    pub task_frame: String,
}

impl PostureProblem {
    /// Decision vector of a full configuration (q order).
    pub fn x_of(&self, q: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&i| q[i]).collect()
    }

    /// Full configuration (q order) of a decision vector, the frozen and fixed values from `q_fixed`.
    pub fn q_of(&self, x: &[f64]) -> Vec<f64> {
        let mut q = self.q_fixed.clone();
        for (k, &i) in self.free.iter().enumerate() {
            q[i] = x[k];
        }
        q
    }

    fn fill_q(&self, x: &[f64]) -> std::cell::RefMut<'_, Vec<f64>> {
        let mut q = self.q_scratch.borrow_mut();
        q.copy_from_slice(&self.q_fixed);
        for (k, &i) in self.free.iter().enumerate() {
            q[i] = x[k];
        }
        q
    }

    /// DRMSI (Eq. 25) at a decision vector (raw, unscaled; one evaluation counted). NaN if the evaluation fails numerically.
    pub fn drmsi(&self, x: &[f64]) -> f64 {
        self.evaluations.set(self.evaluations.get() + 1);
        let q = self.fill_q(x);
        self.ws.borrow_mut().evaluate(&self.model, &q).unwrap_or(f64::NAN)
    }

    /// Head-tip (task point) world position [x, z], m.
    pub fn head_position(&self, x: &[f64]) -> [f64; 2] {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        d.body_point(self.task_body, self.task_local)
    }

    /// Desired head height (world z of the task point), m; NaN if the problem has none.
    pub fn head_target(&self) -> f64 {
        self.eqs
            .iter()
            .rev()
            .find(|e| e.name.starts_with("head height"))
            .map(|e| e.target)
            .unwrap_or(f64::NAN)
    }

    /// CoM (world [x, z], m) and ZMP x (world, m; per `optimize.zmp.mode`) at a decision vector.
    pub fn com_zmp(&self, x: &[f64]) -> ([f64; 2], f64) {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        let c = com::center_of_mass(&self.model, &d);
        (c, self.zmp_of(c))
    }

    fn zmp_of(&self, c: [f64; 2]) -> f64 {
        match self.zmp_mode {
            ZmpMode::Static => c[0],
            ZmpMode::ComAcceleration => {
                let g = self.model.gravity;
                c[0] - (c[1] - self.support_height) * self.com_acc[0] / (g + self.com_acc[1])
            }
        }
    }

    /// Signed distance of the ZMP to the nearest edge of the full support polygon (positive inside), m.
    pub fn zmp_margin(&self, x: &[f64]) -> Option<f64> {
        let (_, z) = self.com_zmp(x);
        self.polygon.map(|p| (z - p[0]).min(p[1] - z))
    }

    /// Names of the equality constraints, in row order.
    pub fn eq_names(&self) -> Vec<String> {
        self.eqs.iter().map(|e| e.name.clone()).collect()
    }
}
