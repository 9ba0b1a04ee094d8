//! The walking controller: joint PD on the gait references, gravity compensation, visual lifting (Eq. 27),
//! torque limits.
//!
//! `τ = kp (q_ref − q) + kd (q̇_ref − q̇) + τ_g + τ_h`, clamped to the model's `effort` (the PD part is integrated
//! implicitly by the plant, see [`super::integrator`]).
//!
//! **Feed-forward** (`simulation.control.feedforward`, a documented choice): by default the plan's
//! contact-consistent inverse dynamics (RNEA of the planned motion, the required ground wrench shared by the
//! feet with the planned weights, plus the viscous friction of the planned rates). Alternatively
//! **gravity compensation**: the actuated part of the gravity torques at the *current* posture, made
//! contact-consistent: the gravity wrench W (total weight and its moment) is carried by the feet
//! in support, shared by the gait's planned load weights w_s (Σ w_s = 1; 1/0 in single support, a linear ramp
//! in double support). Foot s receives the force w_s·W at a centre of pressure on its sole; the CoPs are the foot
//! centres shifted by one common offset chosen so that the moments balance. Then `τ_g = g(q) − Σ_s J_sᵀ F_s`
//! has zero base rows: it holds the robot in static equilibrium on its feet whatever the posture.
//!
//! **Visual lifting** (Eq. 27): `τ_h = J_hᵀ K_p δψ`, δψ = desired − current head-tip position (x, z),
//! K_p = diag[k_x, k_y, k_z] with k_y lateral — **k_y has no effect in the sagittal plane**. J_h is the head-tip
//! position Jacobian on the chain from the support foot to the head (the paper's q1…q4, q8…q10, q17) with the
//! support body fixed. In a waist-rooted tree that is the head's own chain for the trunk and neck joints and
//! minus the support leg's chain: with the support body fixed, rotating a support-leg joint moves the part above
//! it the opposite way. Equivalently τ_h is the generalised force of the spatial force F = (K_p δψ at the head)
//! applied to the head and −F applied to the support body; the base rows cancel exactly. The support body is
//! the support foot, or its toe segment when the foot is on its toe.

use super::integrator::Actuation;
use super::ControlSpec;
use crate::dynamics::contact::Side;
use crate::dynamics::contact_consistent::contact_consistent;
use crate::dynamics::{rnea, Data, Force};
use crate::error::{Error, Result};
use crate::model::{joint_groups, JointGroup, Model, NONE};

/// Joint PD gains per dof (0 on base joints), from the `simulation.control` groups and overrides.
#[derive(Clone, Debug)]
pub struct JointGains {
    /// Proportional gain per dof, N·m/rad (N/m on slides).
    pub kp: Vec<f64>,
    /// Derivative gain per dof, N·m·s/rad.
    pub kd: Vec<f64>,
    /// Group of each dof (base, leg, toe, trunk, neck, arm).
    pub group: Vec<JointGroup>,
}

impl JointGains {
    /// The gains of `spec`'s groups and per-joint overrides; errors name an unknown joint in `file`.
    pub fn new(model: &Model, spec: &ControlSpec, file: &str) -> Result<Self> {
        let n = model.nv;
        let group = joint_groups(model);
        let mut kp = vec![0.0; n];
        let mut kd = vec![0.0; n];
        for i in 0..n {
            let pd = match group[i] {
                JointGroup::Base => [0.0, 0.0],
                JointGroup::Toe => spec.toe,
                JointGroup::Leg => spec.leg,
                JointGroup::Neck => spec.neck,
                JointGroup::Trunk => spec.trunk,
                JointGroup::Arm => spec.arm,
            };
            kp[i] = pd[0];
            kd[i] = pd[1];
        }
        for (name, pd) in &spec.joints {
            let Some(i) = model.joint_index(name).filter(|&i| model.actuated[i]) else {
                let all: Vec<&str> = (0..n)
                    .filter(|&i| model.actuated[i])
                    .map(|i| model.joint_name[i].as_str())
                    .collect();
                return Err(Error::invalid(
                    file,
                    format!("simulation.control.joints.{name}"),
                    format!("unknown joint; expected one of {}", all.join(", ")),
                ));
            };
            kp[i] = pd[0];
            kd[i] = pd[1];
        }
        Ok(JointGains { kp, kd, group })
    }
}

