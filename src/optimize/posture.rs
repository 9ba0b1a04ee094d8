//! The posture problem: maximise DRMSI over the free variables (waist height = base z, base x and pitch, the
//! non-frozen joints) subject to
//!
//! * foot placement (equalities): each contact's reference point at its target on the terrain and the foot
//!   (or toe segment) level; in surface contact the toe segment lies flat too; in double support the second
//!   foot is the closed chain's other end;
//! * the head task (equalities): head-tip height (and x if given) at the desired values;
//! * the ZMP inside the support polygon shrunk by the margin (inequalities), and in single support the lifted
//!   foot above the terrain (inequalities);
//! * bounds: joint limits, waist-height bounds.
//!
//! The cost handed to the solvers is `−DRMSI / DRMSI_nominal` (minimised, scaled to ≈ −1).

use super::problem::{central_difference, ConstrainedProblem};
use super::spec::{GradientKind, OptimizeSpec, ZmpMode};
use crate::dynamics::contact::{Contact, ContactKind};
use crate::dynamics::{com, jacobian, kinematics, Data};
use crate::error::{Error, Result};
use crate::manipulability::{DrmWorkspace, RankMode};
use crate::model::Model;
use crate::problem::posture::place_on_ground;
use crate::problem::Problem;
use crate::terrain::TerrainSpec;
use nalgebra::DMatrix;
use std::cell::{Cell, RefCell};

/// What an equality row constrains.
#[derive(Clone, Debug)]
enum EqKind {
    PointX(usize),
    PointZ(usize),
    /// World angle of a body.
    Pitch(usize),
}

#[derive(Clone, Debug)]
struct EqRow {
    kind: EqKind,
    target: f64,
    name: String,
}

/// The posture optimisation problem (implements [`ConstrainedProblem`]).
pub struct PostureProblem {
    pub model: Model,
    pub contacts: Vec<Contact>,
    pub terrain: TerrainSpec,
    /// q indices of the decision variables.
    pub free: Vec<usize>,
    /// Full q holding the frozen values.
    pub q_fixed: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    eqs: Vec<EqRow>,
    /// Allowed ZMP interval (support polygon shrunk by the margin); `None` for a fixed base.
    pub zmp_interval: Option<[f64; 2]>,
    /// The full support polygon `[x_min, x_max]` and the support height.
    pub polygon: Option<[f64; 2]>,
    pub support_height: f64,
    zmp_mode: ZmpMode,
    com_acc: [f64; 2],
    /// Points of the lifted foot (single support) with their clearance.
    swing_points: Vec<usize>,
    clearance: f64,
    /// DRMSI scale (nominal DRMSI).
    pub f_scale: f64,
    fd_step: f64,
    /// Exact DRMSI gradient (`solver.gradient = analytic`) instead of central differences.
    analytic_gradient: bool,
    grad_q: RefCell<Vec<f64>>,
    ws: RefCell<DrmWorkspace>,
    data: RefCell<Data>,
    jac: RefCell<DMatrix<f64>>,
    q_scratch: RefCell<Vec<f64>>,
    /// Cost evaluations so far.
    pub evaluations: Cell<usize>,
    /// The task (head) body and point.
    pub task_body: usize,
    pub task_local: [f64; 2],
    pub task_frame: String,
}

