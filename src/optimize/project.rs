//! Projection on the equality constraints c(x) = 0 within the bounds: Gauss–Newton with minimum-norm steps
//! Δ = −Jᵀ(JJᵀ)⁻¹c; when a step would leave the bounds, the step is a clarabel least-squares QP
//! min ½‖Δ‖² s.t. J Δ = −c, lower ≤ x + Δ ≤ upper.

use super::problem::ConstrainedProblem;
use super::qp::{self, QpStatus};
use nalgebra::{DMatrix, DVector};

/// Result of a projection.
#[derive(Clone, Debug)]
pub struct Projection {
    /// The projected point.
    pub x: Vec<f64>,
    /// ‖c(x)‖∞ at the end.
    pub residual: f64,
    /// Index of the equality with the largest residual.
    pub worst: usize,
    /// Gauss–Newton iterations used.
    pub iterations: usize,
}

/// Projects `x` (clamped into the bounds first). Converged when `residual ≤ tol`.
pub fn project<P: ConstrainedProblem + ?Sized>(p: &P, x: &[f64], tol: f64, max_iter: usize) -> Projection {
    let n = p.dim();
    let m = p.n_eq();
    let (lo, hi) = (p.lower(), p.upper());
    let mut x: Vec<f64> = (0..n).map(|i| x[i].clamp(lo[i], hi[i])).collect();
    let mut c = vec![0.0; m];
    let mut ct = vec![0.0; m];
    let mut j = DMatrix::zeros(m, n);
    let norm = |c: &[f64]| c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut mu = 1e-8;
    let mut it = 0;
    loop {
        p.eq(&x, &mut c);
        let res = norm(&c);
        let worst = c
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |a, (i, v)| if v.abs() > a.1 { (i, v.abs()) } else { a })
            .0;
        if res <= tol || it >= max_iter || m == 0 {
            return Projection {
                x,
                residual: res,
                worst,
                iterations: it,
            };
        }
        it += 1;
        p.eq_jacobian(&x, &mut j);
        // Gauss–Newton (bounded minimum-norm step), else the clarabel bounded least-squares step, else a
        // Levenberg–Marquardt step; each backtracked until the residual decreases.
        let mut moved = false;
        for kind in 0..3 {
            // Computed lazily: the clarabel step costs far more than the others.
            let step = match kind {
                0 => bounded_min_norm_step(&j, &c, &x, lo, hi),
                1 => qp_step(&j, &c, &x, lo, hi),
                _ => lm_step(&j, &c, mu),
            };
            let Some(step) = step else { continue };
            let mut t = 1.0;
            while t > 1e-4 {
                let xt: Vec<f64> = (0..n).map(|i| (x[i] + t * step[i]).clamp(lo[i], hi[i])).collect();
                p.eq(&xt, &mut ct);
                if norm(&ct) < res {
                    x = xt;
                    moved = true;
                    break;
                }
                t *= 0.5;
            }
            if moved {
                mu = (mu * 0.1).max(1e-12);
                break;
            }
        }
        if !moved {
            mu *= 100.0;
            if mu > 1e6 {
                return Projection {
                    x,
                    residual: res,
                    worst,
                    iterations: it,
                };
            }
        }
    }
}

/// The clarabel least-squares step min ½‖Δ‖² s.t. J Δ = −c, lower ≤ x + Δ ≤ upper (None if infeasible).
fn qp_step(j: &DMatrix<f64>, c: &[f64], x: &[f64], lo: &[f64], hi: &[f64]) -> Option<Vec<f64>> {
    let n = x.len();
    let pm = DMatrix::identity(n, n);
    let q = vec![0.0; n];
    let mut g = DMatrix::zeros(2 * n, n);
    let mut gv = vec![0.0; 2 * n];
    for i in 0..n {
        g[(i, i)] = 1.0;
        gv[i] = hi[i] - x[i];
        g[(n + i, i)] = -1.0;
        gv[n + i] = x[i] - lo[i];
    }
    let ev: Vec<f64> = c.iter().map(|v| -v).collect();
    let sol = qp::solve(&pm, &q, j, &ev, &g, &gv);
    (sol.status == QpStatus::Solved).then_some(sol.x)
}

/// Levenberg–Marquardt step Δ = −Jᵀ(JJᵀ + μI)⁻¹c (always defined).
fn lm_step(j: &DMatrix<f64>, c: &[f64], mu: f64) -> Option<Vec<f64>> {
    let m = j.nrows();
    let a = j * j.transpose() + DMatrix::identity(m, m) * mu;
    let y = a.cholesky()?.solve(&DVector::from_column_slice(c));
    Some((-(j.transpose() * y)).as_slice().to_vec())
}

/// Minimum-norm Gauss–Newton step `J Δ = −c` that keeps `x + Δ` inside the bounds, by an active set: variables
/// whose step would cross a bound are fixed at it and the step is recomputed on the others. `None` if the
/// remaining columns cannot satisfy the linearised constraints.
fn bounded_min_norm_step(j: &DMatrix<f64>, c: &[f64], x: &[f64], lo: &[f64], hi: &[f64]) -> Option<Vec<f64>> {
    let (m, n) = (j.nrows(), j.ncols());
    let mut fixed: Vec<Option<f64>> = vec![None; n];
    for _ in 0..=n {
        // Residual after the fixed moves, and the reduced Jacobian of the free columns.
        let mut r = DVector::from_iterator(m, c.iter().map(|v| -v));
        for (k, f) in fixed.iter().enumerate() {
            if let Some(d) = f {
                for i in 0..m {
                    r[i] -= j[(i, k)] * d;
                }
            }
        }
        let mut jr = j.clone();
        for (k, f) in fixed.iter().enumerate() {
            if f.is_some() {
                jr.column_mut(k).fill(0.0);
            }
        }
        let jjt = &jr * jr.transpose();
        let y = jjt.cholesky()?.solve(&r);
        let d = jr.transpose() * y;
        let mut step: Vec<f64> = (0..n).map(|k| fixed[k].unwrap_or(d[k])).collect();
        let mut newly = false;
        for k in 0..n {
            if fixed[k].is_none() {
                if x[k] + step[k] > hi[k] {
                    fixed[k] = Some(hi[k] - x[k]);
                    newly = true;
                } else if x[k] + step[k] < lo[k] {
                    fixed[k] = Some(lo[k] - x[k]);
                    newly = true;
                }
            }
        }
        if !newly {
            // Check the linearised residual is met (the reduced system may have lost rank silently).
            let res = j * DVector::from_column_slice(&step) + DVector::from_column_slice(c);
            if res.amax() > 1e-9 * (1.0 + DVector::from_column_slice(c).amax()) {
                return None;
            }
            for k in 0..n {
                step[k] = step[k].clamp(lo[k] - x[k], hi[k] - x[k]);
            }
            return Some(step);
        }
    }
    None
}
