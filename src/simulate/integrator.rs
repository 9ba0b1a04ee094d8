//! The plant: the floating-base model under contact forces and joint torques, integrated with a fixed step.
//!
//! Scheme: the symplectic drift–kick–drift leapfrog (Störmer–Verlet, position form), one dynamics evaluation
//! per step:
//!
//! ```text
//! q_h = q + (dt/2) v               drift to the half step
//! q̈   = ABA(q_h, v; τ, contact forces at (q_h, v))
//! v⁺  = v + dt q̈                   kick
//! q⁺  = q_h + (dt/2) v⁺            drift
//! ```
//!
//! It is second order and exact for constant forces (symplectic Euler, `q⁺ = q + dt v⁺`, lags a falling body
//! by g·dt·t/2 and drifts the energy at O(dt)); its stability limit for a spring is ω·dt < 2, as for
//! symplectic Euler. The contact forces are explicit (at the half-step configuration, with the start-of-step
//! velocity). The joint-space linear terms — the joint PD `kp (q_ref − q) + kd (q̇_ref − q̇)` and the model's
//! viscous friction `−D q̇` — are taken implicitly at the end of the step (linearly implicit): with
//! `q⁺ = q + dt v + (dt²/2) q̈` and `v⁺ = v + dt q̈`,
//!
//! ```text
//! (M + A) q̈ = τ_ff + kp (q_ref − q − dt v) + kd (q̇_ref − v) − D v − h(q_h, v) + Σ J_kᵀ F_k,
//! A = diag(dt (kd + D) + (dt²/2) kp)
//! ```
//!
//! A diagonal addition to M is exactly an "armature" term of ABA (added to each joint's D_i = SᵀU), so the
//! solve stays O(n) ([`aba_armature`]). Why implicit: the model's toe joints have viscous friction 10 N·m·s/rad
//! on a 1.7e-4 kg·m² toe, a time constant of 17 µs that explicit integration could only follow with dt < 33 µs.
//! The applied actuator torque is the implicit value `τ_ff + kp (q_ref − q⁺) + kd (q̇_ref − v⁺)`; when it would
//! exceed the torque limit the joint is clamped at the limit and solved again with the torque fixed, so the
//! equation of motion holds exactly with the reported torque.
//!
//! Default step 1e-4 s: the explicit contact spring k = 1e6 N/m on the lightest contact (the toe tip, ≈ 0.3 kg
//! effective mass once the toe's implicit terms are in) has ω·dt ≈ 0.2, and the damper c = 2000 N·s/m has
//! c·dt/m ≈ 0.7, inside the stability region; the walking results are converged there (see
//! [`super::SimulationSpec::dt`] for the measured step study).

use super::contact::ContactModel;
use crate::dynamics::{kinematics, Data, Force};
use crate::error::{Error, Result};
use crate::model::Model;

/// ABA with a diagonal armature: `q̈ = (M + diag(armature))⁻¹ (τ − h − g + Σ J_kᵀ F_k)` into `data.qdd` (and
/// `data.a`, with gravity). Needs forward kinematics in `data`. `armature = 0` gives
/// [`crate::dynamics::aba::aba_from_kinematics`] exactly.
pub fn aba_armature(model: &Model, data: &mut Data, qd: &[f64], tau: &[f64], fext: &[Force], armature: &[f64]) {
    crate::dynamics::aba::aba_with_armature(model, data, qd, tau, fext, armature);
}

/// What the controller asks of the actuators for one step (all vectors of length nv, q order; entries of the
/// unactuated base joints are ignored). Torque `τ = τ_ff + kp (q_ref − q) + kd (q̇_ref − q̇)`, the PD part
/// implicit.
#[derive(Clone, Debug)]
pub struct Actuation {
    /// Joint position references (nv), m or rad.
    pub q_ref: Vec<f64>,
    /// Joint rate references (nv), m/s or rad/s.
    pub v_ref: Vec<f64>,
    /// Proportional gains (nv), N·m/rad.
    pub kp: Vec<f64>,
    /// Derivative gains (nv), N·m·s/rad.
    pub kd: Vec<f64>,
    /// Feed-forward torques (nv), N·m.
    pub tau_ff: Vec<f64>,
    /// Clamp to the model's `effort`.
    pub limits: bool,
}

