//! What every solver shares: its settings, the outcome of a solve (a status, not an error) and the convergence
//! history. The solvers ([`super::sqp`], [`super::nelder_mead`]) build on these; [`super::solver`] puts them behind
//! one trait.

use super::spec;
use serde::ser::SerializeMap;
use serde::Serialize;

/// Nelder–Mead restarts from the best point, the simplex size halving each time (see [`super::nelder_mead`]).
pub const NM_RESTARTS: usize = 8;

/// Outcome of a solve (not an error). Serialised as an object tagged by `status` (its [`SolverStatus::name`]):
/// `{"status": "infeasible", "constraint": …, "violation": …}`, `{"status": "numerical_failure", "message": …}`.
#[derive(Clone, Debug, PartialEq)]
pub enum SolverStatus {
    /// The step and first-order tests passed.
    Converged,
    /// The iteration budget ran out at a feasible point.
    MaxIterations,
    /// No point satisfies the constraints: the one violated most at the end, and by how much.
    Infeasible {
        /// Name of the most violated constraint.
        constraint: String,
        /// Its violation, in the constraint's unit (m or rad).
        violation: f64,
    },
    /// The solver failed numerically (the message says how).
    NumericalFailure(String),
}

impl SolverStatus {
    /// The status as written in outputs: `converged`, `max_iterations`, `infeasible`, `numerical_failure`.
    pub fn name(&self) -> &'static str {
        match self {
            SolverStatus::Converged => "converged",
            SolverStatus::MaxIterations => "max_iterations",
            SolverStatus::Infeasible { .. } => "infeasible",
            SolverStatus::NumericalFailure(_) => "numerical_failure",
        }
    }
}

// By hand: serde's internally tagged form cannot hold the newtype `NumericalFailure(String)` (serialising it
// failed at run time, and `solve` panicked on a numerical failure).
impl Serialize for SolverStatus {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("status", self.name())?;
        match self {
            SolverStatus::Converged | SolverStatus::MaxIterations => {}
            SolverStatus::Infeasible { constraint, violation } => {
                m.serialize_entry("constraint", constraint)?;
                m.serialize_entry("violation", violation)?;
            }
            SolverStatus::NumericalFailure(message) => m.serialize_entry("message", message)?,
        }
        m.end()
    }
}

/// One row of the convergence history (objective in the solver's scaled units: −DRMSI / DRMSI_nominal).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct IterRecord {
    /// Iteration (SQP) or restart (Nelder–Mead) number, 0 for the start.
    pub iteration: usize,
    /// Scaled cost −DRMSI / DRMSI_nominal.
    pub objective: f64,
    /// Largest constraint violation, m or rad.
    pub violation: f64,
    /// ∞-norm of the step, rad or m.
    pub step: f64,
    /// Trust-region radius (SQP) or simplex size (Nelder–Mead), rad or m.
    pub trust: f64,
}

/// Solver settings (from the file's `optimize.solver`).
#[derive(Clone, Debug)]
pub struct SolverSettings {
    /// SQP iterations; Nelder–Mead runs max(5 × this, 60 × free variables) iterations per restart.
    pub max_iterations: usize,
    /// Stop when the step's ∞-norm is below this, rad or m.
    pub step_tolerance: f64,
    /// Constraint violation accepted as feasible, m or rad.
    pub feasibility_tolerance: f64,
    /// Initial trust-region radius (∞-norm), rad or m.
    pub trust_radius: f64,
    /// Nelder–Mead restarts (simplex size halves each time); [`NM_RESTARTS`] from a file.
    pub nm_restarts: usize,
    /// SQP: finite-difference Lagrangian Hessian (true) or damped BFGS (false).
    pub exact_hessian: bool,
}

impl From<&spec::SolverSpec> for SolverSettings {
    fn from(s: &spec::SolverSpec) -> Self {
        SolverSettings {
            max_iterations: s.max_iterations,
            step_tolerance: s.step_tolerance,
            feasibility_tolerance: s.feasibility_tolerance,
            trust_radius: s.trust_radius,
            nm_restarts: NM_RESTARTS,
            exact_hessian: s.hessian == spec::HessianKind::FiniteDifference,
        }
    }
}

/// What a solver returns.
#[derive(Clone, Debug)]
pub struct SolverReport {
    /// The final decision vector.
    pub x: Vec<f64>,
    /// How the solve ended.
    pub status: SolverStatus,
    /// Iterations run (Nelder–Mead: over all restarts).
    pub iterations: usize,
    /// Convergence history.
    pub history: Vec<IterRecord>,
    /// ∞-norm of the Lagrangian gradient at the end (scaled objective units); NaN when the solver has no
    /// multipliers (Nelder–Mead).
    pub kkt_residual: f64,
    /// `sqp` or `nelder_mead`.
    pub solver: &'static str,
}

impl SolverReport {
    pub(super) fn infeasible(x: Vec<f64>, constraint: String, violation: f64, solver: &'static str) -> Self {
        SolverReport {
            x,
            status: SolverStatus::Infeasible { constraint, violation },
            iterations: 0,
            history: Vec::new(),
            kkt_residual: f64::NAN,
            solver,
        }
    }
    pub(super) fn with_history(mut self, h: Vec<IterRecord>, iterations: usize) -> Self {
        self.history = h;
        self.iterations = iterations;
        self
    }
}
