//! The squat direction of the `visual_lifting` mode: a joint stiffness on each loaded leg that is soft only along
//! the one leg motion that lowers the waist (and with it the trunk, the head and the swing leg) straight down.
//!
//! For leg s (its three actuated joints hip, knee, ankle, foot fixed) the **squat direction** n_s ∈ R³ is the
//! solution of J_w n = (0, 1, 0), J_w the Jacobian of the waist (x, z, pitch) with the foot fixed: the motion
//! that raises the waist by 1 m keeping its x and pitch (the trunk and neck joints are not in n, so the trunk
//! pitch and the head x stay too and the head rises by exactly 1 m: J_hz·n = 1). With K_s = diag(kp) of the
//! leg's group gains, u = K_s n, c = nᵀu, the leg stiffness is
//!
//! `K = K_s − (1 − α) u uᵀ / c`  (so K n = α K_s n; every K_s-orthogonal direction keeps K_s),
//!
//! α ∈ (0, 1] chosen at every control step so that the head's vertical stiffness of the joint PD over the support
//! chain, k_PD,z = 1/C_zz, C = J_h K⁻¹ J_hᵀ = C_s + (1 − α)/(α c) (Sherman–Morrison, C_s the diagonal chain's
//! compliance), equals the servo stiffness k_s (`control.servo_frequency`). The damping is treated alike with D_s = diag(kd), √α (the
//! damping ratio along n is kept). The plant integrates the diagonal K_s, D_s implicitly; the rank-one
//! softening is applied here as an explicit torque, blended by the leg's load share a_s:
//!
//! `τ_soft = −a_s (1 − α) u (uᵀ(q_ref − q))/c − a_s (1 − √α) u_d (u_dᵀ(q̇_ref − q̇))/c_d`.
//!
//! **Feed-forward as a leg spring's preload**: the plan's torques (less the design lifting force, taken out by
//! [`super::controller`]) carry the leg's share of the weight, so the leg deflects along n only by what the plan
//! does not predict (walking dynamics, the lifting's change with the gain). Along n the feed-forward acts as a
//! constant vertical force, the plan's f = n_planᵀ τ_ff (n_plan the squat direction at the planned
//! configuration), not as constant joint torques: `τ_ff ← τ_ff + a_s (f − nᵀτ_ff) u / c`. Constant torques
//! push harder as the leg straightens (the knee's lever arm shrinks): a negative vertical stiffness of order
//! W cos(θ/2) / (2 l sin²(θ/2)), 4 kN/m at the optimal posture's knee, more than k_s + k_z, which made the
//! optimal walks creep upward at k_z = 1100 (2 cm over 8 steps) before this preload.
//!
//! **Swing leg** ([`Squat::swing_references`]): its references are re-solved at every step by Newton on the
//! leg's forward kinematics, from the robot's actual base pose, so that the swing foot is at the plan's pose in
//! the world: it keeps its clearance whatever the head and waist do and lands on its planned foothold (landing
//! errors ≤ 0.5 mm on the bundled problems; a stride relative to the support foot instead let them grow).
//!
//! **Double support**: each loaded leg is made soft to the target times its planned load weight w_s (α solved
//! per leg), so the legs in parallel give k_PD,z ≈ the target throughout the gait instead of twice it: the
//! vertical stiffness no longer jumps at each liftoff, which cut the walks' vertical oscillation and their
//! dt-vs-dt/2 noise.

use crate::dynamics::{kinematics, Data, Force};
use crate::model::{Model, NONE};
use crate::posture::{BASE_PITCH, BASE_X, WAIST_HEIGHT};

/// Newton iterations of [`Squat::swing_references`] (quadratic convergence: 3 reach 1e-12 m at a 10 cm sag).
const SWING_IK_ITERATIONS: usize = 4;

/// Per-leg state of the squat softening (allocation-free: fixed-size arrays).
#[derive(Clone, Debug, Default)]
pub struct Squat {
    /// The three leg joints of each foot (ankle, knee, hip order: the foot's chain up to the base).
    pub joints: [[usize; 3]; 2],
    /// Whether the model has two three-joint legs (otherwise the mode cannot be used).
    pub valid: bool,
    /// Target k_PD,z, N/m.
    pub target: f64,
    /// k_PD,z of the last control step, N/m: Σ over the legs of load share × the leg chain's stiffness at the
    /// head (NaN before any call).
    pub k_pd: f64,
    /// α of each leg at the last call.
    pub alpha: [f64; 2],
    /// Squat direction of each leg at the last call, rad per metre of waist rise.
    pub n: [[f64; 3]; 2],
    /// Each foot's dofs from the root down to the foot (root first, for the chain kinematics).
    pub chain: [Vec<usize>; 2],
}