impl Actuation {
    /// No torque at all (passive joints).
    pub fn passive(model: &Model) -> Self {
        let n = model.nv;
        Actuation {
            q_ref: vec![0.0; n],
            v_ref: vec![0.0; n],
            kp: vec![0.0; n],
            kd: vec![0.0; n],
            tau_ff: vec![0.0; n],
            limits: false,
        }
    }
}

/// A state component beyond this (m, rad, m/s or rad/s) is a numerical blow-up: the step errors.
const BLOW_UP: f64 = 1e3;

/// The simulated robot: state, contact and the per-step workspaces.
#[derive(Clone, Debug)]
pub struct Plant {
    /// Time of the state (q, v), s.
    pub t: f64,
    /// Integration step, s.
    pub dt: f64,
    /// Joint positions (nv), m or rad.
    pub q: Vec<f64>,
    /// Joint velocities (nv), m/s or rad/s.
    pub v: Vec<f64>,
    /// Half-step configuration `q + (dt/2) v` at which the last [`Plant::sense`] evaluated kinematics, contact
    /// forces and (then) the dynamics; `data` holds its kinematics with the velocities `v`.
    pub qh: Vec<f64>,
    /// Accelerations of the last [`Plant::evaluate`] (at the state before [`Plant::advance`]).
    pub a: Vec<f64>,
    /// Applied actuator torques of the last evaluation (0 on base joints), N·m; friction not included.
    pub tau: Vec<f64>,
    /// Joints clamped at their torque limit in the last evaluation.
    pub saturated: Vec<bool>,
    /// The foot contacts against the terrain.
    pub contact: ContactModel,
    /// Kinematics, velocities and ABA results at the state of the last evaluation.
    pub data: Data,
    /// External (contact) forces per body of the last evaluation, world frame.
    pub fext: Vec<Force>,
    armature: Vec<f64>,
    rhs: Vec<f64>,
    explicit: Vec<f64>,
    pd_armature: Vec<f64>,
}

impl Plant {
    /// A plant at state (q, v) at t = 0 with integration step `dt` s.
    pub fn new(model: &Model, contact: ContactModel, dt: f64, q: &[f64], v: &[f64]) -> Self {
        let n = model.nv;
        Plant {
            t: 0.0,
            dt,
            q: q.to_vec(),
            v: v.to_vec(),
            qh: q.to_vec(),
            a: vec![0.0; n],
            tau: vec![0.0; n],
            saturated: vec![false; n],
            contact,
            data: Data::new(model),
            fext: vec![Force::ZERO; n],
            armature: vec![0.0; n],
            rhs: vec![0.0; n],
            explicit: vec![0.0; n],
            pd_armature: vec![0.0; n],
        }
    }

    /// Drift to the half step, kinematics and velocities there, then the contact forces (updating stick/slip
    /// anchors). The controller may read `qh`, `data` and `contact` after it.
    pub fn sense(&mut self, model: &Model) {
        let h = 0.5 * self.dt;
        for i in 0..model.nv {
            self.qh[i] = self.q[i] + h * self.v[i];
        }
        kinematics::forward_kinematics_vel(model, &mut self.data, &self.qh, &self.v);
        self.contact.compute(&self.data, &mut self.fext);
    }

