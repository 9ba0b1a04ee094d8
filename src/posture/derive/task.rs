//! The prioritised Levenberg–Marquardt of one derivation start: tasks, residuals, the active set on the
//! bounds and the backtracking step.

use super::{bounds, DeriveTargets, ROWS, TOLERANCE};
use crate::dynamics::contact::Contact;
use crate::dynamics::{com, jacobian, kinematics, Data};
use crate::model::Model;
use nalgebra::{DMatrix, DVector};

/// The tasks of one derivation (world frame). Hard rows: 0–2 support ankle x, z and foot pitch, 3–5 the other
/// ankle, 6 CoM x over the support's middle; soft rows: 7 hip-joint height, 8 waist pitch.
pub(super) struct Task<'a> {
    model: &'a Model,
    side: [usize; 2],
    targets: [[f64; 3]; 2],
    double: bool,
    hip: usize,
    hip_z: f64,
    free: Vec<usize>,
}

impl<'a> Task<'a> {
    pub(super) fn new(
        model: &'a Model,
        chains: &[Vec<usize>; 2],
        support: &Contact,
        n_contacts: usize,
        t: &DeriveTargets,
        leg: f64,
        q: &[f64],
    ) -> Self {
        let feet = model.feet.expect("feet");
        let s = support.side.index();
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, q);
        let a0 = d.origin[feet[s].foot];
        let sole0 = d.point_position(model, feet[s].ball)[1];
        let lift = if n_contacts == 2 { 0.0 } else { t.lift };
        Task {
            model,
            side: [s, 1 - s],
            targets: [[a0[0], a0[1], 0.0], [a0[0] + t.stance, a0[1] + lift, 0.0]],
            double: n_contacts == 2,
            hip: chains[0][0],
            hip_z: sole0 + t.waist_ratio * leg,
            free: (0..model.nv)
                .filter(|&i| !model.actuated[i] || chains.iter().any(|c| c.contains(&i)))
                .collect(),
        }
    }

    /// The task residuals `r` and their Jacobian `j` (all dofs) at the kinematics in `d`.
    fn residuals(&self, d: &mut Data, r: &mut DVector<f64>, j: &mut DMatrix<f64>, jc: &mut DMatrix<f64>) {
        let (model, feet) = (self.model, self.model.feet.expect("feet"));
        for (k, &side) in self.side.iter().enumerate() {
            let (b, tg, row) = (feet[side].foot, self.targets[k], 3 * k);
            r[row] = d.origin[b][0] - tg[0];
            r[row + 1] = d.origin[b][1] - tg[1];
            r[row + 2] = d.angle[b] - tg[2];
            jacobian::point_jacobian(model, d, b, [0.0, 0.0], true, row, j);
        }
        let centre = |d: &Data, side: usize| {
            let f = feet[side];
            0.5 * (d.point_position(model, f.heel)[0] + d.point_position(model, f.toe_tip)[0])
        };
        let [s, o] = self.side;
        let support_x = if self.double {
            0.5 * (centre(d, s) + centre(d, o))
        } else {
            centre(d, s)
        };
        r[6] = com::center_of_mass(model, d)[0] - support_x;
        com::com_jacobian(model, d, jc);
        let (p, local) = (model.parent[self.hip], model.joint_origin[self.hip]);
        r[7] = d.body_point(p, local)[1] - self.hip_z;
        r[8] = d.angle[p];
        // Rows 6–8: the hip point's (x, z, pitch of the waist body carrying it), then row 6 replaced by the CoM's.
        jacobian::point_jacobian(model, d, p, local, true, 6, j);
        for c in 0..model.nv {
            j[(6, c)] = jc[(0, c)];
        }
    }

    /// Prioritised Levenberg–Marquardt from `q`: the hard rows by a damped least-squares step, the soft rows in
    /// their null space; a joint pushed past its bounds is clamped and held there (an active set). A step that
    /// raises the hard residual's norm is halved (up to [`BACKTRACKS`] times; the soft rows may then move only
    /// while the hard ones stay met), so that a far start descends instead of wandering. Returns the largest hard
    /// residual and the soft residual |Δz_hip| + |waist pitch| (m + rad) at the end.
    pub(super) fn run(&self, d: &mut Data, q: &mut [f64]) -> (f64, f64) {
        let model = self.model;
        let mut at = Eval::new(model);
        let mut trial = Eval::new(model);
        let mut qt = q.to_vec();
        self.eval(d, q, &mut at);
        for _ in 0..ITERATIONS {
            if at.hard < TOLERANCE && at.soft < TOLERANCE {
                break;
            }
            let Some((free, steps)) = self.active_step(&at.j, &at.r, q, at.hard) else {
                break;
            };
            let mut accepted = false;
            // The prioritised step first; when every halving of it raises the hard residual, the hard step alone.
            'steps: for mut dq in steps {
                // Short steps (at most MAX_STEP rad or m), so that a far start does not slam joints into limits.
                let big = dq.amax();
                if big > MAX_STEP {
                    dq *= MAX_STEP / big;
                }
                for _ in 0..BACKTRACKS {
                    qt.copy_from_slice(q);
                    for (k, &i) in free.iter().enumerate() {
                        qt[i] += dq[k];
                        let (lo, hi) = bounds(model, i);
                        qt[i] = qt[i].clamp(lo, hi);
                    }
                    self.eval(d, &qt, &mut trial);
                    if trial.norm <= at.norm || trial.hard < 0.5 * TOLERANCE {
                        accepted = true;
                        break 'steps;
                    }
                    dq *= 0.5;
                }
            }
            if !accepted {
                break;
            }
            q.copy_from_slice(&qt);
            std::mem::swap(&mut at, &mut trial);
        }
        (at.hard, at.soft)
    }

    /// Evaluates the tasks at `q` into `e` (kinematics in `d`).
    fn eval(&self, d: &mut Data, q: &[f64], e: &mut Eval) {
        kinematics::forward_kinematics(self.model, d, q);
        self.residuals(d, &mut e.r, &mut e.j, &mut e.jc);
        e.hard = e.r.rows(0, HARD).amax();
        e.norm = e.r.rows(0, HARD).norm();
        e.soft = e.r[7].abs() + e.r[8].abs();
    }

    /// The step on the joints free to move: a joint at a bound that the step would push further out is held
    /// for this step and the step recomputed without it (an active set, rebuilt every iteration).
    fn active_step(
        &self,
        j: &DMatrix<f64>,
        r: &DVector<f64>,
        q: &[f64],
        hard: f64,
    ) -> Option<(Vec<usize>, [DVector<f64>; 2])> {
        let mut free = self.free.clone();
        loop {
            let steps = prioritised_step(j, r, &free, hard)?;
            let dq = &steps[0];
            let held: Vec<usize> = free
                .iter()
                .enumerate()
                .filter(|&(k, &i)| {
                    let (lo, hi) = bounds(self.model, i);
                    (q[i] <= lo && dq[k] < 0.0) || (q[i] >= hi && dq[k] > 0.0)
                })
                .map(|(_, &i)| i)
                .collect();
            if held.is_empty() {
                return Some((free, steps));
            }
            free.retain(|i| !held.contains(i));
        }
    }
}

