//! The walk's controller as one reusable object: the gait plan it follows, the joint PD on the plan's references,
//! the plan's feed-forward and visual lifting (Eq. 27), behind `torques(t, q, v) -> τ`.
//!
//! [`WalkController::actuate`] is exactly what our own walks run each integration step (the walk loop calls it
//! with the plant's sensed kinematics and contacts), so a walk through this object is bit-identical to the
//! walks before it existed. [`WalkController::torques`] is the same controller for any simulator: it computes
//! the kinematics of (q, v) itself, takes the contact state from the caller or estimates it from the state
//! (a foot point within [`CONTACT_ESTIMATE_TOLERANCE`] of the terrain counts as touching), and returns the
//! applied torque `τ = τ_ff + kp (q_ref − q) + kd (q̇_ref − q̇)`, clamped to the model's `effort` when the
//! problem asks for torque limits. (Our plant takes the PD part implicitly at the end of its step, see
//! [`super::integrator`]; an external simulator receives it explicitly, or as an actuator's position and
//! velocity gains from [`WalkController::actuation`].)

use super::controller::{Controller, Targets};
use super::integrator::Actuation;
use super::WalkInputs;
use crate::dynamics::contact::Side;
use crate::dynamics::{kinematics, Data};
use crate::error::{Error, Result};
use crate::gait::plan::GaitPlan;
use crate::model::Model;
use crate::terrain::TerrainGeometry;

/// A foot point this close to the terrain (or inside it) counts as touching in the estimated contact state, m.
pub const CONTACT_ESTIMATE_TOLERANCE: f64 = 1e-3;

/// The plan's instant the last control call followed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlStep {
    /// Index of the plan sample at or before t.
    pub sample: usize,
    /// Head-tip reference ψ_d (x, z) with the lifting setpoint offset, m.
    pub head_ref: [f64; 2],
    /// Support foot of the plan at t.
    pub support: Side,
}

/// The walk's controller: plan, PD gains, feed-forward, visual lifting, and its workspaces.
#[derive(Clone, Debug)]
pub struct WalkController<'a> {
    /// The robot.
    pub model: &'a Model,
    /// The gait plan followed.
    pub plan: &'a GaitPlan,
    /// The PD / feed-forward / visual-lifting controller (its last call's τ_h, head error, … are readable).
    pub ctrl: Controller,
    /// What the last call asked of the actuators (references, gains, feed-forward).
    pub act: Actuation,
    /// The plan's contact-consistent inverse dynamics is the feed-forward (`feedforward = inverse_dynamics`).
    pub use_ff: bool,
    qref: Vec<f64>,
    vref: Vec<f64>,
    tff: Vec<f64>,
    data: Data,
    terrain: TerrainGeometry,
}

impl<'a> WalkController<'a> {
    /// The controller of a walk of `plan` (from [`super::walk::prepare`]) with visual-lifting gain `gain`
    /// (K_p = diag[k_x, k_y, k_z], N/m). Errors: an invalid gain, unknown joints in `simulation.control`, a
    /// lifting design the servo model cannot carry.
    pub fn new(inputs: &WalkInputs<'a>, plan: &'a GaitPlan, gain: [f64; 3]) -> Result<Self> {
        let (model, sim, file) = (inputs.model, inputs.simulation, inputs.file);
        if gain.iter().any(|g| !g.is_finite() || *g < 0.0) {
            return Err(Error::invalid(
                file,
                "--gain",
                format!("must be three finite gains ≥ 0 N/m (got {gain:?})"),
            ));
        }
        let ctrl = Controller::new(model, &sim.control, gain, sim.design_gain_z(), file)?;
        super::controller::check_lifting_legs(&ctrl, file)?;
        let n = model.nv;
        Ok(WalkController {
            model,
            plan,
            ctrl,
            act: Actuation::passive(model),
            use_ff: sim.control.feedforward == super::Feedforward::InverseDynamics,
            qref: vec![0.0; n],
            vref: vec![0.0; n],
            tff: vec![0.0; n],
            data: Data::new(model),
            terrain: TerrainGeometry::new(inputs.terrain),
        })
    }

    /// The controller at time t for the state whose kinematics (with velocities) are in `data`, computed at
    /// configuration `q`; `toe_support[s]`: foot s is on its toe. Fills [`Self::act`].
    pub fn actuate(&mut self, t: f64, q: &[f64], data: &Data, toe_support: [bool; 2]) -> ControlStep {
        self.drive(t, q, Some(data), toe_support)
    }

