//! The optimiser's view of a loaded problem.

use super::Problem;
use crate::error::Result;
use crate::optimize::{Choice, Method, Optimization, OptimizeInputs};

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

impl Problem {
    /// The optimisation whose optimum the gait can walk: [`crate::optimize::optimize`] (method from the file
    /// unless `method`), then [`Optimization::choose`] with the gait planner as the test, so that the optimum is
    /// the feasible start of highest DRMSI the planner accepts (for a model that walks: floating base, feet and
    /// a head; otherwise the optimiser's own optimum). The [`Choice`] lists the better starts it refused.
    pub fn optimize_walkable(&self, method: Option<Method>) -> Result<(Optimization, Choice)> {
        let mut o = crate::optimize::optimize(&self.optimize_inputs(), method, None)?;
        let m = &self.model;
        if !m.floating_base || m.feet.is_none() || m.head.is_none() {
            return Ok((o, Choice::default()));
        }
        let inputs = self.walk_inputs();
        let contacts = &self.spec.posture.contacts;
        let choice = o.choose(&mut |q| crate::simulate::walk::plannable(&inputs, q, contacts));
        Ok((o, choice))
    }
}
