//! Whole-body inverse kinematics on the floating-base model.
//!
//! Variables: the base (x, z, pitch), the leg joints, the trunk joints and the neck; the toes and arms are held
//! at the posture's values. Tasks (world frame), solved exactly:
//!
//! | rows   | task |
//! |--------|------|
//! | 0–2    | right ankle (foot-frame origin) x, z and foot pitch (a swing foot's pitch soft, see `pitch_weight`) |
//! | 3–5    | left ankle x, z and foot pitch |
//! | 6      | whole-body CoM x (from preview control) |
//! | 7–8    | waist height z and waist pitch (the posture's, above the ground level) |
//! | 9–     | trunk and neck joints at the posture's angles |
//!
//! That is 13 equations for the 13 variables of the default humanoid (a square, well-conditioned system away
//! from a straight knee). The head task is implied: with the waist height, waist pitch and trunk/neck angles
//! of the posture, the head tip sits exactly at the posture's head height above the ground (the IK reports that
//! residual too). Solving the head height as a separate task would be singular whenever the trunk is straight
//! (the head is then at the top of its reach). The head's x follows from the CoM task; the
//! desired head position of visual lifting is the head position of the IK solution.
//!
//! Method: Gauss–Newton with Levenberg–Marquardt damping, `Δq = Jᵀ(JJᵀ + λI)⁻¹(−r)`; actuated joints are clamped
//! to their limits after every step.

use super::IkSpec;
use crate::dynamics::{com, jacobian, kinematics, Data};
use crate::model::{joint_groups, JointGroup, Model};
use nalgebra::{DMatrix, DVector};

/// Task targets (world frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkTargets {
    /// Ankle x, z and foot pitch of the right and left feet.
    pub feet: [[f64; 3]; 2],
    /// CoM x, m.
    pub com_x: f64,
    /// Waist (base origin) height, m.
    pub waist_z: f64,
    /// Waist pitch, rad.
    pub waist_pitch: f64,
    /// Head-tip height expected (checked, not solved).
    pub head_z: f64,
    /// Weight of each foot's pitch row: 1 holds the pitch exactly; a swing foot in the air gets
    /// [`SWING_PITCH_WEIGHT`], so its pitch gives way when its ankle reaches a limit (its sole need not be level
    /// in flight, and the exact tasks stay exact).
    pub pitch_weight: [f64; 2],
}

/// Pitch-row weight of a swing foot in the air (see [`IkTargets::pitch_weight`]).
pub const SWING_PITCH_WEIGHT: f64 = 0.05;

/// Outcome of one solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkResult {
    /// Gauss–Newton iterations used.
    pub iterations: usize,
    /// Largest task residual at the end, m or rad.
    pub residual: f64,
    /// Head-tip height minus its expected value, m.
    pub head_residual: f64,
    /// Head-tip position of the solution, m.
    pub head: [f64; 2],
    /// The joint (q index) the last iteration pushed furthest past a limit, and whether it was the upper one;
    /// `None` when no joint ended at a limit.
    pub limit_joint: Option<(usize, bool)>,
}

impl IkResult {
    /// Some joint ended at a limit.
    pub fn at_limit(&self) -> bool {
        self.limit_joint.is_some()
    }
}

/// IK workspace.
#[derive(Clone, Debug)]
pub struct Ik {
    /// The IK settings (`gait.ik`).
    pub spec: IkSpec,
    /// Posture values (q order) for the held and posture-task joints.
    pub q_post: Vec<f64>,
    /// Free variables (dof indices).
    pub free: Vec<usize>,
    /// Joints held at the posture by a task row (trunk and neck), dof indices.
    posture_joints: Vec<usize>,
    data: Data,
    jfull: DMatrix<f64>,
    jcom: DMatrix<f64>,
    jw: DMatrix<f64>,
    feet: [usize; 2],
    waist: usize,
    head: usize,
}

/// Rows before the posture-joint rows.
const FIXED_ROWS: usize = 9;

impl Ik {
    /// Needs a floating-base model with feet and a head (validated by the caller).
    pub fn new(model: &Model, spec: &IkSpec, q_post: &[f64]) -> Ik {
        let groups = joint_groups(model);
        let free: Vec<usize> = (0..model.nv)
            .filter(|&i| {
                matches!(
                    groups[i],
                    JointGroup::Base | JointGroup::Leg | JointGroup::Trunk | JointGroup::Neck
                )
            })
            .collect();
        let posture_joints: Vec<usize> = (0..model.nv)
            .filter(|&i| matches!(groups[i], JointGroup::Trunk | JointGroup::Neck))
            .collect();
        let feet = model.feet.expect("IK needs feet");
        let head = model.head.expect("IK needs a head");
        // The base body: the last base dof (base_pitch) moves the root body.
        let waist = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(0);
        let rows = FIXED_ROWS + posture_joints.len();
        Ik {
            spec: spec.clone(),
            q_post: q_post.to_vec(),
            free,
            posture_joints,
            data: Data::new(model),
            jfull: DMatrix::zeros(rows, model.nv),
            jcom: DMatrix::zeros(2, model.nv),
            jw: DMatrix::zeros(3, model.nv),
            feet: [feet[0].foot, feet[1].foot],
            waist,
            head: head.1,
        }
    }

    /// Number of task rows.
    pub fn rows(&self) -> usize {
        self.jfull.nrows()
    }

