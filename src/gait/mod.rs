//! Gait generation: footsteps over the terrain, ZMP reference, CoM by preview control of the linear inverted
//! pendulum (Kajita et al. 2003), swing-foot trajectories, whole-body IK with the head task.

use serde::{Deserialize, Serialize};

/// The `gait` section (filled in by the walking simulator's issue).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaitSpec {}
