//! The pieces a gait plan is made of: the gait phase, what the gait takes from the posture, one step and one
//! sample of the plan ([`super::plan::GaitPlan`] holds them; [`super::layout`] and the whole-body passes fill them).

use super::swing::Swing;
use crate::dynamics::contact::Side;
use crate::dynamics::{com, kinematics, Data};
use crate::model::Model;
use crate::posture::PostureSpec;

/// Gait phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Initial or final stand (double support, no step).
    Stand,
    /// Single support (one foot swings).
    Single,
    /// Double support (weight transfer).
    Double,
}

impl Phase {
    /// The phase's spelling (`stand`, `single`, `double`; the CSV's `phase`).
    pub fn name(self) -> &'static str {
        match self {
            Phase::Stand => "stand",
            Phase::Single => "single",
            Phase::Double => "double",
        }
    }
}

/// What the gait takes from the posture (heights relative to the posture's ground: its support contact point).
#[derive(Clone, Debug, PartialEq)]
pub struct PostureRef {
    /// The posture's configuration (q order).
    pub q: Vec<f64>,
    /// Waist (base body origin) height above the ground, m.
    pub waist_height: f64,
    /// Waist pitch, rad.
    pub waist_pitch: f64,
    /// Head-tip height above the ground, m.
    pub head_height: f64,
    /// Head-tip x minus CoM x, m.
    pub head_dx: f64,
    /// CoM height above the ground (the cart-table z_c), m.
    pub com_height: f64,
}

impl PostureRef {
    /// Needs a floating-base model with feet and a head; the posture validated against it.
    pub fn new(model: &Model, posture: &PostureSpec) -> Self {
        let q = posture.to_q(model);
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, &q);
        let ground = posture
            .contacts
            .first()
            .map(|c| d.point_position(model, c.body_and_point(model).1)[1])
            .unwrap_or(0.0);
        let waist = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(0);
        let (_, hp) = model.head.expect("head");
        let head = d.point_position(model, hp);
        let c = com::center_of_mass(model, &d);
        PostureRef {
            waist_height: d.origin[waist][1] - ground,
            waist_pitch: d.angle[waist],
            head_height: head[1] - ground,
            head_dx: head[0] - c[0],
            com_height: c[1] - ground,
            q,
        }
    }
}

/// One step of the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct StepPlan {
    /// 1-based.
    pub index: usize,
    /// Swing foot.
    pub side: Side,
    /// Stance foot ankle x, m.
    pub stance_x: f64,
    /// The swing foot's ankle trajectory.
    pub swing: Swing,
    /// Lift-off, touchdown (end of single support) and end of the step (end of double support), s.
    pub t_liftoff: f64,
    /// End of single support (touchdown), s.
    pub t_touchdown: f64,
    /// End of double support (end of the step), s.
    pub t_end: f64,
}

/// One sample of the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSample {
    /// Time, s.
    pub t: f64,
    /// Joint references (q order) and their rates.
    pub q: Vec<f64>,
    /// Joint reference rates q̇_ref (central differences), m/s or rad/s.
    pub v: Vec<f64>,
    /// ZMP reference x, m.
    pub zmp_ref: f64,
    /// Cart-table CoM state [c, ċ, c̈] (x) and the cart-table ZMP.
    pub com: [f64; 3],
    /// ZMP of the cart-table model, m.
    pub zmp_cart: f64,
    /// ZMP of the planned whole-body motion (RNEA, finite-difference accelerations) on the ground level.
    pub zmp_multibody: f64,
    /// Feed-forward joint torques of the planned motion (nv, 0 on base joints): contact-consistent inverse
    /// dynamics (RNEA at the references with the ground wrench shared by the feet with the planned weights, see
    /// [`crate::dynamics::contact_consistent::contact_consistent`]) plus the viscous friction D q̇_ref.
    pub tau: Vec<f64>,
    /// Desired head-tip position (that of the IK solution), m.
    pub head: [f64; 2],
    /// Support foot (Eq. 27 and the DRMSI's support).
    pub support: Side,
    /// Planned load weights [right, left].
    pub weights: [f64; 2],
    /// Gait phase.
    pub phase: Phase,
    /// Current step (1-based); 0 before the first, steps + 1 after the last.
    pub step: usize,
    /// Ground level g(t), m.
    pub ground: f64,
    /// Ankle x, z, pitch targets [right, left].
    pub feet: [[f64; 3]; 2],
    /// Largest IK task residual of this sample, m or rad.
    pub ik_residual: f64,
}