impl PostureProblem {
    /// Builds the problem of `pb`; `q_start` is the configuration the defaults (step length, head height) are
    /// read from (normally the nominal posture). `fix` optionally fixes one q index at a value (sweeps).
    pub fn new(pb: &Problem, q_start: &[f64], fix: Option<(usize, f64)>) -> Result<PostureProblem> {
        let model = pb.model.clone();
        let spec: &OptimizeSpec = &pb.spec.optimize;
        let file = pb.file.as_str();
        spec.validate(&model, file)?;
        let contacts = pb.spec.posture.contacts.clone();
        let mut settings = pb.spec.index.clone();
        settings.rank = RankMode::Structural;
        let mut ws = DrmWorkspace::new(&model, &settings, &contacts, file)?;
        ws.geometry = false;
        let frozen = spec.frozen_joints(&model);
        let nv = model.nv;
        let mut free = Vec::new();
        let (mut lower, mut upper) = (Vec::new(), Vec::new());
        for i in 0..nv {
            if frozen.contains(&model.joint_name[i]) || fix.map(|f| f.0) == Some(i) {
                continue;
            }
            free.push(i);
            if model.actuated[i] {
                let (mut lo, mut hi) = (model.lower[i], model.upper[i]);
                if let Some(b) = spec.joint_bounds.get(&model.joint_name[i]) {
                    lo = b.lower;
                    hi = b.upper;
                }
                lower.push(lo);
                upper.push(hi);
            } else {
                match i {
                    0 => {
                        lower.push(-10.0);
                        upper.push(10.0);
                    }
                    1 => {
                        lower.push(spec.waist_height.lower);
                        upper.push(spec.waist_height.upper);
                    }
                    _ => {
                        lower.push(-1.0);
                        upper.push(1.0);
                    }
                }
            }
        }
        let mut q_fixed = q_start.to_vec();
        if let Some((i, v)) = fix {
            q_fixed[i] = v;
        }
        let mut data = Data::new(&model);
        let terrain = pb.spec.terrain.clone();
        let mut eqs = Vec::new();
        let mut polygon: Option<[f64; 2]> = None;
        let mut support_height = 0.0;
        let mut swing_points = Vec::new();
        if model.floating_base {
            kinematics::forward_kinematics(&model, &mut data, q_start);
            let feet = model.feet.expect("validated: contacts need feet");
            let ref_x0 = contacts
                .first()
                .map(|c| data.point_position(&model, c.body_and_point(&model).1)[0]);
            for (k, c) in contacts.iter().enumerate() {
                let f = feet[c.side.index()];
                let (body, rp) = c.body_and_point(&model);
                let x_target = if k == 0 {
                    spec.stance.support_x
                } else {
                    let nominal = data.point_position(&model, rp)[0] - ref_x0.unwrap();
                    spec.stance.support_x + spec.stance.step_length.unwrap_or(nominal)
                };
                let field = if k == 0 {
                    "optimize.stance.support_x"
                } else {
                    "optimize.stance.step_length"
                };
                // The contacting part must rest on one level of the terrain.
                let (lo_pt, hi_pt) = match c.kind {
                    ContactKind::Surface => (f.heel, f.toe_tip),
                    ContactKind::Toe => (f.ball, f.toe_tip),
                    ContactKind::ToeTip => (f.toe_tip, f.toe_tip),
                    ContactKind::Heel => (f.heel, f.heel),
                };
                // x of a point relative to the toe joint (ball) with foot and toe level; exact for the ball and
                // for points on the toe segment whatever the foot's angle.
                let level_x = |pt: usize| {
                    let p = &model.points[pt];
                    if p.body == f.toe {
                        p.local[0]
                    } else {
                        p.local[0] - model.joint_origin[f.toe][0]
                    }
                };
                let x_lo = x_target + level_x(lo_pt) - level_x(rp);
                let x_hi = x_target + level_x(hi_pt) - level_x(rp);
                let h = terrain.height(x_target);
                if (terrain.height(x_lo) - h).abs() > 1e-12 || (terrain.height(x_hi) - h).abs() > 1e-12 {
                    return Err(Error::invalid(
                        file,
                        field,
                        format!(
                            "the {} foot's {} contact [{x_lo:.3}, {x_hi:.3}] m crosses a step edge; place it on one tread",
                            c.side.name(),
                            c.kind.name()
                        ),
                    ));
                }
                if k == 0 {
                    support_height = h;
                }
                let name = |what: &str| format!("{} foot {} {what}", c.side.name(), c.kind.name());
                eqs.push(EqRow {
                    kind: EqKind::PointX(rp),
                    target: x_target,
                    name: name("x"),
                });
                eqs.push(EqRow {
                    kind: EqKind::PointZ(rp),
                    target: h,
                    name: name("height"),
                });
                match c.kind {
                    ContactKind::Surface => {
                        eqs.push(EqRow {
                            kind: EqKind::Pitch(body),
                            target: 0.0,
                            name: name("level"),
                        });
                        if f.has_toe() {
                            eqs.push(EqRow {
                                kind: EqKind::Pitch(f.toe),
                                target: 0.0,
                                name: name("toe level"),
                            });
                        }
                    }
                    ContactKind::Toe => eqs.push(EqRow {
                        kind: EqKind::Pitch(body),
                        target: 0.0,
                        name: name("toe level"),
                    }),
                    _ => {}
                }
                let (a, b) = (x_lo.min(x_hi), x_lo.max(x_hi));
                polygon = Some(match polygon {
                    None => [a, b],
                    Some(p) => [p[0].min(a), p[1].max(b)],
                });
            }
            if contacts.len() == 1 {
                let f = feet[contacts[0].side.other().index()];
                swing_points = vec![f.heel, f.ball, f.toe_tip];
            }
        }
        let zmp_interval = polygon.map(|p| [p[0] + spec.zmp.margin, p[1] - spec.zmp.margin]);
        let task_body = ws.chain.task_body;
        let task_local = ws.chain.task_local;
        let task_frame = ws.chain.task_frame.clone();
        let mut p = PostureProblem {
            model,
            contacts,
            terrain,
            free,
            q_fixed,
            lower,
            upper,
            eqs,
            zmp_interval,
            polygon,
            support_height,
            zmp_mode: spec.zmp.mode,
            com_acc: spec.zmp.com_acceleration,
            swing_points,
            clearance: spec.stance.swing_clearance,
            f_scale: 1.0,
            fd_step: spec.solver.fd_step,
            analytic_gradient: spec.solver.gradient == GradientKind::Analytic,
            grad_q: RefCell::new(vec![0.0; nv]),
            ws: RefCell::new(ws),
            data: RefCell::new(data),
            jac: RefCell::new(DMatrix::zeros(3, nv)),
            q_scratch: RefCell::new(vec![0.0; nv]),
            evaluations: Cell::new(0),
            task_body,
            task_local,
            task_frame,
        };
        // Head task: the desired height defaults to the start's head height once the feet are in place.
        let head_z = match spec.head.height {
            Some(h) => h,
            None => {
                let x0 = p.x_of(q_start);
                let proj = super::project::project(&p, &x0, 1e-12, 50);
                p.head_position(&proj.x)[1]
            }
        };
        let task_pt = p.add_task_point();
        p.eqs.push(EqRow {
            kind: EqKind::PointZ(task_pt),
            target: head_z,
            name: format!("head height ({})", p.task_frame),
        });
        if let Some(hx) = spec.head.x {
            p.eqs.push(EqRow {
                kind: EqKind::PointX(task_pt),
                target: hx,
                name: format!("head x ({})", p.task_frame),
            });
        }
        Ok(p)
    }

