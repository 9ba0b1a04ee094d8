//! The MuJoCo engine (cargo feature `mujoco`): the same walk (plan, controller, records, events, summary) with
//! MuJoCo 3.17 stepping the exported robot instead of our plant, a second opinion on every walk
//! (`posture-opt simulate … --engine mujoco`).
//!
//! The robot is [`crate::model::mjcf::to_mjcf_with`] of the walk's model: qpos = qvel = our q, q̇; the
//! problem's `simulation.dt` as the time step (`implicitfast`); the joints unlimited (as in our simulator) with
//! the model's viscous damping and no armature (the model has none); contact spheres at the foot points with
//! `solref` matched to `simulation.contact` (k, c per point carrying `simulation.contact.mujoco_mass`, default half
//! the robot, [`crate::model::mjcf::solref`]),
//! μ = `simulation.contact.friction` on an elliptic cone; the terrain's raised treads as boxes; one `<general>`
//! servo per actuated joint with the controller's PD gains (ctrl = τ_ff + kp q_ref + kd q̇_ref, the kd part
//! implicit as in our plant, forcerange = ± effort when the problem limits torques).
//!
//! Per integration step: `mj_step1` at the state (kinematics, collisions) → our kinematics of MuJoCo's (q, q̇)
//! and the foot points' contact flags from MuJoCo's contacts (a point touches when its sphere has a contact) →
//! the controller ([`super::walk_controller::WalkController::actuate`], the contact state for the DRMSI and the
//! toe support estimated from those contacts) → `mj_step2` (forces, constraint solve, integration) → the
//! contact forces (`mj_contactForce`), accelerations and actuator forces into the record.

mod physics;

pub use physics::MujocoPhysics;

use super::walk::{self, WalkResult};
use super::WalkInputs;
use crate::error::Result;
use crate::gait::plan::GaitPlan;
use crate::model::mjcf::{self, ContactLaw, MjcfOptions};
use crate::terrain::TerrainSpec;

/// Environment variable naming a file the walk's MJCF is written to (for inspection in MuJoCo's own tools).
pub const DUMP_VAR: &str = "POSTURE_OPT_MUJOCO_MJCF";

/// The walk's MJCF (the model with the problem's time step, contact law, servo gains and terrain) and its servo
/// gains `[kp, kd]` per dof.
pub fn walk_mjcf(inputs: &WalkInputs, stand: &[f64]) -> Result<(String, [Vec<f64>; 2])> {
    let (model, sim) = (inputs.model, inputs.simulation);
    let gains = super::controller::JointGains::new(model, &sim.control, inputs.file)?;
    let servo = [gains.kp.clone(), gains.kd.clone()];
    let (floor, terrain) = terrain_boxes(inputs.terrain);
    let contact_mass = sim.contact.mujoco_mass.unwrap_or_else(|| mjcf::contact_mass(model));
    let opts = MjcfOptions {
        contact_mass: Some(contact_mass),
        timestep: sim.dt,
        armature: 0.0,
        contact: ContactLaw {
            stiffness: sim.contact.stiffness,
            damping: sim.contact.damping,
            friction: sim.contact.friction,
        },
        servos: Some((gains.kp, gains.kd)),
        joint_limits: false,
        torque_limits: sim.control.torque_limits,
        terrain,
        floor,
    };
    Ok((mjcf::to_mjcf_with(model, stand, &opts), servo))
}

/// The terrain as MuJoCo geometry: the floor height (the lowest tread) and one box per higher tread
/// `[x0, x1, top]` between consecutive risers (the outer treads reach ±20 m).
pub fn terrain_boxes(terrain: &TerrainSpec) -> (f64, Vec<[f64; 3]>) {
    let mut xs = vec![-20.0];
    xs.extend(terrain.edges().into_iter().filter(|x| x.is_finite() && x.abs() < 20.0));
    xs.push(20.0);
    let segments: Vec<[f64; 3]> = xs
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| [w[0], w[1], terrain.height(0.5 * (w[0] + w[1]))])
        .collect();
    let floor = segments.iter().map(|s| s[2]).fold(f64::INFINITY, f64::min);
    let floor = if floor.is_finite() { floor } else { 0.0 };
    let boxes = segments.into_iter().filter(|s| s[2] > floor + 1e-12).collect();
    (floor, boxes)
}

/// One walk of `plan` with visual-lifting gain `gain` on MuJoCo (the same record, events and summary as
/// [`walk::run`]). Errors: the MJCF does not load (MuJoCo's message), the walk's errors, a numerical failure
/// (MuJoCo's state not finite or blown up).
pub fn run(
    inputs: &WalkInputs,
    plan: &GaitPlan,
    gain: [f64; 3],
    progress: &mut dyn FnMut(f64, f64),
) -> Result<WalkResult> {
    let q0 = &plan.samples[0].q;
    let (xml, servo) = walk_mjcf(inputs, q0)?;
    if let Ok(path) = std::env::var(DUMP_VAR) {
        std::fs::write(&path, &xml).map_err(|err| crate::error::Error::Io {
            file: path.clone(),
            err,
        })?;
    }
    let physics = MujocoPhysics::new(inputs, &xml, q0, servo)?;
    walk::run_with(inputs, plan, gain, Box::new(physics), progress)
}
