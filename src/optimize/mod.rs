//! Posture optimisation: maximise DRMSI (Eq. 25) over waist height and joint configuration subject to the head
//! task, the ZMP in the support polygon, foot placement on the terrain and joint limits.
//!
//! Entry points ([`nominal`], [`optimize`], [`optimal_posture`], [`PostureProblem::new`]) take an
//! [`OptimizeInputs`]: the model, the index settings, the terrain, the posture and the `optimize` section, all
//! validated where the problem is loaded. Solvers share one interface ([`Solver`]) over any
//! [`problem::ConstrainedProblem`]; a solver's outcome is a [`SolverStatus`] (converged, max iterations,
//! infeasible with the constraint named, numerical failure), kept apart from errors (bad input), which are
//! [`crate::Error`]s. Imports the layers below (model, terrain, dynamics, posture, manipulability) only.

mod choose;
pub mod nelder_mead;
mod point;
pub mod posture;
pub mod problem;
pub mod project;
pub mod qp;
mod run;
pub mod solver;
pub mod spec;
pub mod sqp;
pub mod status;

use crate::manipulability::IndexSettings;
use crate::model::Model;
use crate::posture::PostureSpec;
use crate::terrain::TerrainSpec;
pub use choose::Choice;
pub use point::{evaluate_point, PointReport};
pub use posture::PostureProblem;
pub use run::{nominal, optimal_posture, optimize, Optimization};
pub use solver::{solver_for, NelderMeadSolver, Solver, Sqp};
pub use spec::{Method, OptimizeSpec};
pub use status::{IterRecord, SolverReport, SolverSettings, SolverStatus};

/// What the optimiser reads: borrowed from a loaded problem (`Problem::optimize_inputs`), every part validated
/// there ([`OptimizeSpec::validate`], [`IndexSettings::validate`], [`PostureSpec::validate`]).
#[derive(Clone, Copy, Debug)]
pub struct OptimizeInputs<'a> {
    /// The robot.
    pub model: &'a Model,
    /// DRM / DRMSI settings (the optimiser always uses the structural rank).
    pub index: &'a IndexSettings,
    /// The ground the feet stand on.
    pub terrain: &'a TerrainSpec,
    /// The nominal posture: joint angles, base pose and the contact state (support foot first).
    pub posture: &'a PostureSpec,
    /// The `optimize` section.
    pub spec: &'a OptimizeSpec,
    /// The problem file's name, for errors.
    pub file: &'a str,
}

/// The nominal configuration (q order) of the inputs: the file's posture with its support foot at
/// `optimize.stance.support_x` on the terrain ([`crate::posture::nominal_q`]).
pub fn nominal_q(inp: &OptimizeInputs) -> Vec<f64> {
    crate::posture::nominal_q(inp.model, inp.posture, inp.terrain, inp.spec.stance.support_x)
}
