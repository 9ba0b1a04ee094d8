//! Walking simulation: compliant ground contact with friction, joint PD + gravity compensation + visual lifting
//! (τ_h = J_hᵀ K_p δψ, Eq. 27), fixed-step integration of the floating-base model, events.

use serde::{Deserialize, Serialize};

/// The `simulation` section (filled in by the walking simulator's issue).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulationSpec {}
