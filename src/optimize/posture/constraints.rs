//! The posture problem as a [`ConstrainedProblem`]: the scaled cost and its gradient, the equalities (feet,
//! head task) and inequalities (ZMP in the support polygon, lifted-foot clearance) with their Jacobians.

use super::{EqKind, PostureProblem};
use crate::dynamics::{com, jacobian, kinematics};
use crate::optimize::problem::{central_difference, ConstrainedProblem};
use crate::optimize::spec::ZmpMode;
use nalgebra::DMatrix;

impl ConstrainedProblem for PostureProblem {
    fn dim(&self) -> usize {
        self.free.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn cost(&self, x: &[f64]) -> f64 {
        -self.drmsi(x) / self.f_scale
    }
    fn fd_step(&self) -> f64 {
        self.fd_step
    }
    /// The exact gradient (one evaluation counted), or central differences per `solver.gradient` and where the
    /// exact one is undefined.
    fn gradient(&self, x: &[f64], g: &mut [f64]) {
        if self.analytic_gradient {
            self.evaluations.set(self.evaluations.get() + 1);
            let q = self.fill_q(x);
            let mut gq = self.grad_q.borrow_mut();
            let ok = self
                .ws
                .borrow_mut()
                .value_and_gradient(&self.model, &q, &mut gq)
                .is_ok();
            if ok {
                for (k, &i) in self.free.iter().enumerate() {
                    g[k] = -gq[i] / self.f_scale;
                }
                return;
            }
            // Release the scratch borrows: the differences below evaluate through them.
            drop((q, gq));
        }
        central_difference(self, x, g, self.fd_step);
    }
    fn n_eq(&self) -> usize {
        self.eqs.len()
    }
    fn eq(&self, x: &[f64], c: &mut [f64]) {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        for (k, e) in self.eqs.iter().enumerate() {
            c[k] = match e.kind {
                EqKind::X { body, local } => d.body_point(body, local)[0],
                EqKind::Z { body, local } => d.body_point(body, local)[1],
                EqKind::Pitch(b) => d.angle[b],
            } - e.target;
        }
    }
    fn eq_jacobian(&self, x: &[f64], j: &mut DMatrix<f64>) {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        let mut jac = self.jac.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        for (k, e) in self.eqs.iter().enumerate() {
            let (row, p_body, local) = match e.kind {
                EqKind::X { body, local } => (0, body, local),
                EqKind::Z { body, local } => (1, body, local),
                EqKind::Pitch(b) => (2, b, [0.0, 0.0]),
            };
            jacobian::point_jacobian(&self.model, &d, p_body, local, true, 0, &mut jac);
            for (c, &i) in self.free.iter().enumerate() {
                j[(k, c)] = jac[(row, i)];
            }
        }
    }
    fn n_ineq(&self) -> usize {
        (if self.zmp_interval.is_some() { 2 } else { 0 }) + self.swing_points.len()
    }
    fn ineq(&self, x: &[f64], g: &mut [f64]) {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        let mut k = 0;
        if let Some([lo, hi]) = self.zmp_interval {
            let z = self.zmp_of(com::center_of_mass(&self.model, &d));
            g[0] = z - hi;
            g[1] = lo - z;
            k = 2;
        }
        for &p in &self.swing_points {
            let pos = d.point_position(&self.model, p);
            g[k] = self.terrain.height(pos[0]) + self.clearance - pos[1];
            k += 1;
        }
    }
    fn ineq_jacobian(&self, x: &[f64], j: &mut DMatrix<f64>) {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        let mut jac = self.jac.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        let mut k = 0;
        if self.zmp_interval.is_some() {
            let mut jc = DMatrix::zeros(2, self.model.nv);
            com::com_jacobian(&self.model, &mut d, &mut jc);
            let kz = match self.zmp_mode {
                ZmpMode::Static => 0.0,
                ZmpMode::ComAcceleration => self.com_acc[0] / (self.model.gravity + self.com_acc[1]),
            };
            for (c, &i) in self.free.iter().enumerate() {
                let dz = jc[(0, i)] - kz * jc[(1, i)];
                j[(0, c)] = dz;
                j[(1, c)] = -dz;
            }
            k = 2;
        }
        for &p in &self.swing_points {
            let pt = &self.model.points[p];
            jacobian::point_jacobian(&self.model, &d, pt.body, pt.local, false, 0, &mut jac);
            for (c, &i) in self.free.iter().enumerate() {
                j[(k, c)] = -jac[(1, i)];
            }
            k += 1;
        }
    }
    fn eq_name(&self, i: usize) -> String {
        self.eqs[i].name.clone()
    }
    fn ineq_name(&self, i: usize) -> String {
        let nz = if self.zmp_interval.is_some() { 2 } else { 0 };
        match (i, nz) {
            (0, 2) => "zmp (front edge of the support polygon)".into(),
            (1, 2) => "zmp (rear edge of the support polygon)".into(),
            _ => format!(
                "lifted foot clearance ({})",
                self.model.points[self.swing_points[i - nz]].name
            ),
        }
    }
}