/// What the gait asks for at one instant.
#[derive(Clone, Copy, Debug)]
pub struct Targets<'a> {
    /// Joint position references (nv, q order), m or rad.
    pub q_ref: &'a [f64],
    /// Joint rate references (nv), m/s or rad/s.
    pub v_ref: &'a [f64],
    /// Desired head-tip position (x, z), world, m.
    pub head: [f64; 2],
    /// Support foot (for Eq. 27).
    pub support: Side,
    /// Planned load weights of the right and left feet (sum 1).
    pub weights: [f64; 2],
    /// Feed-forward torques of the plan (contact-consistent inverse dynamics, nv). When given they replace the
    /// gravity compensation at the current posture.
    pub tau_ff: Option<&'a [f64]>,
}

/// Controller workspace (allocation-free per call).
#[derive(Clone, Debug)]
pub struct Controller {
    /// Joint PD gains per dof.
    pub gains: JointGains,
    /// Visual-lifting gain K_p = diag[k_x, k_y, k_z], N/m.
    pub kp_head: [f64; 3],
    /// Compute gravity compensation when no feed-forward is given (`feedforward = gravity`).
    pub gravity_compensation: bool,
    /// Clamp every actuated torque to the model's `effort`.
    pub torque_limits: bool,
    /// Gravity compensation and visual-lifting torques of the last call (nv, 0 on base joints).
    pub tau_g: Vec<f64>,
    /// Visual-lifting torque τ_h = J_hᵀ K_p δψ of the last call (Eq. 27; nv, 0 on base joints), N·m.
    pub tau_h: Vec<f64>,
    /// Head error δψ of the last call (x, z).
    pub head_error: [f64; 2],
    /// Base rows of g(q) − Σ J_sᵀ F_s of the last call (zero up to round-off: static consistency).
    pub base_residual: f64,
    /// `visual_lifting`: each loaded leg soft along its squat direction, the feed-forward's component along it
    /// removed, the swing leg squatted with the robot, see [`super::squat`].
    pub lifting_mode: bool,
    /// The squat softening of the support legs (`visual_lifting` mode).
    pub squat: super::squat::Squat,
    /// The squat softening torques of the last call (nv; 0 in tracking mode).
    pub tau_squat: Vec<f64>,
    /// The lifting design (`visual_lifting`; zero force and offset in `tracking`).
    pub design: super::lifting::LiftDesign,
    gdata: Data,
    fk: Data,
    qs: Vec<f64>,
}

impl Controller {
    /// A controller with visual-lifting gain `kp_head` (K_p diagonal, N/m) whose lifting design is made at
    /// the gain `design_kz` (k_z*, N/m, [`super::SimulationSpec::design_gain_z`]); errors name unknown joints
    /// of `control.joints` in `file`.
    pub fn new(model: &Model, spec: &ControlSpec, kp_head: [f64; 3], design_kz: f64, file: &str) -> Result<Self> {
        let gains = JointGains::new(model, spec, file)?;
        let design = super::lifting::LiftDesign::new(model, spec, design_kz);
        Ok(Controller {
            gains,
            kp_head,
            gravity_compensation: spec.feedforward == super::Feedforward::Gravity,
            torque_limits: spec.torque_limits,
            tau_g: vec![0.0; model.nv],
            tau_h: vec![0.0; model.nv],
            head_error: [0.0; 2],
            base_residual: 0.0,
            lifting_mode: spec.mode == super::ControlMode::VisualLifting,
            squat: super::squat::Squat::new(model, design.servo_stiffness),
            tau_squat: vec![0.0; model.nv],
            design,
            gdata: Data::new(model),
            fk: Data::new(model),
            qs: vec![0.0; model.nv],
        })
    }

