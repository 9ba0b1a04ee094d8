//! Constrained problems as a trait (argmin style): cost, gradient, equality and inequality constraints with
//! their Jacobians, bounds. The solvers ([`super::sqp`], [`super::nelder_mead`]) and the projection work on any
//! implementor, so they can be tested on problems with known optima.
//!
//! Form: minimise f(x) s.t. c(x) = 0, g(x) ≤ 0, lower ≤ x ≤ upper.

use nalgebra::DMatrix;

/// A constrained minimisation problem: minimise f(x) s.t. c(x) = 0, g(x) ≤ 0, lower ≤ x ≤ upper.
pub trait ConstrainedProblem {
    /// Number of decision variables.
    fn dim(&self) -> usize;
    /// Lower bounds of x.
    fn lower(&self) -> &[f64];
    /// Upper bounds of x.
    fn upper(&self) -> &[f64];
    /// f(x).
    fn cost(&self, x: &[f64]) -> f64;
    /// ∇f(x) into `g`. The default is central differences with step `h·max(1, |x_i|)`.
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        central_difference(self, x, g, self.fd_step());
    }
    /// Step of the default finite-difference gradient.
    fn fd_step(&self) -> f64 {
        1e-6
    }
    /// Number of equality constraints.
    fn n_eq(&self) -> usize;
    /// c(x) into `c` (length [`ConstrainedProblem::n_eq`]).
    fn eq(&self, x: &[f64], c: &mut [f64]);
    /// ∂c/∂x, n_eq × dim.
    fn eq_jacobian(&self, x: &[f64], j: &mut DMatrix<f64>);
    /// Number of inequality constraints.
    fn n_ineq(&self) -> usize;
    /// g(x) into `g` (length [`ConstrainedProblem::n_ineq`]); feasible where ≤ 0.
    fn ineq(&self, x: &[f64], g: &mut [f64]);
    /// ∂g/∂x, n_ineq × dim.
    fn ineq_jacobian(&self, x: &[f64], j: &mut DMatrix<f64>);
    /// Human-readable names, for reports ("head height", "zmp (front edge)", …).
    fn eq_name(&self, i: usize) -> String {
        format!("equality {i}")
    }
    /// Human-readable name of inequality `i`.
    fn ineq_name(&self, i: usize) -> String {
        format!("inequality {i}")
    }
}

/// Central-difference gradient of `p.cost`.
pub fn central_difference<P: ConstrainedProblem + ?Sized>(p: &P, x: &[f64], g: &mut [f64], h: f64) {
    let mut xp = x.to_vec();
    for i in 0..x.len() {
        let hi = h * x[i].abs().max(1.0);
        xp[i] = x[i] + hi;
        let fp = p.cost(&xp);
        xp[i] = x[i] - hi;
        let fm = p.cost(&xp);
        xp[i] = x[i];
        g[i] = (fp - fm) / (2.0 * hi);
    }
}

/// Largest constraint violation max(|c|, max(g, 0), bound excess) and the name of the constraint responsible.
pub fn violation<P: ConstrainedProblem + ?Sized>(p: &P, x: &[f64]) -> (f64, String) {
    let mut worst = (0.0, String::from("none"));
    let mut c = vec![0.0; p.n_eq()];
    p.eq(x, &mut c);
    for (i, v) in c.iter().enumerate() {
        if v.abs() > worst.0 {
            worst = (v.abs(), p.eq_name(i));
        }
    }
    let mut g = vec![0.0; p.n_ineq()];
    p.ineq(x, &mut g);
    for (i, v) in g.iter().enumerate() {
        if *v > worst.0 {
            worst = (*v, p.ineq_name(i));
        }
    }
    for i in 0..p.dim() {
        let e = (p.lower()[i] - x[i]).max(x[i] - p.upper()[i]);
        if e > worst.0 {
            worst = (e, format!("bound of variable {i}"));
        }
    }
    worst
}
