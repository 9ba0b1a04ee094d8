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
use super::preview::PreviewController;
use super::{layout, whole_body, GaitSpec};
use crate::dynamics::{kinematics, Data};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::posture::PostureSpec;
use crate::terrain::TerrainGeometry;
use crate::terrain::TerrainSpec;

pub use super::plan_parts::{Phase, PlanSample, PostureRef, StepPlan};

/// The whole plan.
#[derive(Clone, Debug)]
pub struct GaitPlan {
    /// The gait section the plan was built from.
    pub spec: GaitSpec,
    /// Plan sample spacing (`gait.preview.sample_time`), s.
    pub sample_time: f64,
    /// Plan duration: initial stand, every step, final stand, s.
    pub duration: f64,
    /// The samples, every `sample_time` from 0.
    pub samples: Vec<PlanSample>,
    /// The steps (swings).
    pub steps: Vec<StepPlan>,
    /// Initial two feet (stance first), then one per step.
    pub footsteps: Vec<Footstep>,
    /// Sole geometry of the feet.
    pub foot: FootGeometry,
    /// What the plan takes from the posture.
    pub posture: PostureRef,
    /// Iterations of the preview gains' Riccati equation.
    pub preview_iterations: usize,
    /// Largest |cart-table ZMP − reference| over the plan, m.
    pub zmp_tracking_error: f64,
    /// Largest |multibody ZMP of the planned motion − reference| after the corrections, m.
    pub zmp_multibody_error: f64,
    /// Largest base-row residual of the feed-forward torques (≈ 0: the ground wrench is fully carried), N, N·m.
    pub feedforward_base_residual: f64,
    /// Largest whole-body IK task residual over the plan, m or rad.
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

impl GaitPlan {
    /// Builds the plan: footsteps, timeline and task layout (`gait::layout`), the CoM by preview control,
    /// then the whole-body IK with Kajita's multibody-ZMP corrections (`gait::whole_body`). Errors name
    /// `gait.*` fields (invalid: no foothold, unreachable IK) or are numerical. The spec is validated where it is
    /// loaded ([`GaitSpec::validate`]).
    pub fn build(
        model: &Model,
        spec: &GaitSpec,
        terrain: &TerrainSpec,
        posture: &PostureSpec,
        file: &str,
    ) -> Result<GaitPlan> {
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
        let (steps, levels) = layout::step_plans(spec, &geo, &foot, &fs);
        let duration = spec.initial_stand + spec.steps as f64 * spec.step_period + spec.final_stand;
        let dt = spec.preview.sample_time;
        let count = (duration / dt).ceil() as usize + 1;
        let layout = layout::layout(spec, &fs, &steps, &levels, &foot, count, dt);
        // CoM by preview control.
        let p = &spec.preview;
        let pc = PreviewController::new(dt, post.com_height, model.gravity, p.horizon, p.q_error, p.r_input)?;
        let zref: Vec<f64> = layout.iter().map(|l| l.zmp).collect();
        let (states, zcart) = pc.run(&zref, [zref[0], 0.0, 0.0]);
        let zmp_tracking_error = zref.iter().zip(&zcart).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let cart = whole_body::Cart {
            preview: &pc,
            states: &states,
            zmp: &zcart,
        };
        let wb = whole_body::solve(model, spec, &post, &layout, &cart, duration, file)?;
        Ok(GaitPlan {
            spec: spec.clone(),
            sample_time: dt,
            duration,
            samples: wb.samples,
            steps,
            footsteps: fs,
            foot,
            posture: post,
            preview_iterations: pc.iterations,
            zmp_tracking_error,
            zmp_multibody_error: wb.zmp_multibody_error,
            feedforward_base_residual: wb.feedforward_base_residual,
            max_ik_residual: wb.max_ik_residual,
            at_limit: wb.at_limit,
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
