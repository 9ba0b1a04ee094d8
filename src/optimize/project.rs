//! Projection on the equality constraints c(x) = 0 within the bounds: Gauss–Newton with minimum-norm steps
//! Δ = −Jᵀ(JJᵀ)⁻¹c; when a step would leave the bounds, the step is a clarabel least-squares QP
//! min ½‖Δ‖² s.t. J Δ = −c, lower ≤ x + Δ ≤ upper.

use super::problem::ConstrainedProblem;
use super::qp::{self, QpStatus};
use nalgebra::{DMatrix, DVector};

/// Result of a projection.
#[derive(Clone, Debug)]
pub struct Projection {
    pub x: Vec<f64>,
    /// ‖c(x)‖∞ at the end.
    pub residual: f64,
    /// Index of the equality with the largest residual.
    pub worst: usize,
    pub iterations: usize,
}

/// Projects `x` (clamped into the bounds first). Converged when `residual ≤ tol`.
pub fn project<P: ConstrainedProblem + ?Sized>(p: &P, x: &[f64], tol: f64, max_iter: usize) -> Projection {
    let n = p.dim();
    let m = p.n_eq();
    let (lo, hi) = (p.lower(), p.upper());
    let mut x: Vec<f64> = (0..n).map(|i| x[i].clamp(lo[i], hi[i])).collect();
    let mut c = vec![0.0; m];
    let mut j = DMatrix::zeros(m, n);
    let mut it = 0;
    loop {
        p.eq(&x, &mut c);
        let (worst, res) = c
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |a, (i, v)| if v.abs() > a.1 { (i, v.abs()) } else { a });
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
        let jjt = &j * j.transpose();
        let cv = DVector::from_column_slice(&c);
        let step = match jjt.clone().cholesky() {
            Some(ch) => -(j.transpose() * ch.solve(&cv)),
            None => match jjt.pseudo_inverse(1e-12) {
                Ok(pinv) => -(j.transpose() * pinv * cv),
                Err(_) => {
                    return Projection {
                        x,
                        residual: res,
                        worst,
                        iterations: it,
                    }
                }
            },
        };
        let inside = (0..n).all(|i| x[i] + step[i] >= lo[i] - 1e-15 && x[i] + step[i] <= hi[i] + 1e-15);
        let step: Vec<f64> = if inside {
            step.as_slice().to_vec()
        } else {
            // Bounded least-squares step.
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
            let sol = qp::solve(&pm, &q, &j, &ev, &g, &gv);
            if sol.status != QpStatus::Solved {
                // The linearised constraints cannot be met inside the bounds: go as far as the bounds allow.
                step.iter()
                    .enumerate()
                    .map(|(i, s)| (x[i] + s).clamp(lo[i], hi[i]) - x[i])
                    .collect()
            } else {
                sol.x
            }
        };
        for i in 0..n {
            x[i] = (x[i] + step[i]).clamp(lo[i], hi[i]);
        }
    }
}
