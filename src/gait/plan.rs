//! The gait plan: timeline, footsteps, ZMP reference, CoM by preview control, swing trajectories, and the joint
//! references from whole-body IK, sampled every `gait.preview.sample_time`.
//!
//! Heights follow the terrain through a *ground level* g(t): the level L_k = the lower of the two feet's
//! treads in the double support of step k, and a smooth (quintic) transition between L_{k−1} and L_k in the
//! single support of step k: over its whole duration going down (the waist lowers before the swing foot reaches
//! down), over its first half going up (a higher waist lets the swing leg lift with less knee flexion). The waist height, waist pitch, head height (above g), the head's x offset
//! from the CoM, the CoM height of the cart-table model and the trunk, neck, arm and toe angles are the chosen
//! posture's.

use super::footsteps::{self, FootGeometry, Footstep};
use super::ik::{Ik, IkTargets};
use super::preview::PreviewController;
use super::swing::{smoothstep, Swing};
use super::GaitSpec;
use crate::dynamics::contact::Side;
use crate::dynamics::contact_consistent::contact_consistent;
use crate::dynamics::{com, kinematics, zmp, Data};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::problem::PostureSpec;
use crate::terrain::TerrainGeometry;
use crate::terrain::TerrainSpec;

/// Gait phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Initial or final stand (double support, no step).
    Stand,
    Single,
    Double,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Stand => "stand",
            Phase::Single => "single",
            Phase::Double => "double",
        }
    }
}

/// What the gait takes from the posture (heights relative to the posture's ground: its support contact point).
#[derive(Clone, Debug, PartialEq)]
pub struct PostureRef {
    /// The posture's configuration (q order).
    pub q: Vec<f64>,
    /// Waist (base body origin) height above the ground, m.
    pub waist_height: f64,
    /// Waist pitch, rad.
    pub waist_pitch: f64,
    /// Head-tip height above the ground, m.
    pub head_height: f64,
    /// Head-tip x minus CoM x, m.
    pub head_dx: f64,
    /// CoM height above the ground (the cart-table z_c), m.
    pub com_height: f64,
}

impl PostureRef {
    /// Needs a floating-base model with feet and a head; the posture validated against it.
    pub fn new(model: &Model, posture: &PostureSpec) -> Self {
        let q = posture.to_q(model);
        let mut d = Data::new(model);
        kinematics::forward_kinematics(model, &mut d, &q);
        let ground = posture
            .contacts
            .first()
            .map(|c| d.point_position(model, c.body_and_point(model).1)[1])
            .unwrap_or(0.0);
        let waist = (0..model.nv).rfind(|&i| !model.actuated[i]).unwrap_or(0);
        let (_, hp) = model.head.expect("head");
        let head = d.point_position(model, hp);
        let c = com::center_of_mass(model, &d);
        PostureRef {
            waist_height: d.origin[waist][1] - ground,
            waist_pitch: d.angle[waist],
            head_height: head[1] - ground,
            head_dx: head[0] - c[0],
            com_height: c[1] - ground,
            q,
        }
    }
}

/// One step of the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct StepPlan {
    /// 1-based.
    pub index: usize,
    /// Swing foot.
    pub side: Side,
    /// Stance foot ankle x, m.
    pub stance_x: f64,
    pub swing: Swing,
    /// Lift-off, touchdown (end of single support) and end of the step (end of double support), s.
    pub t_liftoff: f64,
    pub t_touchdown: f64,
    pub t_end: f64,
}

