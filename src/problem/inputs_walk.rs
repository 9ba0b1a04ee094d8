//! The walk layer's inputs borrowed from a loaded problem (`walk::prepare(&pb.walk_inputs(), &posture)`).

use super::Problem;
use crate::simulate::output::SummaryInputs;
use crate::simulate::WalkInputs;

impl Problem {
    /// The model, terrain, index settings, gait and simulation sections the walk needs (validated at load).
    pub fn walk_inputs(&self) -> WalkInputs<'_> {
        WalkInputs {
            model: &self.model,
            terrain: &self.spec.terrain,
            index: &self.spec.index,
            gait: &self.spec.gait,
            simulation: &self.spec.simulation,
            file: &self.file,
            drm: None,
        }
    }

    /// What `summary.json` echoes of the problem besides the walk inputs: its name, overrides and derived defaults.
    pub fn summary_inputs(&self) -> SummaryInputs<'_> {
        SummaryInputs {
            walk: self.walk_inputs(),
            problem: &self.spec.name,
            overrides: &self.overrides,
            derived: &self.derived,
        }
    }
}
