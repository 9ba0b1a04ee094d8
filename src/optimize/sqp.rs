//! SQP with a trust region: each step a clarabel QP in the ∞-norm trust region with the constraints linearised
//! and the inequalities made elastic (an exact ℓ1 penalty, so every QP is feasible); equality constraints are
//! restored after each step by projection; damped-BFGS Hessian of the Lagrangian; ℓ1 merit ratio test. Gradients
//! come from the problem ([`ConstrainedProblem::gradient`]), so the posture problem's exact DRMSI gradient feeds
//! the QP, the BFGS updates and the finite-difference Hessian alike.

use super::problem::{violation, ConstrainedProblem};
use super::project::project;
use super::qp::{self, QpStatus};
use super::status::{IterRecord, SolverReport, SolverSettings, SolverStatus};
use nalgebra::{DMatrix, DVector};

/// Minimises `p` from `x0`.
pub fn solve(p: &dyn ConstrainedProblem, x0: &[f64], s: &SolverSettings) -> SolverReport {
    let n = p.dim();
    let (me, mi) = (p.n_eq(), p.n_ineq());
    let tol = s.feasibility_tolerance;
    let proj = project(p, x0, tol * 0.1, 100);
    if proj.residual > tol {
        return SolverReport::infeasible(proj.x, p.eq_name(proj.worst), proj.residual, "sqp");
    }
    let mut x = proj.x;
    let (lo, hi) = (p.lower().to_vec(), p.upper().to_vec());
    let mut h = DMatrix::<f64>::identity(n, n);
    let mut lam = vec![0.0; me];
    let mut mu = vec![0.0; mi];
    if s.exact_hessian {
        h = lagrangian_hessian(p, &x, &lam, &mu);
    }
    let mut trust = s.trust_radius;
    let mut rho = 10.0;
    let mut f = p.cost(&x);
    let mut grad = vec![0.0; n];
    p.gradient(&x, &mut grad);
    let mut c = vec![0.0; me];
    let mut gi = vec![0.0; mi];
    let mut jc = DMatrix::zeros(me, n);
    let mut jg = DMatrix::zeros(mi, n);
    let mut history = Vec::new();
    let mut status = SolverStatus::MaxIterations;
    let mut iterations = 0;
    let viol_of = |g: &[f64]| g.iter().map(|v| v.max(0.0)).sum::<f64>();
    history.push(IterRecord {
        iteration: 0,
        objective: f,
        violation: violation(p, &x).0,
        step: 0.0,
        trust,
    });
    for it in 1..=s.max_iterations {
        iterations = it;
        p.eq(&x, &mut c);
        p.eq_jacobian(&x, &mut jc);
        p.ineq(&x, &mut gi);
        p.ineq_jacobian(&x, &mut jg);
        // QP in (Δ, t): min ½ΔᵀHΔ + ∇fᵀΔ + ρ Σt  s.t. J_c Δ = −c, g + J_g Δ ≤ t, t ≥ 0, box ∩ trust region.
        let nv = n + mi;
        let mut pm = DMatrix::zeros(nv, nv);
        pm.view_mut((0, 0), (n, n)).copy_from(&h);
        for k in 0..mi {
            pm[(n + k, n + k)] = 1e-9;
        }
        let mut q = grad.clone();
        q.extend(std::iter::repeat_n(rho, mi));
        let mut e = DMatrix::zeros(me, nv);
        e.view_mut((0, 0), (me, n)).copy_from(&jc);
        // After projection c is at round-off level; asking the QP for it exactly makes a rank-deficient J_c
        // (redundant foot rows) inconsistent, so the step is required to be tangent.
        let ev: Vec<f64> = c.iter().map(|v| if v.abs() <= tol { 0.0 } else { -v }).collect();
        let ng = 2 * mi + 2 * n;
        let mut g = DMatrix::zeros(ng, nv);
        let mut gv = vec![0.0; ng];
        for k in 0..mi {
            for j in 0..n {
                g[(k, j)] = jg[(k, j)];
            }
            g[(k, n + k)] = -1.0;
            gv[k] = -gi[k];
            g[(mi + k, n + k)] = -1.0;
        }
        for j in 0..n {
            let r = 2 * mi + j;
            g[(r, j)] = 1.0;
            gv[r] = (hi[j] - x[j]).min(trust).max(0.0);
            g[(r + n, j)] = -1.0;
            gv[r + n] = (x[j] - lo[j]).min(trust).max(0.0);
        }
        let sol = qp::solve(&pm, &q, &e, &ev, &g, &gv);
        if sol.status != QpStatus::Solved {
            trust *= 0.5;
            if trust < 1e-12 {
                status = SolverStatus::NumericalFailure(format!(
                    "QP subproblem failed ({:?}) at iteration {it}",
                    sol.status
                ));
                break;
            }
            continue;
        }
        let d = &sol.x[..n];
        let tvec = &sol.x[n..];
        let mu_max = sol.z[me..me + mi].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let dv = DVector::from_column_slice(d);
        let quad = 0.5 * dv.dot(&(&h * &dv));
        let lin: f64 = grad.iter().zip(d).map(|(a, b)| a * b).sum();
        let pred = -(lin + quad) + rho * (viol_of(&gi) - tvec.iter().map(|v| v.max(0.0)).sum::<f64>());
        let dnorm = d.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let feasible_now = violation(p, &x).0 <= tol;
        if (dnorm <= s.step_tolerance || pred <= 1e-14 * (1.0 + f.abs())) && feasible_now {
            status = SolverStatus::Converged;
            break;
        }
        let trial: Vec<f64> = (0..n).map(|j| x[j] + d[j]).collect();
        let pr = project(p, &trial, tol * 0.1, 30);
        if pr.residual > tol {
            trust = 0.5 * dnorm.max(1e-12);
            continue;
        }
        let xt = pr.x;
        let ft = p.cost(&xt);
        let mut git = vec![0.0; mi];
        p.ineq(&xt, &mut git);
        let merit = f + rho * viol_of(&gi);
        let merit_t = ft + rho * viol_of(&git);
        let ared = merit - merit_t;
        let ratio = if pred > 0.0 { ared / pred } else { -1.0 };
        if ratio > 0.1 && ft.is_finite() {
            let mut grad_t = vec![0.0; n];
            p.gradient(&xt, &mut grad_t);
            // Lagrangian-gradient difference with the QP's multipliers.
            let mut jct = DMatrix::zeros(me, n);
            let mut jgt = DMatrix::zeros(mi, n);
            p.eq_jacobian(&xt, &mut jct);
            p.ineq_jacobian(&xt, &mut jgt);
            let lam_v = DVector::from_column_slice(&sol.z[..me]);
            let mu_v = DVector::from_column_slice(&sol.z[me..me + mi]);
            let y = DVector::from_iterator(n, (0..n).map(|j| grad_t[j] - grad[j]))
                + (&jct - &jc).transpose() * lam_v
                + (&jgt - &jg).transpose() * mu_v;
            let sv = DVector::from_iterator(n, (0..n).map(|j| xt[j] - x[j]));
            lam.copy_from_slice(&sol.z[..me]);
            mu.copy_from_slice(&sol.z[me..me + mi]);
            if s.exact_hessian {
                h = lagrangian_hessian(p, &xt, &lam, &mu);
            } else {
                bfgs_update(&mut h, &sv, &y);
            }
            let step = sv.amax();
            x = xt;
            f = ft;
            grad = grad_t;
            if ratio > 0.75 && dnorm >= 0.9 * trust {
                trust = (2.0 * trust).min(1.0);
            }
            history.push(IterRecord {
                iteration: it,
                objective: f,
                violation: violation(p, &x).0,
                step,
                trust,
            });
            if step <= s.step_tolerance && violation(p, &x).0 <= tol {
                status = SolverStatus::Converged;
                break;
            }
        } else {
            trust = 0.25 * dnorm;
            if trust <= s.step_tolerance && feasible_now {
                status = SolverStatus::Converged;
                break;
            }
        }
        rho = rho.max(2.0 * mu_max);
    }
    let (viol, name) = violation(p, &x);
    if viol > tol {
        return SolverReport::infeasible(x, name, viol, "sqp").with_history(history, iterations);
    }
    let kkt = kkt_residual(p, &x);
    SolverReport {
        x,
        status,
        iterations,
        history,
        kkt_residual: kkt,
        solver: "sqp",
    }
}