    /// Fills `act` for the state whose kinematics are in `data` (after [`super::integrator::Plant::sense`]).
    /// `toe_support[s]`: foot s is on its toe (heel up), so its support body is the toe segment.
    pub fn compute(
        &mut self,
        model: &Model,
        q: &[f64],
        data: &Data,
        targets: &Targets,
        toe_support: [bool; 2],
        act: &mut Actuation,
    ) {
        let n = model.nv;
        act.q_ref.copy_from_slice(targets.q_ref);
        act.v_ref.copy_from_slice(targets.v_ref);
        act.kp.copy_from_slice(&self.gains.kp);
        act.kd.copy_from_slice(&self.gains.kd);
        act.limits = self.torque_limits;
        self.tau_g.fill(0.0);
        self.tau_h.fill(0.0);
        let feet = model.feet;
        if let Some(ff) = targets.tau_ff {
            self.tau_g.copy_from_slice(ff);
        } else if self.gravity_compensation && feet.is_some() {
            let gd = &mut self.gdata;
            rnea::gravity(model, gd, q);
            let mut wr = Force::ZERO;
            for i in 0..n {
                if model.parent[i] == NONE {
                    wr = wr + gd.f[i];
                }
            }
            self.base_residual =
                contact_consistent(model, data, gd.tau.as_slice(), wr, targets.weights, &mut self.tau_g);
        }
        for i in 0..n {
            if !model.actuated[i] {
                self.tau_g[i] = 0.0;
            }
        }
        self.tau_squat.fill(0.0);
        if self.lifting_mode {
            self.squat.k_pd = 0.0;
            for s in 0..2 {
                let a = super::lifting::load_share(targets.weights[s]);
                self.squat
                    .swing_references(model, &mut self.fk, &mut self.qs, s, a, q, &mut act.q_ref);
                self.squat.apply(
                    model,
                    data,
                    s,
                    a,
                    &self.gains.kp,
                    &self.gains.kd,
                    q,
                    targets.weights[s],
                    &act.q_ref,
                    targets.v_ref,
                    (&mut self.fk, &mut self.qs),
                    &mut self.tau_g,
                    &mut self.tau_squat,
                );
            }
        }
        self.lift(model, data, targets, toe_support);
        for i in 0..n {
            act.tau_ff[i] = if model.actuated[i] {
                self.tau_g[i] + self.tau_h[i] + self.tau_squat[i]
            } else {
                0.0
            };
        }
    }
}

impl Controller {
    /// Visual lifting (Eq. 27) into `tau_h`, and the design lifting force J_hᵀ (0, F*) taken out of the
    /// feed-forward `tau_g`, on the chain from the support body (the foot, or its toe segment when the foot is
    /// on its toe) to the head.
    fn lift(&mut self, model: &Model, data: &Data, targets: &Targets, toe_support: [bool; 2]) {
        let (Some((head_body, head_point)), Some(feet)) = (model.head, model.feet) else {
            return;
        };
        let ph = data.point_position(model, head_point);
        let d = [targets.head[0] - ph[0], targets.head[1] - ph[1]];
        self.head_error = d;
        let ft = feet[targets.support.index()];
        let support = if toe_support[targets.support.index()] {
            ft.toe
        } else {
            ft.foot
        };
        let f = Force::at_point(ph, [self.kp_head[0] * d[0], self.kp_head[2] * d[1]]);
        super::lifting::chain_torque(model, data, head_body, support, f, &mut self.tau_h);
        if self.design.force != 0.0 {
            let f = Force::at_point(ph, [0.0, -self.design.force]);
            super::lifting::chain_torque(model, data, head_body, support, f, &mut self.tau_g);
        }
    }
}

/// In `visual_lifting` mode, checks that the model has the two three-joint legs the squat needs
/// ([`super::squat`]); nothing in `tracking` mode.
pub fn check_lifting_legs(ctrl: &Controller, file: &str) -> Result<()> {
    if ctrl.lifting_mode && !ctrl.squat.valid {
        return Err(Error::invalid(
            file,
            "simulation.control.mode",
            "visual_lifting needs two legs of three actuated joints (hip, knee, ankle) between the base and each foot",
        ));
    }
    Ok(())
}

/// Running mean of k_PD,z over a walk's output samples (allocation-free per sample).
pub struct StiffnessMeter {
    jx: Vec<f64>,
    jz: Vec<f64>,
    sum: f64,
    n: usize,
}

impl StiffnessMeter {
    /// A meter for a model of `nv` dofs.
    pub fn new(nv: usize) -> Self {
        StiffnessMeter {
            jx: vec![0.0; nv],
            jz: vec![0.0; nv],
            sum: 0.0,
            n: 0,
        }
    }
    /// Adds k_PD,z at the kinematics in `data` with foot `side` in support: the diagonal group gains' in
    /// `tracking` mode, the squat-softened chain's (the last control step's) in `visual_lifting`.
    pub fn sample(&mut self, model: &Model, data: &Data, side: Side, ctrl: &Controller) {
        let k = if ctrl.lifting_mode {
            ctrl.squat.k_pd
        } else {
            super::lifting::head_vertical_stiffness(model, data, side, &ctrl.gains.kp, &mut self.jx, &mut self.jz)
        };
        if k.is_finite() {
            self.sum += k;
            self.n += 1;
        }
    }
    /// Mean, N/m (NaN before any sample).
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            self.sum / self.n as f64
        }
    }
}