/// `sign` × the (x, z, pitch) rates of world point `p` per unit rate of the three joints `js` (rows x, z,
/// pitch; the kinematics in `data`).
fn point_jacobian(data: &Data, js: [usize; 3], p: [f64; 2], sign: f64) -> [[f64; 3]; 3] {
    let f = [
        Force::at_point(p, [1.0, 0.0]),
        Force::at_point(p, [0.0, 1.0]),
        Force::new(1.0, 0.0, 0.0),
    ];
    let mut jac = [[0.0; 3]; 3];
    for (c, &j) in js.iter().enumerate() {
        for (row, fr) in jac.iter_mut().zip(&f) {
            row[c] = sign * data.s[j].dot(*fr);
        }
    }
    jac
}

fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if !d.is_finite() || d.abs() < 1e-12 {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut m = a;
        for r in 0..3 {
            m[r][k] = b[r];
        }
        *xk = det(m) / d;
    }
    Some(x)
}

impl Squat {
    /// The squat geometry of `model` with the effective vertical head stiffness target `target`, N/m (the joint
    /// PD's k_PD,z at the head along the squat direction).
    pub fn new(model: &Model, target: f64) -> Squat {
        let mut s = Squat {
            target,
            k_pd: f64::NAN,
            alpha: [1.0; 2],
            ..Squat::default()
        };
        let Some(feet) = model.feet else {
            return s;
        };
        s.valid = true;
        for side in 0..2 {
            let mut chain = kinematics::chain_to_root(model, feet[side].foot);
            let legs: Vec<usize> = chain.iter().copied().filter(|&j| model.actuated[j]).collect();
            if let [ankle, knee, hip] = legs[..] {
                s.joints[side] = [ankle, knee, hip];
            } else {
                s.valid = false;
            }
            chain.reverse();
            s.chain[side] = chain;
        }
        s
    }

    /// The swing-leg references of leg `side` with load share `a` (the other foot is the support). Its three
    /// joint references in `q_ref` (the plan's, nv) are blended, by 1 − a, towards those that put the foot at
    /// the plan's pose (x, z, pitch) in the world, reached from the actual base pose (x, z, pitch of `q`): the
    /// swing foot keeps its planned clearance however far the robot has risen, sagged or pitched, and lands on
    /// its planned foothold, so landing errors do not accumulate from step to step. Solved by Newton on the
    /// leg's forward kinematics. `fk`, `qs`: scratch (a [`Data`] and nv values).
    #[allow(clippy::too_many_arguments)]
    pub fn swing_references(
        &self,
        model: &Model,
        fk: &mut Data,
        qs: &mut [f64],
        side: usize,
        a: f64,
        q: &[f64],
        q_ref: &mut [f64],
    ) {
        let Some(feet) = model.feet else {
            return;
        };
        if !self.valid || a >= 1.0 {
            return;
        }
        let (js, foot) = (self.joints[side], feet[side].foot);
        qs.copy_from_slice(q_ref);
        kinematics::forward_kinematics_chain(model, fk, qs, &self.chain[side]);
        let (target, target_angle) = (fk.origin[foot], fk.angle[foot]);
        for k in [BASE_X, WAIST_HEIGHT, BASE_PITCH] {
            qs[k] = q[k];
        }
        for _ in 0..SWING_IK_ITERATIONS {
            kinematics::forward_kinematics_chain(model, fk, qs, &self.chain[side]);
            let p = fk.origin[foot];
            let r = [target[0] - p[0], target[1] - p[1], target_angle - fk.angle[foot]];
            if r.iter().all(|e| e.abs() < 1e-12) {
                break;
            }
            let Some(d) = solve3(point_jacobian(fk, js, p, 1.0), r) else {
                return;
            };
            for k in 0..3 {
                qs[js[k]] += d[k];
            }
        }
        for &j in &js {
            q_ref[j] = a * q_ref[j] + (1.0 - a) * qs[j];
        }
    }

