//! The solvers behind one interface: the [`Solver`] trait over any [`ConstrainedProblem`] and the method → solver
//! choice. Their settings and outcome are in [`super::status`].

use super::problem::ConstrainedProblem;
use super::spec::Method;
use super::status::{SolverReport, SolverSettings};
use super::{nelder_mead, sqp};

/// The solvers behind one interface.
pub trait Solver {
    /// `sqp` or `nelder_mead`.
    fn name(&self) -> &'static str;
    /// Minimises `p` from `x0`.
    fn solve(&self, p: &dyn ConstrainedProblem, x0: &[f64]) -> SolverReport;
}

/// Sequential quadratic programming ([`super::sqp`]).
pub struct Sqp(pub SolverSettings);
/// Nelder–Mead on the constraint manifold with an ℓ1 penalty ([`super::nelder_mead`]).
pub struct NelderMeadSolver(pub SolverSettings);

impl Solver for Sqp {
    fn name(&self) -> &'static str {
        "sqp"
    }
    fn solve(&self, p: &dyn ConstrainedProblem, x0: &[f64]) -> SolverReport {
        sqp::solve(p, x0, &self.0)
    }
}

impl Solver for NelderMeadSolver {
    fn name(&self) -> &'static str {
        "nelder_mead"
    }
    fn solve(&self, p: &dyn ConstrainedProblem, x0: &[f64]) -> SolverReport {
        nelder_mead::solve(p, x0, &self.0)
    }
}

/// The solver named by a method.
pub fn solver_for(method: Method, settings: SolverSettings) -> Box<dyn Solver> {
    match method {
        Method::Sqp => Box::new(Sqp(settings)),
        Method::NelderMead => Box::new(NelderMeadSolver(settings)),
    }
}
