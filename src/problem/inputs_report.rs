//! What the report layer reads of a problem ([`ReportProblem`]), borrowed from the loaded [`Problem`].

use super::Problem;
use crate::report::{ReportInputs, ReportProblem};

impl Problem {
    /// The report's view of this problem: its model, index settings, terrain, frozen joints and names.
    pub fn report_problem(&self) -> ReportProblem<'_> {
        ReportProblem {
            model: &self.model,
            index: &self.spec.index,
            terrain: &self.spec.terrain,
            frozen_joints: self.spec.optimize.frozen_joints(&self.model),
            name: &self.spec.name,
            description: &self.spec.description,
            file: &self.file,
            overrides: &self.overrides,
            drm: std::sync::Arc::new(std::sync::Mutex::new(crate::manipulability::DrmCache::new(
                &self.spec.index,
            ))),
        }
    }

    /// Report inputs for this problem with nothing to draw yet: [`Problem::report_problem`] and the problem JSON
    /// as run (after overrides); callers fill postures, walks, tables, … (`ReportInputs { postures,
    /// ..pb.report_inputs() }`).
    pub fn report_inputs(&self) -> ReportInputs<'_> {
        ReportInputs::new(self.report_problem(), self.json.clone())
    }
}
