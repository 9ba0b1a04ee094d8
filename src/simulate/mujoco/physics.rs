//! [`MujocoPhysics`]: MuJoCo's step split around our controller (`mj_step1`, the controller, `mj_step2`), its
//! state, contacts and forces copied into the [`Plant`] the walk loop records.

use super::super::integrator::{Actuation, Plant};
use super::super::physics::Physics;
use super::super::WalkInputs;
use crate::dynamics::kinematics;
use crate::error::{Error, Result};
use crate::model::Model;
use mujoco_rs::prelude::*;

/// A state component beyond this (m, rad, m/s or rad/s) is a numerical blow-up, as in our plant.
const BLOW_UP: f64 = 1e3;

/// MuJoCo stepping the walk's robot.
pub struct MujocoPhysics {
    data: MjData<Box<MjModel>>,
    /// Per MuJoCo geom: the index of its foot point in the plant's contact points (None: not a foot sphere).
    geom_point: Vec<Option<usize>>,
    /// Per dof: its actuator (None on the base joints).
    actuator: Vec<Option<usize>>,
    /// The MJCF's servo gains per dof, `[kp, kd]` (its actuators' bias −kp q − kd q̇).
    servo: [Vec<f64>; 2],
    /// Slip speed of the contact section (a touching point faster than this slips), m/s.
    slip_speed: f64,
}

impl std::fmt::Debug for MujocoPhysics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MujocoPhysics")
            .field("geom_point", &self.geom_point)
            .finish()
    }
}

fn mj_error(what: &str, e: impl std::fmt::Display) -> Error {
    Error::invalid("(mujoco)", what, e)
}

impl MujocoPhysics {
    /// Loads `xml` (from [`super::walk_mjcf`]) and sets the state (q0, 0). Errors: MuJoCo rejects the model,
    /// or its dofs, actuators or foot spheres do not match the walk's model.
    pub fn new(inputs: &WalkInputs, xml: &str, q0: &[f64], servo: [Vec<f64>; 2]) -> Result<Self> {
        let model = inputs.model;
        let mj = MjModel::from_xml_string(xml).map_err(|e| mj_error("mjcf", e))?;
        let (nq, nv, nu, ngeom) = {
            let f = mj.ffi();
            (f.nq as usize, f.nv as usize, f.nu as usize, f.ngeom as usize)
        };
        let nact = model.actuated.iter().filter(|a| **a).count();
        if nq != model.nv || nv != model.nv || nu != nact {
            return Err(mj_error(
                "mjcf",
                format!(
                    "MuJoCo model has nq {nq}, nv {nv}, nu {nu}; the walk's model has nv {} and {nact} actuators",
                    model.nv
                ),
            ));
        }
        let contact = super::super::contact::ContactModel::new(model, &inputs.simulation.contact, inputs.terrain);
        let mut geom_point = vec![None; ngeom];
        for (k, cp) in contact.points.iter().enumerate() {
            let id = mj
                .name_to_id(MjtObjBase::mjOBJ_GEOM, &format!("{}_sphere", cp.name))
                .ok_or_else(|| mj_error("mjcf", format!("no contact sphere for foot point {}", cp.name)))?;
            geom_point[id] = Some(k);
        }
        let mut actuator = vec![None; model.nv];
        let mut a = 0;
        for (i, slot) in actuator.iter_mut().enumerate() {
            if model.actuated[i] {
                *slot = Some(a);
                a += 1;
            }
        }
        let mut data = MjData::new(Box::new(mj));
        data.qpos_mut().copy_from_slice(q0);
        data.qvel_mut().fill(0.0);
        Ok(MujocoPhysics {
            data,
            geom_point,
            actuator,
            servo,
            slip_speed: inputs.simulation.contact.slip_speed,
        })
    }
}