/// The tasks at one configuration: residuals, their Jacobian (and the CoM Jacobian's workspace), the largest
/// and the norm of the hard residuals, and the soft residual.
struct Eval {
    r: DVector<f64>,
    j: DMatrix<f64>,
    jc: DMatrix<f64>,
    hard: f64,
    norm: f64,
    soft: f64,
}

impl Eval {
    fn new(model: &Model) -> Self {
        Eval {
            r: DVector::zeros(ROWS),
            j: DMatrix::zeros(ROWS, model.nv),
            jc: DMatrix::zeros(2, model.nv),
            hard: f64::INFINITY,
            norm: f64::INFINITY,
            soft: f64::INFINITY,
        }
    }
}

/// Halvings of a step that raises the hard residual before the derivation stops at a local minimum.
const BACKTRACKS: usize = 12;
/// Rows of a derivation that must be met (both feet, CoM).
const HARD: usize = 7;
/// Largest change of one coordinate in one iteration, rad or m.
const MAX_STEP: f64 = 0.1;
/// Iterations of one derivation start.
const ITERATIONS: usize = 600;

/// One prioritised step on the `free` columns: Δ₁ = −J_hᵀ(J_hJ_hᵀ + λI)⁻¹ r_h (λ grows with the residual), then
/// the soft rows through B = J_s N (N the hard rows' damped null-space projector): Δ₂ = Bᵀ(BBᵀ + μI)⁻¹(−r_s −
/// J_s Δ₁). Returns [Δ₁ + Δ₂, Δ₁] (the second a descent direction of |r_h|² alone); `None` when a factorisation
/// fails.
fn prioritised_step(j: &DMatrix<f64>, r: &DVector<f64>, free: &[usize], hard: f64) -> Option<[DVector<f64>; 2]> {
    let n = free.len();
    let jh = DMatrix::from_fn(HARD, n, |a, b| j[(a, free[b])]);
    let js = DMatrix::from_fn(ROWS - HARD, n, |a, b| j[(HARD + a, free[b])]);
    let (rh, rs) = (r.rows(0, HARD).into_owned(), r.rows(HARD, ROWS - HARD).into_owned());
    let mut a = &jh * jh.transpose();
    for k in 0..HARD {
        a[(k, k)] += 1e-12 + 1e-3 * hard * hard;
    }
    let ca = a.cholesky()?;
    let dq1 = -(jh.transpose() * ca.solve(&rh));
    let nproj = DMatrix::identity(n, n) - jh.transpose() * ca.solve(&jh);
    let b = &js * &nproj;
    let mut c = &b * b.transpose();
    for k in 0..ROWS - HARD {
        c[(k, k)] += 1e-6;
    }
    let dq2 = b.transpose() * c.cholesky()?.solve(&(-rs - &js * &dq1));
    let full = &dq1 + dq2;
    Some([full, dq1])
}
