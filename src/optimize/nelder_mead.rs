//! Nelder–Mead (argmin) over the free variables: each point is projected on the equality constraints, the
//! inequalities enter as an exact ℓ1 penalty, and a point whose projection fails pays its residual. Restarts
//! from the best point with shrinking simplices.

use super::problem::{violation, ConstrainedProblem};
use super::project::project;
use super::status::{IterRecord, SolverReport, SolverSettings, SolverStatus};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use nalgebra::DMatrix;
use std::cell::RefCell;

/// Iterations per restart per `max_iterations` (the budget is max(this × max_iterations, [`NM_ITERS_PER_DIM`] ×
/// tangent dimension) per restart, over [`super::status::NM_RESTARTS`] restarts).
pub const NM_ITERS_PER_MAX: u64 = 5;
/// Minimum iterations per restart per dimension of the equality constraints' tangent space.
pub const NM_ITERS_PER_DIM: u64 = 60;
/// Edge of the first simplex in tangent coordinates, rad or m; halved at each restart.
pub const NM_INITIAL_SIZE: f64 = 0.1;

/// Orthonormal basis (columns) of the null space of the equality Jacobian at x (identity without equalities).
fn tangent_basis(p: &dyn ConstrainedProblem, x: &[f64]) -> DMatrix<f64> {
    let n = p.dim();
    let m = p.n_eq();
    if m == 0 {
        return DMatrix::identity(n, n);
    }
    let mut j = DMatrix::zeros(m, n);
    p.eq_jacobian(x, &mut j);
    // Null space from the SVD of Jᵀ J (n×n): eigenvectors of the zero eigenvalues.
    let svd = (j.transpose() * &j).svd(true, false);
    let u = svd.u.expect("requested");
    let smax = svd.singular_values.max();
    let cols: Vec<usize> = (0..n)
        .filter(|&k| svd.singular_values[k] <= 1e-10 * smax.max(1e-300))
        .collect();
    let mut b = DMatrix::zeros(n, cols.len());
    for (c, &k) in cols.iter().enumerate() {
        b.set_column(c, &u.column(k));
    }
    b
}

/// The penalised cost in tangent coordinates: a point y maps to x = project(centre + N y), with N an
/// orthonormal basis of the equality constraints' tangent space at the centre, so the simplex has no
/// directions that the projection would undo.
struct Penalised<'a> {
    p: &'a dyn ConstrainedProblem,
    tol: f64,
    rho: f64,
    centre: RefCell<Vec<f64>>,
    basis: RefCell<DMatrix<f64>>,
    best: RefCell<(f64, Vec<f64>)>,
}

impl Penalised<'_> {
    fn value(&self, y: &[f64]) -> (f64, Vec<f64>) {
        let c = self.centre.borrow();
        let b = self.basis.borrow();
        let x: Vec<f64> = (0..c.len())
            .map(|i| c[i] + (0..y.len()).map(|k| b[(i, k)] * y[k]).sum::<f64>())
            .collect();
        let pr = project(self.p, &x, self.tol * 0.1, 30);
        if pr.residual > self.tol {
            return (1e3 * (1.0 + pr.residual), pr.x);
        }
        let mut g = vec![0.0; self.p.n_ineq()];
        self.p.ineq(&pr.x, &mut g);
        let pen: f64 = g.iter().map(|v| v.max(0.0)).sum();
        let f = self.p.cost(&pr.x);
        (if f.is_finite() { f + self.rho * pen } else { 1e3 }, pr.x)
    }
}

/// argmin takes its problem by value; this borrows the penalised problem so the best point survives the run.
struct Borrowed<'a, 'b>(&'b Penalised<'a>);

impl CostFunction for Borrowed<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let (v, xp) = self.0.value(x);
        let mut b = self.0.best.borrow_mut();
        if v < b.0 {
            *b = (v, xp);
        }
        Ok(v)
    }
}

/// Minimises `p` from `x0`.
pub fn solve(p: &dyn ConstrainedProblem, x0: &[f64], s: &SolverSettings) -> SolverReport {
    let n = p.dim();
    let tol = s.feasibility_tolerance;
    let proj = project(p, x0, tol * 0.1, 100);
    if proj.residual > tol {
        return SolverReport::infeasible(proj.x, p.eq_name(proj.worst), proj.residual, "nelder_mead");
    }
    let pen = Penalised {
        p,
        tol,
        rho: 100.0,
        centre: RefCell::new(proj.x.clone()),
        basis: RefCell::new(DMatrix::identity(n, n)),
        best: RefCell::new((f64::INFINITY, proj.x.clone())),
    };
    let mut x = proj.x;
    let mut history = vec![IterRecord {
        iteration: 0,
        objective: p.cost(&x),
        violation: violation(p, &x).0,
        step: 0.0,
        trust: 0.0,
    }];
    let mut iterations = 0;
    let mut status = SolverStatus::MaxIterations;
    let mut size = NM_INITIAL_SIZE;
    let mut last_best = f64::INFINITY;
    for restart in 0..s.nm_restarts {
        // Re-centre on the best point; tangent basis there; simplex y = 0 and y = size·e_k.
        let basis = tangent_basis(p, &x);
        let d = basis.ncols();
        *pen.centre.borrow_mut() = x.clone();
        *pen.basis.borrow_mut() = basis;
        let mut simplex = vec![vec![0.0; d]];
        for k in 0..d {
            let mut v = vec![0.0; d];
            v[k] = size;
            simplex.push(v);
        }
        let solver = match NelderMead::new(simplex).with_sd_tolerance(1e-12) {
            Ok(sv) => sv,
            Err(e) => {
                status = SolverStatus::NumericalFailure(e.to_string());
                break;
            }
        };
        let iters = (s.max_iterations as u64 * NM_ITERS_PER_MAX).max(NM_ITERS_PER_DIM * d as u64);
        let res = Executor::new(Borrowed(&pen), solver)
            .configure(|st| st.max_iters(iters))
            .run();
        match res {
            Ok(r) => {
                iterations += r.state().get_iter() as usize;
            }
            Err(e) => {
                status = SolverStatus::NumericalFailure(e.to_string());
                break;
            }
        }
        let (bv, bx) = pen.best.borrow().clone();
        let step = bx.iter().zip(&x).fold(0.0f64, |a, (u, v)| a.max((u - v).abs()));
        x = bx;
        history.push(IterRecord {
            iteration: restart + 1,
            objective: p.cost(&x),
            violation: violation(p, &x).0,
            step,
            trust: size,
        });
        if (last_best - bv).abs() <= 1e-12 * (1.0 + bv.abs()) && step <= s.step_tolerance.max(1e-9) * 10.0 {
            status = SolverStatus::Converged;
            break;
        }
        last_best = bv;
        size *= 0.5;
    }
    let (viol, name) = violation(p, &x);
    if viol > tol {
        return SolverReport::infeasible(x, name, viol, "nelder_mead").with_history(history, iterations);
    }
    SolverReport {
        x,
        status,
        iterations,
        history,
        kkt_residual: f64::NAN,
        solver: "nelder_mead",
    }
}
