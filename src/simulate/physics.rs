//! The physics a walk steps: our own plant ([`Native`], the default) or another engine (the MuJoCo engine of
//! `simulate::mujoco`, cargo feature `mujoco`). The walk loop reads everything it records from the [`Plant`]'s
//! fields (state, kinematics, contact points, accelerations, torques); an engine fills them.

use super::integrator::{Actuation, Plant};
use crate::error::Result;
use crate::model::Model;

/// One engine's three phases of an integration step.
pub trait Physics {
    /// The engine's name in outputs (`posture-opt`, `mujoco`).
    fn name(&self) -> &'static str;
    /// The state at `plant.t` into `plant.q`, `plant.v`, `plant.qh` (the configuration the controller sees),
    /// `plant.data` (kinematics with velocities at `qh`) and `plant.contact.state` (points, contact flags).
    fn sense(&mut self, model: &Model, plant: &mut Plant) -> Result<()>;
    /// Accelerations, applied torques, saturation and contact forces for `act` at the sensed state.
    fn evaluate(&mut self, model: &Model, plant: &mut Plant, act: &Actuation) -> Result<()>;
    /// The state at `plant.t + dt`; errors on a numerical blow-up.
    fn advance(&mut self, model: &Model, plant: &mut Plant) -> Result<()>;
}

/// Our simulator: the plant's own leapfrog with penalty contact ([`super::integrator`], [`super::contact`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Native;

impl Physics for Native {
    fn name(&self) -> &'static str {
        "posture-opt"
    }

    fn sense(&mut self, model: &Model, plant: &mut Plant) -> Result<()> {
        plant.sense(model);
        Ok(())
    }

    fn evaluate(&mut self, model: &Model, plant: &mut Plant, act: &Actuation) -> Result<()> {
        plant.evaluate(model, act);
        Ok(())
    }

    fn advance(&mut self, model: &Model, plant: &mut Plant) -> Result<()> {
        plant.advance(model)
    }
}
