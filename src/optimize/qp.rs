//! Dense convex QPs through clarabel: minimise ½ xᵀ P x + qᵀ x s.t. E x = e, G x ≤ h (row blocks in that order,
//! clarabel's `ZeroConeT` then `NonnegativeConeT`). Infeasibility is a status, not an error.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

/// Wall-clock budget of one QP, s.
pub const QP_TIME_LIMIT_S: f64 = 10.0;

/// Outcome of one QP.
#[derive(Clone, Debug)]
pub struct QpSolution {
    /// The minimiser x.
    pub x: Vec<f64>,
    /// Multipliers of the equality rows, then of the inequality rows (≥ 0), clarabel's sign convention
    /// (P x + q + Aᵀ z = 0).
    pub z: Vec<f64>,
    /// How the QP ended.
    pub status: QpStatus,
}

/// Outcome of one QP solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpStatus {
    /// Solved to the solver's tolerance.
    Solved,
    /// The constraints have no solution (clarabel: primal infeasible).
    Infeasible,
    /// The QP solver failed (numerically or by its iteration limit).
    Failed,
}

fn to_csc(rows: &[&DMatrix<f64>], ncols: usize, upper_only: bool) -> CscMatrix<f64> {
    let nrows: usize = rows.iter().map(|m| m.nrows()).sum();
    let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
    let mut r0 = 0;
    for m in rows {
        for c in 0..ncols {
            for r in 0..m.nrows() {
                let v = m[(r, c)];
                if v != 0.0 && (!upper_only || r + r0 <= c) {
                    ii.push(r + r0);
                    jj.push(c);
                    vv.push(v);
                }
            }
        }
        r0 += m.nrows();
    }
    CscMatrix::new_from_triplets(nrows, ncols, ii, jj, vv)
}

/// Solves the QP. `p` must be symmetric positive semi-definite (its upper triangle is used).
pub fn solve(p: &DMatrix<f64>, q: &[f64], e: &DMatrix<f64>, ev: &[f64], g: &DMatrix<f64>, gv: &[f64]) -> QpSolution {
    let n = q.len();
    let pc = to_csc(&[p], n, true);
    let a = to_csc(&[e, g], n, false);
    let mut b = ev.to_vec();
    b.extend_from_slice(gv);
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    if e.nrows() > 0 {
        cones.push(SupportedConeT::ZeroConeT(e.nrows()));
    }
    if g.nrows() > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(g.nrows()));
    }
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 200,
        // A budget in time too (a QP here takes milliseconds): exhausting it is a failed step, never a hang.
        time_limit: QP_TIME_LIMIT_S,
        tol_gap_abs: 1e-11,
        tol_gap_rel: 1e-11,
        tol_feas: 1e-11,
        ..DefaultSettings::default()
    };
    let mut solver = match DefaultSolver::new(&pc, q, &a, &b, &cones, settings) {
        Ok(s) => s,
        Err(_) => {
            return QpSolution {
                x: vec![0.0; n],
                z: vec![0.0; b.len()],
                status: QpStatus::Failed,
            }
        }
    };
    solver.solve();
    let status = match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => QpStatus::Solved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => QpStatus::Infeasible,
        _ => QpStatus::Failed,
    };
    QpSolution {
        x: solver.solution.x.clone(),
        z: solver.solution.z.clone(),
        status,
    }
}