    /// Accelerations and applied torques at the current state for `act` (after [`Plant::sense`]).
    pub fn evaluate(&mut self, model: &Model, act: &Actuation) {
        let (dt, n) = (self.dt, model.nv);
        for i in 0..n {
            self.saturated[i] = false;
            if model.actuated[i] {
                let e = act.tau_ff[i]
                    + act.kp[i] * (act.q_ref[i] - self.q[i] - dt * self.v[i])
                    + act.kd[i] * (act.v_ref[i] - self.v[i]);
                self.explicit[i] = e;
                self.pd_armature[i] = dt * act.kd[i] + 0.5 * dt * dt * act.kp[i];
                self.rhs[i] = e - model.damping[i] * self.v[i];
                self.armature[i] = self.pd_armature[i] + dt * model.damping[i];
            } else {
                self.explicit[i] = 0.0;
                self.pd_armature[i] = 0.0;
                self.rhs[i] = -model.damping[i] * self.v[i];
                self.armature[i] = dt * model.damping[i];
            }
        }
        // Active set on the torque limits: at most one pass per joint, usually none.
        for _ in 0..=n {
            aba_armature(model, &mut self.data, &self.v, &self.rhs, &self.fext, &self.armature);
            let mut changed = false;
            for i in 0..n {
                if !model.actuated[i] {
                    self.tau[i] = 0.0;
                    continue;
                }
                if self.saturated[i] {
                    continue;
                }
                let t = self.explicit[i] - self.pd_armature[i] * self.data.qdd[i];
                self.tau[i] = t;
                if act.limits && t.abs() > model.effort[i] {
                    self.saturated[i] = true;
                    let tc = model.effort[i].copysign(t);
                    self.tau[i] = tc;
                    self.rhs[i] = tc - model.damping[i] * self.v[i];
                    self.armature[i] = dt * model.damping[i];
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        self.a.copy_from_slice(self.data.qdd.as_slice());
    }

    /// Kick and second drift with the accelerations of the last evaluation. Errors (numerical failure) if the
    /// state stops being finite or blows up (|q| or |q̇| beyond 1e3), naming the time and the state.
    pub fn advance(&mut self, model: &Model) -> Result<()> {
        let dt = self.dt;
        for i in 0..model.nv {
            self.v[i] += dt * self.a[i];
            self.q[i] = self.qh[i] + 0.5 * dt * self.v[i];
        }
        self.t += dt;
        let bad = self
            .q
            .iter()
            .chain(&self.v)
            .any(|x| !x.is_finite() || x.abs() > BLOW_UP);
        if bad {
            let worst = (0..model.nv)
                .max_by(|&i, &j| {
                    let (a, b) = (self.v[i].abs(), self.v[j].abs());
                    a.partial_cmp(&b).unwrap_or(std::cmp::Ordering::Greater)
                })
                .unwrap_or(0);
            return Err(Error::Numerical(format!(
                "simulation blew up at t = {:.5} s (dt = {} s): joint {} has q = {:.4e}, q̇ = {:.4e}; base [x, z, pitch] \
                 = [{:.4e}, {:.4e}, {:.4e}]; max penetration {:.4e} m. Reduce simulation.dt, the contact stiffness or the contact damping.",
                self.t,
                dt,
                model.joint_name[worst],
                self.q[worst],
                self.v[worst],
                self.q[0],
                self.q.get(1).copied().unwrap_or(0.0),
                self.q.get(2).copied().unwrap_or(0.0),
                self.contact.max_penetration(),
            )));
        }
        Ok(())
    }

    /// One full step: sense, evaluate, advance.
    pub fn step(&mut self, model: &Model, act: &Actuation) -> Result<()> {
        self.sense(model);
        self.evaluate(model, act);
        self.advance(model)
    }

    /// Mechanical energy: kinetic ½ q̇ᵀ M q̇ plus gravitational Σ m g z_c (ground z = 0 as datum), J. Uses the
    /// plant's workspace (call between steps).
    pub fn energy(&mut self, model: &Model) -> (f64, f64) {
        kinematics::forward_kinematics_vel(model, &mut self.data, &self.q, &self.v);
        let mut kin = 0.0;
        let mut pot = 0.0;
        for i in 0..model.nv {
            let ine = self.data.inertia[i];
            kin += ine.kinetic_energy(self.data.v[i]);
            pot += model.gravity * ine.hz;
        }
        (kin, pot)
    }
}
