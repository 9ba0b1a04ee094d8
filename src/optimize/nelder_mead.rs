//! Nelder–Mead (argmin) over the free variables: each point is projected on the equality constraints, the
//! inequalities enter as an exact ℓ1 penalty, and a point whose projection fails pays its residual. Restarts
//! from the best point with shrinking simplices.

use super::problem::{violation, ConstrainedProblem};
use super::project::project;
use super::{IterRecord, SolverReport, SolverSettings, SolverStatus};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use std::cell::RefCell;

struct Penalised<'a> {
    p: &'a dyn ConstrainedProblem,
    tol: f64,
    rho: f64,
    best: RefCell<(f64, Vec<f64>)>,
}

impl Penalised<'_> {
    fn value(&self, x: &[f64]) -> (f64, Vec<f64>) {
        let pr = project(self.p, x, self.tol * 0.1, 30);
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
    let (lo, hi) = (p.lower(), p.upper());
    let mut size = 0.1;
    let mut last_best = f64::INFINITY;
    for restart in 0..s.nm_restarts {
        // Simplex: x and x + size·e_i (stepping inwards at an upper bound).
        let mut simplex = vec![x.clone()];
        for i in 0..n {
            let mut v = x.clone();
            let step = if x[i] + size <= hi[i] { size } else { -size };
            v[i] = (x[i] + step).clamp(lo[i], hi[i]);
            simplex.push(v);
        }
        let solver = match NelderMead::new(simplex).with_sd_tolerance(1e-12) {
            Ok(sv) => sv,
            Err(e) => {
                status = SolverStatus::NumericalFailure(e.to_string());
                break;
            }
        };
        let iters = s.max_iterations as u64 * 25;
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
