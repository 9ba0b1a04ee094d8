//! The optimiser's view of a loaded problem.

use super::Problem;
use crate::optimize::OptimizeInputs;

impl Problem {
    /// The model, index settings, terrain, posture and `optimize` section of this problem, borrowed for
    /// [`crate::optimize`]'s entry points.
    pub fn optimize_inputs(&self) -> OptimizeInputs<'_> {
        OptimizeInputs {
            model: &self.model,
            index: &self.spec.index,
            terrain: &self.spec.terrain,
            posture: &self.spec.posture,
            spec: &self.spec.optimize,
            file: &self.file,
        }
    }
}