    /// Registers the task point as a model point (if it is not one) and returns its index.
    fn add_task_point(&mut self) -> usize {
        if let Some(i) = self
            .model
            .points
            .iter()
            .position(|pt| pt.body == self.task_body && pt.local == self.task_local)
        {
            return i;
        }
        self.model.points.push(crate::model::Point {
            name: self.task_frame.clone(),
            body: self.task_body,
            local: self.task_local,
        });
        self.model.points.len() - 1
    }

    /// Decision vector of a full configuration.
    pub fn x_of(&self, q: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&i| q[i]).collect()
    }

    /// Full configuration of a decision vector.
    pub fn q_of(&self, x: &[f64]) -> Vec<f64> {
        let mut q = self.q_fixed.clone();
        for (k, &i) in self.free.iter().enumerate() {
            q[i] = x[k];
        }
        q
    }

    fn fill_q(&self, x: &[f64]) -> std::cell::RefMut<'_, Vec<f64>> {
        let mut q = self.q_scratch.borrow_mut();
        q.copy_from_slice(&self.q_fixed);
        for (k, &i) in self.free.iter().enumerate() {
            q[i] = x[k];
        }
        q
    }

    /// DRMSI at a decision vector (raw, unscaled). NaN if the evaluation fails numerically.
    pub fn drmsi(&self, x: &[f64]) -> f64 {
        self.evaluations.set(self.evaluations.get() + 1);
        let q = self.fill_q(x);
        self.ws.borrow_mut().evaluate(&self.model, &q).unwrap_or(f64::NAN)
    }

    /// Head-tip (task point) world position.
    pub fn head_position(&self, x: &[f64]) -> [f64; 2] {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        d.body_point(self.task_body, self.task_local)
    }

    /// Desired head height.
    pub fn head_target(&self) -> f64 {
        self.eqs
            .iter()
            .rev()
            .find(|e| e.name.starts_with("head height"))
            .map(|e| e.target)
            .unwrap_or(f64::NAN)
    }

    /// CoM and ZMP x (ZMP per the mode) at a decision vector.
    pub fn com_zmp(&self, x: &[f64]) -> ([f64; 2], f64) {
        let q = self.fill_q(x);
        let mut d = self.data.borrow_mut();
        kinematics::forward_kinematics(&self.model, &mut d, &q);
        let c = com::center_of_mass(&self.model, &d);
        (c, self.zmp_of(c))
    }

    fn zmp_of(&self, c: [f64; 2]) -> f64 {
        match self.zmp_mode {
            ZmpMode::Static => c[0],
            ZmpMode::ComAcceleration => {
                let g = self.model.gravity;
                c[0] - (c[1] - self.support_height) * self.com_acc[0] / (g + self.com_acc[1])
            }
        }
    }

    /// Signed distance of the ZMP to the nearest edge of the full support polygon (positive inside), m.
    pub fn zmp_margin(&self, x: &[f64]) -> Option<f64> {
        let (_, z) = self.com_zmp(x);
        self.polygon.map(|p| (z - p[0]).min(p[1] - z))
    }

    /// Names of the equality constraints.
    pub fn eq_names(&self) -> Vec<String> {
        self.eqs.iter().map(|e| e.name.clone()).collect()
    }
}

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
                EqKind::PointX(p) => d.point_position(&self.model, p)[0],
                EqKind::PointZ(p) => d.point_position(&self.model, p)[1],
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
                EqKind::PointX(p) => (0, self.model.points[p].body, self.model.points[p].local),
                EqKind::PointZ(p) => (1, self.model.points[p].body, self.model.points[p].local),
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

/// The nominal configuration of a problem: the file's posture placed with its support foot at
/// `optimize.stance.support_x` on the terrain.
pub fn nominal_q(pb: &Problem) -> Vec<f64> {
    let model = &pb.model;
    let mut q = pb.spec.posture.to_q(model);
    if model.floating_base && pb.spec.posture.base.is_none() {
        place_on_ground(model, &mut q, pb.spec.posture.contacts.first());
        let x = pb.spec.optimize.stance.support_x;
        q[0] += x;
        q[1] += pb.spec.terrain.height(x);
    }
    q
}