    /// [`Self::actuate`] on `data`, or on the controller's own kinematics when `None`.
    fn drive(&mut self, t: f64, q: &[f64], data: Option<&Data>, toe_support: [bool; 2]) -> ControlStep {
        let data = data.unwrap_or(&self.data);
        let plan = self.plan;
        let sample = plan.reference(t, &mut self.qref, &mut self.vref);
        let support = plan.samples[sample].support;
        let [hx, hz] = plan.head(t);
        let head_ref = [hx, hz + self.ctrl.design.offset]; // ψ_d: the lifting setpoint
        if self.use_ff {
            plan.feedforward(t, &mut self.tff);
        }
        let targets = Targets {
            q_ref: &self.qref,
            v_ref: &self.vref,
            head: head_ref,
            support,
            weights: plan.weights(t),
            tau_ff: self.use_ff.then_some(&self.tff[..]),
        };
        self.ctrl
            .compute(self.model, q, data, &targets, toe_support, &mut self.act);
        ControlStep {
            sample,
            head_ref,
            support,
        }
    }

    /// The controller at time t for the state (q, v) (nv each, q order): the kinematics are computed here;
    /// `toe_support` is the caller's contact state (foot s on its toe) or `None` to estimate it from the state
    /// ([`Self::estimate_toe_support`]). Fills [`Self::act`] and returns the plan's instant. Errors when q or v
    /// has the wrong length or is not finite.
    pub fn actuation(&mut self, t: f64, q: &[f64], v: &[f64], toe_support: Option<[bool; 2]>) -> Result<ControlStep> {
        let n = self.model.nv;
        let finite = |x: &[f64]| x.len() == n && x.iter().all(|a| a.is_finite());
        if !t.is_finite() || !finite(q) || !finite(v) {
            return Err(Error::invalid(
                "(controller)",
                "q, v",
                format!("need {n} finite positions and {n} finite rates and a finite time"),
            ));
        }
        kinematics::forward_kinematics_vel(self.model, &mut self.data, q, v);
        let toe = toe_support.unwrap_or_else(|| self.estimate_toe_support());
        Ok(self.drive(t, q, None, toe))
    }

    /// The applied torques τ (nv, 0 on unactuated dofs) at time t for the state (q, v):
    /// `τ_ff + kp (q_ref − q) + kd (q̇_ref − q̇)` of [`Self::actuation`], clamped to `effort` when the problem
    /// asks for torque limits. Errors as [`Self::actuation`], or when `tau` has the wrong length.
    pub fn torques(
        &mut self,
        t: f64,
        q: &[f64],
        v: &[f64],
        toe_support: Option<[bool; 2]>,
        tau: &mut [f64],
    ) -> Result<ControlStep> {
        let model = self.model;
        if tau.len() != model.nv {
            return Err(Error::invalid(
                "(controller)",
                "tau",
                format!("needs {} entries", model.nv),
            ));
        }
        let step = self.actuation(t, q, v, toe_support)?;
        let a = &self.act;
        for i in 0..model.nv {
            tau[i] = if model.actuated[i] {
                let u = a.tau_ff[i] + a.kp[i] * (a.q_ref[i] - q[i]) + a.kd[i] * (a.v_ref[i] - v[i]);
                if a.limits {
                    u.clamp(-model.effort[i], model.effort[i])
                } else {
                    u
                }
            } else {
                0.0
            };
        }
        Ok(step)
    }

    /// Estimated toe support from the kinematics of the last [`Self::actuation`]: foot s is on its toe when its
    /// ball or toe tip touches the terrain (within [`CONTACT_ESTIMATE_TOLERANCE`]) and its heel does not.
    pub fn estimate_toe_support(&self) -> [bool; 2] {
        let Some(feet) = self.model.feet else {
            return [false; 2];
        };
        let touches = |p: usize| {
            let pt = &self.model.points[p];
            let w = self.data.body_point(pt.body, pt.local);
            self.terrain.penetration(w).0 > -CONTACT_ESTIMATE_TOLERANCE
        };
        feet.map(|f| !touches(f.heel) && (touches(f.ball) || touches(f.toe_tip)))
    }
}