/// One sample of the plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanSample {
    pub t: f64,
    /// Joint references (q order) and their rates.
    pub q: Vec<f64>,
    pub v: Vec<f64>,
    pub zmp_ref: f64,
    /// Cart-table CoM state [c, ċ, c̈] (x) and the cart-table ZMP.
    pub com: [f64; 3],
    pub zmp_cart: f64,
    /// ZMP of the planned whole-body motion (RNEA, finite-difference accelerations) on the ground level.
    pub zmp_multibody: f64,
    /// Feed-forward joint torques of the planned motion (nv, 0 on base joints): contact-consistent inverse
    /// dynamics (RNEA at the references with the ground wrench shared by the feet with the planned weights, see
    /// [`crate::dynamics::contact_consistent::contact_consistent`]) plus the viscous friction D q̇_ref.
    pub tau: Vec<f64>,
    /// Desired head-tip position (that of the IK solution), m.
    pub head: [f64; 2],
    /// Support foot (Eq. 27 and the DRMSI's support).
    pub support: Side,
    /// Planned load weights [right, left].
    pub weights: [f64; 2],
    pub phase: Phase,
    /// Current step (1-based); 0 before the first, steps + 1 after the last.
    pub step: usize,
    /// Ground level g(t), m.
    pub ground: f64,
    /// Ankle x, z, pitch targets [right, left].
    pub feet: [[f64; 3]; 2],
    pub ik_residual: f64,
}

/// The whole plan.
#[derive(Clone, Debug)]
pub struct GaitPlan {
    pub spec: GaitSpec,
    pub sample_time: f64,
    pub duration: f64,
    pub samples: Vec<PlanSample>,
    pub steps: Vec<StepPlan>,
    /// Initial two feet (stance first), then one per step.
    pub footsteps: Vec<Footstep>,
    pub foot: FootGeometry,
    pub posture: PostureRef,
    pub preview_iterations: usize,
    /// Largest |cart-table ZMP − reference| over the plan, m.
    pub zmp_tracking_error: f64,
    /// Largest |multibody ZMP of the planned motion − reference| after the corrections, m.
    pub zmp_multibody_error: f64,
    /// Largest base-row residual of the feed-forward torques (≈ 0: the ground wrench is fully carried), N, N·m.
    pub feedforward_base_residual: f64,
    pub max_ik_residual: f64,
    /// Joint references that touch a joint limit somewhere.
    pub at_limit: bool,
}

/// Sole geometry of the model's right foot (both feet are assumed alike).
pub fn foot_geometry(model: &Model) -> Option<FootGeometry> {
    let feet = model.feet?;
    let q = vec![0.0; model.nv];
    let mut d = Data::new(model);
    kinematics::forward_kinematics(model, &mut d, &q);
    let f = feet[0];
    let o = d.origin[f.foot];
    let heel = d.point_position(model, f.heel);
    let toe = d.point_position(model, f.toe_tip);
    Some(FootGeometry {
        heel: heel[0] - o[0],
        toe: toe[0] - o[0],
        ankle_height: o[1] - heel[1],
    })
}

struct Timeline<'a> {
    spec: &'a GaitSpec,
}

impl Timeline<'_> {
    /// (phase, step, fraction of the phase).
    fn at(&self, t: f64) -> (Phase, usize, f64) {
        let s = self.spec;
        let (ti, per, tss, tds) = (s.initial_stand, s.step_period, s.single_support(), s.double_support());
        if t < ti {
            return (Phase::Stand, 0, if ti > 0.0 { t / ti } else { 1.0 });
        }
        let k = ((t - ti) / per).floor() as usize + 1;
        if k > s.steps {
            let tf = t - ti - s.steps as f64 * per;
            return (
                Phase::Stand,
                s.steps + 1,
                if s.final_stand > 0.0 {
                    (tf / s.final_stand).min(1.0)
                } else {
                    1.0
                },
            );
        }
        let tau = t - ti - (k - 1) as f64 * per;
        if tau < tss {
            (Phase::Single, k, tau / tss)
        } else {
            (Phase::Double, k, ((tau - tss) / tds).min(1.0))
        }
    }
}

/// Ground level during step k at single-support phase `s` ∈ [0, 1] (clamped). Going down, the level moves over
/// the whole single support and is reached at touchdown (the waist lowers before the swing foot reaches down);
/// going up, it moves over the first half (a higher waist lets the swing leg lift with less knee flexion).
fn ground_level(levels: &[f64], k: usize, s: f64) -> f64 {
    let (a, b) = (levels[k - 1], levels[k]);
    let u = if b <= a { smoothstep(s) } else { smoothstep(2.0 * s) };
    a + (b - a) * u
}