impl Physics for MujocoPhysics {
    fn name(&self) -> &'static str {
        "mujoco"
    }

    fn sense(&mut self, model: &Model, plant: &mut Plant) -> Result<()> {
        self.data.step1();
        plant.q.copy_from_slice(self.data.qpos());
        plant.v.copy_from_slice(self.data.qvel());
        plant.qh.copy_from_slice(&plant.q);
        kinematics::forward_kinematics_vel(model, &mut plant.data, &plant.qh, &plant.v);
        let cm = &mut plant.contact;
        for (cp, st) in cm.points.iter().zip(cm.state.iter_mut()) {
            st.position = plant.data.body_point(cp.body, cp.local);
            st.velocity = kinematics::point_velocity(&plant.data, cp.body, cp.local);
            let (depth, normal) = cm.terrain.penetration(st.position);
            st.depth = depth;
            st.normal = normal;
            st.in_contact = false;
            st.slipping = false;
            st.saturated = false;
            st.force = [0.0; 2];
            st.normal_force = 0.0;
            st.tangential_force = 0.0;
        }
        for c in self.data.contact() {
            let k = [c.geom1, c.geom2]
                .iter()
                .find_map(|&g| self.geom_point.get(g as usize).copied().flatten());
            if let (Some(k), true) = (k, c.dist < 0.0) {
                let st = &mut cm.state[k];
                st.in_contact = true;
                st.depth = -c.dist;
                st.normal = [c.frame[0], c.frame[2]];
                let t = [st.normal[1], -st.normal[0]];
                st.tangential_speed = (st.velocity[0] * t[0] + st.velocity[1] * t[1]).abs();
                st.slipping = st.tangential_speed > self.slip_speed;
            }
        }
        Ok(())
    }

    fn evaluate(&mut self, model: &Model, plant: &mut Plant, act: &Actuation) -> Result<()> {
        {
            let ctrl = self.data.ctrl_mut();
            for (i, a) in self.actuator.iter().enumerate() {
                if let Some(a) = *a {
                    // τ = ctrl − kp_mj q − kd_mj q̇ (the MJCF's servo bias) is the controller's
                    // τ_ff + kp (q_ref − q) + kd (q̇_ref − q̇) whatever gains it uses now.
                    let (q, v) = (plant.q[i], plant.v[i]);
                    ctrl[a] = act.tau_ff[i]
                        + act.kp[i] * (act.q_ref[i] - q)
                        + act.kd[i] * (act.v_ref[i] - v)
                        + self.servo[0][i] * q
                        + self.servo[1][i] * v;
                }
            }
        }
        self.data.step2();
        plant.a.copy_from_slice(self.data.qacc());
        let force = self.data.actuator_force();
        for (i, a) in self.actuator.iter().enumerate() {
            plant.tau[i] = a.map_or(0.0, |a| force[a]);
            plant.saturated[i] = act.limits && a.is_some() && plant.tau[i].abs() >= model.effort[i] * (1.0 - 1e-12);
        }
        let ncon = self.data.contact().len();
        for ci in 0..ncon {
            let c = &self.data.contact()[ci];
            let (g1, g2, frame) = (c.geom1, c.geom2, c.frame);
            let (k, sign) = match (self.point_of(g1), self.point_of(g2)) {
                (_, Some(k)) => (k, 1.0),
                (Some(k), None) => (k, -1.0),
                _ => continue,
            };
            let f = self.data.try_contact_force(ci).map_err(|e| mj_error("contact", e))?;
            // Contact frame rows: normal (geom1 → geom2), then two tangents; the force acts on geom2.
            let w = |r: usize| sign * (f[0] * frame[r] + f[1] * frame[3 + r] + f[2] * frame[6 + r]);
            let st = &mut plant.contact.state[k];
            st.force = [st.force[0] + w(0), st.force[1] + w(2)];
            let n = st.normal;
            st.normal_force = st.force[0] * n[0] + st.force[1] * n[1];
            st.tangential_force = st.force[0] * n[1] - st.force[1] * n[0];
        }
        Ok(())
    }

    fn advance(&mut self, model: &Model, plant: &mut Plant) -> Result<()> {
        plant.t += plant.dt;
        let (q, v) = (self.data.qpos(), self.data.qvel());
        let time = self.data.ffi().time;
        let bad = q.iter().chain(v).any(|x| !x.is_finite() || x.abs() > BLOW_UP);
        if bad || (time - plant.t).abs() > 0.5 * plant.dt {
            return Err(Error::Numerical(format!(
                "MuJoCo blew up (or reset its state) at t = {:.5} s (dt = {} s): base [x, z, pitch] = [{:.4e}, {:.4e}, {:.4e}] \
                 of {} dofs",
                plant.t, plant.dt, q[0], q.get(1).copied().unwrap_or(0.0), q.get(2).copied().unwrap_or(0.0), model.nv
            )));
        }
        Ok(())
    }
}

impl MujocoPhysics {
    fn point_of(&self, geom: i32) -> Option<usize> {
        usize::try_from(geom)
            .ok()
            .and_then(|g| self.geom_point.get(g).copied().flatten())
    }
}