/// Hessian of the Lagrangian f + λᵀc + μᵀg by forward differences of its gradient (the objective's gradient from
/// [`ConstrainedProblem::gradient`]: exact for the posture problem by default, central differences otherwise),
/// symmetrised, then made positive definite by raising its eigenvalues to
/// at least 1e-6 of the largest magnitude (so every QP is convex).
pub fn lagrangian_hessian(p: &dyn ConstrainedProblem, x: &[f64], lam: &[f64], mu: &[f64]) -> DMatrix<f64> {
    let n = p.dim();
    let (me, mi) = (p.n_eq(), p.n_ineq());
    let grad_l = |x: &[f64]| {
        let mut g = vec![0.0; n];
        p.gradient(x, &mut g);
        let mut jc = DMatrix::zeros(me, n);
        let mut jg = DMatrix::zeros(mi, n);
        p.eq_jacobian(x, &mut jc);
        p.ineq_jacobian(x, &mut jg);
        let mut v = DVector::from_column_slice(&g);
        if me > 0 {
            v += jc.transpose() * DVector::from_column_slice(lam);
        }
        if mi > 0 {
            v += jg.transpose() * DVector::from_column_slice(mu);
        }
        v
    };
    let g0 = grad_l(x);
    let mut h = DMatrix::zeros(n, n);
    let mut xp = x.to_vec();
    for j in 0..n {
        let hj = 1e-4 * x[j].abs().max(1.0);
        xp[j] = x[j] + hj;
        let gj = grad_l(&xp);
        xp[j] = x[j];
        h.set_column(j, &((gj - &g0) / hj));
    }
    let h = (&h + h.transpose()) * 0.5;
    let eig = h.symmetric_eigen();
    let top = eig.eigenvalues.amax().max(1e-12);
    let floor = 1e-6 * top;
    let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|v| v.max(floor)));
    &eig.eigenvectors * d * eig.eigenvectors.transpose()
}