    /// The squat direction of leg `side` at the planned configuration `q_ref` (its kinematics into the scratch
    /// `plan`: a [`Data`] and nv values), for the leg's vertical load as the plan has it.
    fn planned_direction(
        &self,
        model: &Model,
        plan: (&mut Data, &mut [f64]),
        q_ref: &[f64],
        side: usize,
        waist: usize,
    ) -> Option<[f64; 3]> {
        let (fk, qs) = plan;
        qs.copy_from_slice(q_ref);
        kinematics::forward_kinematics_chain(model, fk, qs, &self.chain[side]);
        solve3(
            point_jacobian(fk, self.joints[side], fk.origin[waist], -1.0),
            [0.0, 1.0, 0.0],
        )
    }

    /// Applies the softening for leg `side` with load share `a` (see the module doc): reads `q_ref`, adds the
    /// softening torque to `tau_soft` (nv) and adds the leg's share a·k_leg to `k_pd` (the caller zeroes it). `kp`, `kd`: the
    /// stiff group gains; `q`: the configuration whose kinematics are in `data`; `w`: the leg's planned load weight.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        model: &Model,
        data: &Data,
        side: usize,
        a: f64,
        kp: &[f64],
        kd: &[f64],
        q: &[f64],
        w: f64,
        q_ref: &[f64],
        v_ref: &[f64],
        plan: (&mut Data, &mut [f64]),
        tau_ff: &mut [f64],
        tau_soft: &mut [f64],
    ) {
        if !self.valid {
            return;
        }
        let js = self.joints[side];
        let waist = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(0);
        let pw = data.origin[waist];
        // With the foot fixed, a leg joint moves the waist the opposite way to the foot.
        let jw = point_jacobian(data, js, pw, -1.0);
        let Some(n) = solve3(jw, [0.0, 1.0, 0.0]) else {
            return;
        };
        self.n[side] = n;
        let n_plan = self.planned_direction(model, plan, q_ref, side, waist).unwrap_or(n);
        let u: [f64; 3] = std::array::from_fn(|k| kp[js[k]] * n[k]);
        let ud: [f64; 3] = std::array::from_fn(|k| kd[js[k]] * n[k]);
        let c: f64 = (0..3).map(|k| n[k] * u[k]).sum();
        let cd: f64 = (0..3).map(|k| n[k] * ud[k]).sum();
        if c <= 0.0 {
            return;
        }
        // Compliance of the diagonal chain (this leg, trunk, neck) at the head.
        let mut cs = 0.0;
        if let Some((head_body, head_point)) = model.head {
            let fh = Force::at_point(data.point_position(model, head_point), [0.0, 1.0]);
            let mut j = head_body;
            while j != NONE {
                if model.actuated[j] && kp[j] > 0.0 {
                    cs += data.s[j].dot(fh).powi(2) / kp[j];
                }
                j = model.parent[j];
            }
            for &j in &js {
                if kp[j] > 0.0 {
                    cs += data.s[j].dot(fh).powi(2) / kp[j];
                }
            }
        }
        let target = self.target * w;
        let r = c * (1.0 / target - cs);
        let alpha = if r > 0.0 { 1.0 / (1.0 + r) } else { 1.0 };
        self.alpha[side] = alpha;
        self.k_pd += a / (cs + (1.0 - alpha) / (alpha * c));
        let parent_w = |j: usize| {
            let p = model.parent[j];
            if p == NONE {
                0.0
            } else {
                data.v[p].w
            }
        };
        let (mut e, mut ed, mut f_now, mut f_plan) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..3 {
            let j = js[k];
            let qd = (data.v[j].w - parent_w(j)) / data.s[j].w;
            e += u[k] * (q_ref[j] - q[j]);
            ed += ud[k] * (v_ref[j] - qd);
            f_now += n[k] * tau_ff[j];
            f_plan += n_plan[k] * tau_ff[j];
        }
        let (s, sd) = (a * (1.0 - alpha), a * (1.0 - alpha.sqrt()));
        for k in 0..3 {
            let j = js[k];
            // A leg spring's preload: the feed-forward's vertical force held at the plan's, not its torques
            // (fixed torques push harder as the leg straightens: a negative stiffness of the order of k_s).
            tau_ff[j] += a * (f_plan - f_now) / c * u[k];
            tau_soft[j] -= s * u[k] * e / c;
            if cd > 0.0 {
                tau_soft[j] -= sd * ud[k] * ed / cd;
            }
        }
    }
}
