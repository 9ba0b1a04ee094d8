//! Posture optimisation: maximise DRMSI over waist height and joint configuration subject to the head task, the
//! ZMP in the support polygon, foot placement on the terrain and joint limits.

pub mod spec;

pub use spec::OptimizeSpec;

use crate::error::{Error, Result};
use crate::problem::{PostureSpec, Problem};

/// The optimal posture of a problem (runs the optimiser configured in its `optimize` section).
pub fn optimal_posture(problem: &Problem) -> Result<PostureSpec> {
    let _ = problem;
    Err(Error::Numerical("the posture optimiser is not implemented yet".into()))
}
