//! ZMP preview control of the cart-table model (Kajita et al., "Biped walking pattern generation by using
//! preview control of zero-moment point", ICRA 2003), in Katayama's incremental formulation.
//!
//! Model, sample time T, CoM height z_c: state x = [c, ċ, c̈], input u = the CoM jerk,
//!
//! ```text
//! x_{k+1} = A x_k + B u_k,  A = [[1, T, T²/2], [0, 1, T], [0, 0, 1]],  B = [T³/6, T²/2, T]ᵀ
//! p_k     = C x_k,          C = [1, 0, −z_c/g]                          (the ZMP of the cart-table)
//! ```
//!
//! The augmented system X̃ = [e_k, Δx_k] (e = p − p_ref) with Ã = [[1, CA], [0, A]], B̃ = [CB; B] and
//! Q̃ = diag(Q_e, 0, 0, 0) gives the discrete Riccati equation
//! `P = Q̃ + ÃᵀPÃ − ÃᵀPB̃ (R + B̃ᵀPB̃)⁻¹ B̃ᵀPÃ`, solved here by fixed-point iteration to convergence. Then
//! `[G_I, G_x] = (R + B̃ᵀPB̃)⁻¹ B̃ᵀPÃ`, `G_p(1) = −G_I`, `X_1 = −A_cᵀ P Ĩ`, `G_p(j) = (R + B̃ᵀPB̃)⁻¹ B̃ᵀ X_{j−1}`,
//! `X_j = A_cᵀ X_{j−1}` with `A_c = Ã − B̃ [G_I, G_x]`, and the control
//! `u_k = −G_I Σ_{i≤k} e_i − G_x x_k − Σ_{j=1}^{N} G_p(j) p_ref(k+j)`.

use crate::error::{Error, Result};
use nalgebra::{Matrix3, Matrix4, RowVector3, Vector3, Vector4};

/// Preview gains for one (T, z_c, Q_e, R, horizon).
#[derive(Clone, Debug)]
pub struct PreviewController {
    /// Sample time T, s.
    pub sample_time: f64,
    /// CoM height z_c of the cart-table model, m.
    pub zc: f64,
    /// Gravity g, m/s².
    pub gravity: f64,
    /// Discrete cart-table state matrix A (state [c, ċ, c̈]).
    pub a: Matrix3<f64>,
    /// Input vector B (the jerk).
    pub b: Vector3<f64>,
    /// Output row C: ZMP = c − (z_c/g) c̈.
    pub c: RowVector3<f64>,
    /// Integral gain G_I.
    pub gi: f64,
    /// State gain G_x.
    pub gx: RowVector3<f64>,
    /// Preview gains G_p(1..=N).
    pub gp: Vec<f64>,
    /// Riccati iterations used.
    pub iterations: usize,
}

impl PreviewController {
    /// Computes the gains. Errors (numerical) if the Riccati iteration does not converge.
    pub fn new(sample_time: f64, zc: f64, gravity: f64, horizon: f64, q_error: f64, r_input: f64) -> Result<Self> {
        let t = sample_time;
        if !(zc > 0.0 && gravity > 0.0) {
            return Err(Error::Numerical(format!(
                "preview control needs a CoM height > 0 and gravity > 0 (got z_c = {zc} m, g = {gravity})"
            )));
        }
        let a = Matrix3::new(1.0, t, t * t / 2.0, 0.0, 1.0, t, 0.0, 0.0, 1.0);
        let b = Vector3::new(t * t * t / 6.0, t * t / 2.0, t);
        let c = RowVector3::new(1.0, 0.0, -zc / gravity);
        let ca = c * a;
        let cb = (c * b)[0];
        let mut at = Matrix4::zeros();
        at[(0, 0)] = 1.0;
        for j in 0..3 {
            at[(0, j + 1)] = ca[j];
            for i in 0..3 {
                at[(i + 1, j + 1)] = a[(i, j)];
            }
        }
        let bt = Vector4::new(cb, b[0], b[1], b[2]);
        let mut q = Matrix4::zeros();
        q[(0, 0)] = q_error;
        let mut p = q;
        let mut iterations = 0;
        let mut converged = false;
        for it in 0..200_000 {
            let pb = p * bt;
            let s = r_input + (bt.transpose() * pb)[0];
            let pa = p * at;
            let next = q + at.transpose() * pa - (at.transpose() * pb) * (pb.transpose() * at) / s;
            let diff = (next - p).abs().max();
            let scale = next.abs().max().max(1e-300);
            p = next;
            iterations = it + 1;
            if diff <= 1e-13 * scale {
                converged = true;
                break;
            }
        }
        if !converged || !p.iter().all(|x| x.is_finite()) {
            return Err(Error::Numerical(format!(
                "the preview-control Riccati equation did not converge in {iterations} iterations"
            )));
        }
        let pb = p * bt;
        let s = r_input + (bt.transpose() * pb)[0];
        let k = (pb.transpose() * at) / s; // 1×4
        let gi = k[0];
        let gx = RowVector3::new(k[1], k[2], k[3]);
        let ac = at - bt * k;
        let n = (horizon / t).round().max(1.0) as usize;
        let mut gp = Vec::with_capacity(n);
        gp.push(-gi);
        let mut x = -(ac.transpose() * p * Vector4::new(1.0, 0.0, 0.0, 0.0));
        for _ in 1..n {
            gp.push((bt.transpose() * x)[0] / s);
            x = ac.transpose() * x;
        }
        Ok(PreviewController {
            sample_time: t,
            zc,
            gravity,
            a,
            b,
            c,
            gi,
            gx,
            gp,
            iterations,
        })
    }

    /// Runs the controller over a whole ZMP reference (one value per sample; beyond the end the last value is
    /// previewed) from the state `x0`. Returns the CoM states [c, ċ, c̈] and the cart-table ZMP per sample.
    ///
    /// The model is translation invariant, so the run is made relative to the first reference value (added back
    /// on output): with a finite horizon Σ G_p ≠ −G_x\[0\] exactly, and an absolute offset would otherwise start
    /// an integral transient.
    pub fn run(&self, zmp_ref: &[f64], x0: [f64; 3]) -> (Vec<[f64; 3]>, Vec<f64>) {
        let n = zmp_ref.len();
        let p0 = zmp_ref.first().copied().unwrap_or(0.0);
        let last = zmp_ref.last().copied().unwrap_or(0.0) - p0;
        let at = |k: usize| if k < n { zmp_ref[k] - p0 } else { last };
        let mut x = Vector3::new(x0[0] - p0, x0[1], x0[2]);
        let mut sum_e = 0.0;
        let mut states = Vec::with_capacity(n);
        let mut zmp = Vec::with_capacity(n);
        for k in 0..n {
            let p = (self.c * x)[0];
            states.push([x[0] + p0, x[1], x[2]]);
            zmp.push(p + p0);
            sum_e += p - at(k);
            let mut preview = 0.0;
            for (j, g) in self.gp.iter().enumerate() {
                preview += g * at(k + j + 1);
            }
            let u = -self.gi * sum_e - (self.gx * x)[0] - preview;
            x = self.a * x + self.b * u;
        }
        (states, zmp)
    }
}