    /// Task residual r = current − target (rows as in the module table) and the full Jacobian, at `q`.
    fn residual(&mut self, model: &Model, q: &[f64], t: &IkTargets, r: &mut [f64]) {
        let d = &mut self.data;
        kinematics::forward_kinematics(model, d, q);
        for s in 0..2 {
            let b = self.feet[s];
            let o = d.origin[b];
            r[3 * s] = o[0] - t.feet[s][0];
            r[3 * s + 1] = o[1] - t.feet[s][1];
            r[3 * s + 2] = d.angle[b] - t.feet[s][2];
            jacobian::point_jacobian(model, d, b, [0.0, 0.0], true, 3 * s, &mut self.jfull);
            r[3 * s + 2] *= t.pitch_weight[s];
            for c in 0..model.nv {
                self.jfull[(3 * s + 2, c)] *= t.pitch_weight[s];
            }
        }
        let c = com::center_of_mass(model, d);
        r[6] = c[0] - t.com_x;
        com::com_jacobian(model, d, &mut self.jcom);
        let w = self.waist;
        r[7] = d.origin[w][1] - t.waist_z;
        r[8] = d.angle[w] - t.waist_pitch;
        jacobian::point_jacobian(model, d, w, [0.0, 0.0], true, 0, &mut self.jw);
        for j in 0..model.nv {
            self.jfull[(6, j)] = self.jcom[(0, j)];
            self.jfull[(7, j)] = self.jw[(1, j)];
            self.jfull[(8, j)] = self.jw[(2, j)];
        }
        for (k, &i) in self.posture_joints.iter().enumerate() {
            let row = FIXED_ROWS + k;
            r[row] = q[i] - self.q_post[i];
            self.jfull.row_mut(row).fill(0.0);
            self.jfull[(row, i)] = 1.0;
        }
    }

    /// Solves in place from the initial guess `q` (held joints are set to the posture first).
    pub fn solve(&mut self, model: &Model, targets: &IkTargets, q: &mut [f64]) -> IkResult {
        for i in 0..model.nv {
            if !self.free.contains(&i) {
                q[i] = self.q_post[i];
            }
        }
        let nf = self.free.len();
        let rows = self.rows();
        let mut r = vec![0.0; rows];
        let mut iterations = 0;
        let mut limit_joint = None;
        for it in 0..self.spec.max_iterations {
            self.residual(model, q, targets, &mut r);
            let res = r.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            iterations = it;
            if res < self.spec.tolerance {
                break;
            }
            let j = DMatrix::from_fn(rows, nf, |a, b| self.jfull[(a, self.free[b])]);
            let mut jjt = &j * j.transpose();
            for k in 0..rows {
                jjt[(k, k)] += self.spec.damping;
            }
            let Some(ch) = jjt.cholesky() else {
                break;
            };
            let rv = DVector::from_column_slice(&r);
            let dq = -(j.transpose() * ch.solve(&rv));
            limit_joint = None;
            let mut overshoot = 0.0;
            for (k, &i) in self.free.iter().enumerate() {
                q[i] += dq[k];
                if model.actuated[i] {
                    let past = (model.lower[i] - q[i]).max(q[i] - model.upper[i]);
                    if past > 0.0 {
                        if past > overshoot {
                            overshoot = past;
                            limit_joint = Some((i, q[i] > model.upper[i]));
                        }
                        q[i] = q[i].clamp(model.lower[i], model.upper[i]);
                    }
                }
            }
            iterations = it + 1;
        }
        self.residual(model, q, targets, &mut r);
        let head = self.data.point_position(model, self.head);
        // The exact tasks: every row but a soft (down-weighted) foot-pitch row.
        let residual = r
            .iter()
            .enumerate()
            .filter(|&(k, _)| k >= 6 || k % 3 != 2 || targets.pitch_weight[k / 3] == 1.0)
            .fold(0.0_f64, |m, (_, x)| m.max(x.abs()));
        IkResult {
            iterations,
            residual,
            head_residual: head[1] - targets.head_z,
            head,
            limit_joint,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::posture::PostureSpec;

    /// The task Jacobian equals central differences of the task residual.
    #[test]
    fn task_jacobian_matches_finite_differences() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/problems/even.json")).unwrap();
        let file: serde_json::Value = serde_json::from_str(&text).unwrap();
        let posture: PostureSpec = serde_json::from_value(file["posture"].clone()).unwrap();
        let model = Model::load(crate::model::DEFAULT_MODEL_NAME).unwrap();
        let m = &model;
        let q0 = posture.to_q(m);
        let mut ik = Ik::new(m, &IkSpec::default(), &q0);
        let t = IkTargets {
            feet: [[0.0; 3]; 2],
            com_x: 0.0,
            waist_z: 0.0,
            waist_pitch: 0.0,
            head_z: 0.0,
            pitch_weight: [1.0; 2],
        };
        let rows = ik.rows();
        let mut r = vec![0.0; rows];
        let mut q = q0.clone();
        for (i, x) in q.iter_mut().enumerate() {
            *x += 0.05 * ((i as f64) * 1.3).sin();
        }
        ik.residual(m, &q, &t, &mut r);
        let j = ik.jfull.clone();
        for c in 0..m.nv {
            let h = 1e-6;
            let (mut rp, mut rm) = (vec![0.0; rows], vec![0.0; rows]);
            let mut qp = q.clone();
            qp[c] += h;
            ik.residual(m, &qp, &t, &mut rp);
            qp[c] -= 2.0 * h;
            ik.residual(m, &qp, &t, &mut rm);
            for row in 0..rows {
                let fd = (rp[row] - rm[row]) / (2.0 * h);
                assert!(
                    (fd - j[(row, c)]).abs() < 1e-6,
                    "row {row} col {c}: fd {fd} vs J {}",
                    j[(row, c)]
                );
            }
        }
    }
}