/// Relaxation of each second-stage correction.
const RELAX: f64 = 1.0;

fn set(w: &mut [f64; 2], side: Side, v: f64) {
    w[side.index()] = v;
    w[side.other().index()] = 1.0 - v;
}

impl GaitPlan {
    /// Builds the plan. Errors name `gait.*` fields (invalid: no foothold, unreachable IK) or are numerical.
    pub fn build(
        model: &Model,
        spec: &GaitSpec,
        terrain: &TerrainSpec,
        posture: &PostureSpec,
        file: &str,
    ) -> Result<GaitPlan> {
        spec.validate(file)?;
        if !model.floating_base || model.feet.is_none() || model.head.is_none() {
            return Err(Error::invalid(
                file,
                "model",
                "walking needs a floating-base model with feet and a head",
            ));
        }
        let foot = foot_geometry(model).expect("feet");
        let geo = TerrainGeometry::new(terrain);
        let fs = footsteps::plan(spec, &geo, &foot, file)?;
        let post = PostureRef::new(model, posture);
        let n = spec.steps;
        let (ti, per, tss) = (spec.initial_stand, spec.step_period, spec.single_support());
        // Steps: swing from the side's latest position to the new footstep.
        let mut last = [0.0; 2];
        let mut last_z = [0.0; 2];
        for f in &fs[..2] {
            last[f.side.index()] = f.x;
            last_z[f.side.index()] = f.z;
        }
        let mut steps = Vec::with_capacity(n);
        let mut levels = vec![fs[0].z.min(fs[1].z)];
        for k in 1..=n {
            let f = fs[k + 1];
            let (s, o) = (f.side.index(), f.side.other().index());
            let swing = Swing::new(
                &geo,
                &foot,
                last[s],
                last_z[s] + foot.ankle_height,
                f.x,
                f.z + foot.ankle_height,
                spec.swing_clearance,
            );
            let t0 = ti + (k - 1) as f64 * per;
            steps.push(StepPlan {
                index: k,
                side: f.side,
                stance_x: last[o],
                swing,
                t_liftoff: t0,
                t_touchdown: t0 + tss,
                t_end: t0 + per,
            });
            levels.push(last_z[o].min(f.z));
            last[s] = f.x;
            last_z[s] = f.z;
        }
        let duration = ti + n as f64 * per + spec.final_stand;
        let dt = spec.preview.sample_time;
        let count = (duration / dt).ceil() as usize + 1;
        let tl = Timeline { spec };
        let centre = |x: f64| x + foot.centre();
        // Per-sample task layout (everything but the CoM).
        struct Layout {
            t: f64,
            phase: Phase,
            step: usize,
            zmp: f64,
            weights: [f64; 2],
            support: Side,
            ground: f64,
            feet: [[f64; 3]; 2],
            /// The swing foot while it is in the air.
            swing: Option<Side>,
        }
        let stance0 = fs[0].side;
        let mut layout = Vec::with_capacity(count);
        for i in 0..count {
            let t = i as f64 * dt;
            let (phase, k, s) = tl.at(t);
            let mut feet = [[0.0; 3]; 2];
            let mut weights = [0.5; 2];
            let (zmp, support, ground);
            let mut swing = None;
            if k == 0 {
                for f in &fs[..2] {
                    feet[f.side.index()] = [f.x, f.z + foot.ankle_height, 0.0];
                }
                let mid = 0.5 * (centre(fs[0].x) + centre(fs[1].x));
                let u = ((s - 0.5) * 2.0).clamp(0.0, 1.0);
                zmp = mid + (centre(fs[0].x) - mid) * u;
                set(&mut weights, stance0, 0.5 + 0.5 * u);
                support = stance0;
                ground = levels[0];
            } else if k > n {
                let stp = &steps[n - 1];
                let (sw, st) = (stp.side, stp.side.other());
                feet[sw.index()] = [stp.swing.x1, stp.swing.z1, 0.0];
                let zst = fs[..=n + 1]
                    .iter()
                    .rev()
                    .find(|f| f.side == st)
                    .map(|f| f.z)
                    .unwrap_or(0.0);
                feet[st.index()] = [stp.stance_x, zst + foot.ankle_height, 0.0];
                zmp = 0.5 * (centre(stp.stance_x) + centre(stp.swing.x1));
                support = st;
                ground = levels[n];
            } else {
                let stp = &steps[k - 1];
                let (sw, st) = (stp.side, stp.side.other());
                let zst = fs[..=k].iter().rev().find(|f| f.side == st).map(|f| f.z).unwrap_or(0.0);
                feet[st.index()] = [stp.stance_x, zst + foot.ankle_height, 0.0];
                let (c_st, c_new) = (centre(stp.stance_x), centre(stp.swing.x1));
                let target = if k < n { c_new } else { 0.5 * (c_st + c_new) };
                let w_end = if k < n { 0.0 } else { 0.5 };
                if phase == Phase::Single {
                    let p = stp.swing.at(s);
                    feet[sw.index()] = [p[0], p[1], 0.0];
                    swing = Some(sw);
                    zmp = c_st;
                    set(&mut weights, st, 1.0);
                    support = st;
                    ground = ground_level(&levels, k, s);
                } else {
                    feet[sw.index()] = [stp.swing.x1, stp.swing.z1, 0.0];
                    zmp = c_st + (target - c_st) * s;
                    let w = 1.0 + (w_end - 1.0) * s;
                    set(&mut weights, st, w);
                    support = if k < n && w < 0.5 { sw } else { st };
                    ground = levels[k];
                }
            }
            layout.push(Layout {
                t,
                phase,
                step: k,
                zmp,
                weights,
                support,
                ground,
                feet,
                swing,
            });
        }
        // CoM by preview control.
        let p = &spec.preview;
        let pc = PreviewController::new(dt, post.com_height, model.gravity, p.horizon, p.q_error, p.r_input)?;
        let zref: Vec<f64> = layout.iter().map(|l| l.zmp).collect();
        let (states, zcart) = pc.run(&zref, [zref[0], 0.0, 0.0]);
        let zmp_tracking_error = zref.iter().zip(&zcart).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        // Whole-body IK, warm-started sample to sample, then Kajita's second stage: the multibody ZMP of the
        // IK motion (RNEA with finite-difference accelerations) differs from the cart-table's (the swing leg and
        // arms are not in the cart-table model); the error, run through the same preview controller, corrects
        // the CoM trajectory, and the IK is solved again.
        let mut ik = Ik::new(model, &spec.ik, &post.q);
        let mut com_x: Vec<f64> = states.iter().map(|s| s[0]).collect();
        let mut samples: Vec<PlanSample> = Vec::with_capacity(count);
        let mut max_res: f64 = 0.0;
        let mut at_limit = false;
        let mut zmp_multibody_error = f64::NAN;
        let mut ff_residual: f64 = 0.0;
        for pass in 0..=spec.preview.corrections {
            samples.clear();
            max_res = 0.0;
            at_limit = false;
            let mut q = post.q.clone();
            let mut d = Data::new(model);
            kinematics::forward_kinematics(model, &mut d, &q);
            let c0 = com::center_of_mass(model, &d);
            q[0] += com_x[0] - c0[0];
            q[1] += layout[0].ground + post.waist_height - q[1];
            for (i, l) in layout.iter().enumerate() {
                let targets = IkTargets {
                    feet: l.feet,
                    com_x: com_x[i],
                    waist_z: l.ground + post.waist_height,
                    waist_pitch: post.waist_pitch,
                    head_z: l.ground + post.head_height,
                    pitch_weight: match l.swing {
                        Some(Side::Right) => [super::ik::SWING_PITCH_WEIGHT, 1.0],
                        Some(Side::Left) => [1.0, super::ik::SWING_PITCH_WEIGHT],
                        None => [1.0; 2],
                    },
                };
                let r = ik.solve(model, &targets, &mut q);
                let res = r.residual.max(r.head_residual.abs());
                max_res = max_res.max(res);
                at_limit |= r.at_limit;
                if res > spec.ik.max_residual {
                    return Err(Error::invalid(
                        file,
                        "gait",
                        format!(
                            "the gait cannot be realised with this posture: at t = {:.3} s ({} phase, step {}) the \
                             whole-body IK leaves a task residual of {:.2e} (limit gait.ik.max_residual = {:.1e}){}; \
                             try a shorter gait.step_length, a smaller gait.swing_clearance or a lower waist",
                            l.t,
                            l.phase.name(),
                            l.step,
                            res,
                            spec.ik.max_residual,
                            if r.at_limit { " with a joint at its limit" } else { "" }
                        ),
                    ));
                }
                samples.push(PlanSample {
                    t: l.t,
                    q: q.clone(),
                    v: vec![0.0; model.nv],
                    zmp_ref: l.zmp,
                    com: [com_x[i], states[i][1], states[i][2]],
                    zmp_cart: zcart[i],
                    zmp_multibody: f64::NAN,
                    tau: vec![0.0; model.nv],
                    head: r.head,
                    support: l.support,
                    weights: l.weights,
                    phase: l.phase,
                    step: l.step,
                    ground: l.ground,
                    feet: l.feet,
                    ik_residual: res,
                });
            }
            // Rates by central differences of the references, then accelerations likewise.
            let m = samples.len();
            let diff = |f: &dyn Fn(usize) -> f64, i: usize| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(m - 1));
                (f(b) - f(a)) / ((b - a).max(1) as f64 * dt)
            };
            for i in 0..m {
                let v: Vec<f64> = (0..model.nv).map(|j| diff(&|k| samples[k].q[j], i)).collect();
                samples[i].v = v;
            }
            let mut err = vec![0.0; m];
            ff_residual = 0.0;
            let mut worst: f64 = 0.0;
            for i in 0..m {
                let a: Vec<f64> = (0..model.nv).map(|j| diff(&|k| samples[k].v[j], i)).collect();
                let w = zmp::required_wrench(model, &mut d, &samples[i].q, &samples[i].v, &a);
                let zm = zmp::zmp_of_wrench(w, samples[i].ground).unwrap_or(samples[i].zmp_ref);
                samples[i].zmp_multibody = zm;
                let mut tau = vec![0.0; model.nv];
                let residual = contact_consistent(model, &d, d.tau.as_slice(), w, samples[i].weights, &mut tau);
                ff_residual = ff_residual.max(residual);
                for j in 0..model.nv {
                    tau[j] = if model.actuated[j] {
                        tau[j] + model.damping[j] * samples[i].v[j]
                    } else {
                        0.0
                    };
                }
                samples[i].tau = tau;
                err[i] = zm - samples[i].zmp_ref;
                worst = worst.max(err[i].abs());
            }
            zmp_multibody_error = worst;
            if std::env::var("PLANDBG").is_ok() {
                eprintln!("pass {pass}: multibody ZMP error {worst:.4}");
                for i in (0..m).step_by(10) {
                    eprintln!(
                        "  t {:.3} {:?} ref {:.4} mb {:.4} com {:.4}",
                        samples[i].t, samples[i].phase, samples[i].zmp_ref, samples[i].zmp_multibody, com_x[i]
                    );
                }
            }
            if pass == spec.preview.corrections {
                break;
            }
            // The plan starts and ends at rest: the error is faded in over the first and out over the last
            // 0.3 s (where one-sided differences are meaningless), so the correction starts from rest too.
            let fade = |t: f64| smoothstep(t / 0.3) * smoothstep((duration - t) / 0.3);
            let neg: Vec<f64> = err.iter().zip(&samples).map(|(e, s)| -e * fade(s.t)).collect();
            let (dc, _) = pc.run(&neg, [0.0, 0.0, 0.0]);
            for i in 0..m {
                com_x[i] += RELAX * dc[i][0];
            }
        }
        Ok(GaitPlan {
            spec: spec.clone(),
            sample_time: dt,
            duration,
            samples,
            steps,
            footsteps: fs,
            foot,
            posture: post,
            preview_iterations: pc.iterations,
            zmp_tracking_error,
            zmp_multibody_error,
            feedforward_base_residual: ff_residual,
            max_ik_residual: max_res,
            at_limit,
        })
    }

    /// Index of the plan sample at or before `t` (clamped).
    pub fn index(&self, t: f64) -> usize {
        let i = (t / self.sample_time).floor().max(0.0) as usize;
        i.min(self.samples.len().saturating_sub(1))
    }

    /// Joint references at time t by cubic Hermite interpolation of the samples (positions and rates), into `q`
    /// and `v`; returns the sample index at or before t. Allocation-free.
    pub fn reference(&self, t: f64, q: &mut [f64], v: &mut [f64]) -> usize {
        let i = self.index(t);
        let j = (i + 1).min(self.samples.len() - 1);
        let h = self.sample_time;
        let (a, b) = (&self.samples[i], &self.samples[j]);
        let u = if i == j { 0.0 } else { ((t - a.t) / h).clamp(0.0, 1.0) };
        let (u2, u3) = (u * u, u * u * u);
        let (h00, h10, h01, h11) = (
            2.0 * u3 - 3.0 * u2 + 1.0,
            u3 - 2.0 * u2 + u,
            -2.0 * u3 + 3.0 * u2,
            u3 - u2,
        );
        let (d00, d10, d01, d11) = (
            (6.0 * u2 - 6.0 * u) / h,
            3.0 * u2 - 4.0 * u + 1.0,
            (-6.0 * u2 + 6.0 * u) / h,
            3.0 * u2 - 2.0 * u,
        );
        for k in 0..q.len() {
            q[k] = h00 * a.q[k] + h10 * h * a.v[k] + h01 * b.q[k] + h11 * h * b.v[k];
            v[k] = d00 * a.q[k] + d10 * a.v[k] + d01 * b.q[k] + d11 * b.v[k];
        }
        i
    }

    /// The samples around t and the fraction u ∈ [0, 1] of the way from the first to the second.
    fn bracket(&self, t: f64) -> (&PlanSample, &PlanSample, f64) {
        let i = self.index(t);
        let j = (i + 1).min(self.samples.len() - 1);
        let (a, b) = (&self.samples[i], &self.samples[j]);
        let u = if i == j {
            0.0
        } else {
            ((t - a.t) / self.sample_time).clamp(0.0, 1.0)
        };
        (a, b, u)
    }

    /// Desired head position at t (linear between samples).
    pub fn head(&self, t: f64) -> [f64; 2] {
        let (a, b, u) = self.bracket(t);
        [
            a.head[0] + (b.head[0] - a.head[0]) * u,
            a.head[1] + (b.head[1] - a.head[1]) * u,
        ]
    }

    /// Feed-forward torques at t (linear between samples), into `out`.
    pub fn feedforward(&self, t: f64, out: &mut [f64]) {
        let (a, b, u) = self.bracket(t);
        for k in 0..out.len() {
            out[k] = a.tau[k] + (b.tau[k] - a.tau[k]) * u;
        }
    }

    /// Planned load weights at t (linear between samples).
    pub fn weights(&self, t: f64) -> [f64; 2] {
        let (a, b, u) = self.bracket(t);
        [
            a.weights[0] + (b.weights[0] - a.weights[0]) * u,
            a.weights[1] + (b.weights[1] - a.weights[1]) * u,
        ]
    }
}