/// Damped BFGS (Powell) update keeping H positive definite.
pub fn bfgs_update(h: &mut DMatrix<f64>, s: &DVector<f64>, y: &DVector<f64>) {
    let hs = &*h * s;
    let shs = s.dot(&hs);
    if shs <= 1e-300 {
        return;
    }
    let sy = s.dot(y);
    let theta = if sy >= 0.2 * shs { 1.0 } else { 0.8 * shs / (shs - sy) };
    let r = y * theta + &hs * (1.0 - theta);
    let sr = s.dot(&r);
    if sr <= 1e-300 {
        return;
    }
    *h += &r * r.transpose() / sr - &hs * hs.transpose() / shs;
}

/// First-order optimality at x: ‖∇f + J_cᵀλ + J_Aᵀμ + ν‖∞ minimised over the equality multipliers λ (free), the
/// multipliers μ ≥ 0 of the active inequalities (g ≥ −1e-7) and ν of the active bounds (ν ≥ 0 at an upper bound,
/// ≤ 0 at a lower one), by active-set non-negative least squares. 0 at a KKT point.
pub fn kkt_residual(p: &dyn ConstrainedProblem, x: &[f64]) -> f64 {
    let n = p.dim();
    let (me, mi) = (p.n_eq(), p.n_ineq());
    let mut grad = vec![0.0; n];
    p.gradient(x, &mut grad);
    let mut jc = DMatrix::zeros(me, n);
    let mut jg = DMatrix::zeros(mi, n);
    p.eq_jacobian(x, &mut jc);
    p.ineq_jacobian(x, &mut jg);
    let mut gi = vec![0.0; mi];
    p.ineq(x, &mut gi);
    let (lo, hi) = (p.lower(), p.upper());
    // Columns of A: constraint normals (eq rows, active ineq rows, ±e_j of active bounds); sign pattern.
    let mut cols: Vec<(DVector<f64>, bool)> = Vec::new();
    for r in 0..me {
        cols.push((jc.row(r).transpose(), false));
    }
    for r in 0..mi {
        if gi[r] >= -1e-7 {
            cols.push((jg.row(r).transpose(), true));
        }
    }
    for j in 0..n {
        let mut e = DVector::zeros(n);
        if hi[j] - x[j] <= 1e-9 {
            e[j] = 1.0;
            cols.push((e, true));
        } else if x[j] - lo[j] <= 1e-9 {
            e[j] = -1.0;
            cols.push((e, true));
        }
    }
    let k = cols.len();
    let gv = DVector::from_column_slice(&grad);
    if k == 0 {
        return gv.amax();
    }
    let mut a = DMatrix::zeros(n, k);
    for (c, (v, _)) in cols.iter().enumerate() {
        a.set_column(c, v);
    }
    // min ‖g + A w‖ with w_c ≥ 0 on signed columns: least squares, dropping signed columns whose multiplier
    // comes out negative until none does (an active-set NNLS; the sets here are small).
    let mut keep: Vec<bool> = vec![true; k];
    for _ in 0..=k {
        let idx: Vec<usize> = (0..k).filter(|&c| keep[c]).collect();
        if idx.is_empty() {
            return gv.amax();
        }
        let mut ak = DMatrix::zeros(n, idx.len());
        for (c, &i) in idx.iter().enumerate() {
            ak.set_column(c, &a.column(i));
        }
        let Ok(w) = ak.clone().svd(true, true).solve(&(-&gv), 1e-12) else {
            return f64::NAN;
        };
        let bad = idx
            .iter()
            .enumerate()
            .filter(|(c, &i)| cols[i].1 && w[*c] < 0.0)
            .min_by(|x, y| w[x.0].total_cmp(&w[y.0]));
        match bad {
            Some((_, &i)) => keep[i] = false,
            None => return (&gv + ak * w).amax(),
        }
    }
    f64::NAN
}
