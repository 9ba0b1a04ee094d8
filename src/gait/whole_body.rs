//! The whole-body part of the plan: IK of every sample (warm-started sample to sample), then Kajita's second
//! stage: the multibody ZMP of the IK motion (RNEA with finite-difference accelerations) differs from the
//! cart-table's (the swing leg and arms are not in the cart-table model); the error, run through the same
//! preview controller, corrects the CoM trajectory, and the IK is solved again (`gait.preview.corrections`
//! times). The last pass also gives the feed-forward torques.

use super::ik::{Ik, IkTargets};
use super::layout::Layout;
use super::plan_parts::{PlanSample, PostureRef};
use super::preview::PreviewController;
use super::swing::smoothstep;
use super::GaitSpec;
use crate::dynamics::contact::Side;
use crate::dynamics::contact_consistent::contact_consistent;
use crate::dynamics::{com, kinematics, zmp, Data};
use crate::error::{Error, Result};
use crate::model::Model;

/// Relaxation of each second-stage correction (1: the full preview correction).
const RELAX: f64 = 1.0;
/// The multibody ZMP error is faded in over the plan's first and out over its last this long, s: the plan starts
/// and ends at rest, and one-sided differences there are meaningless.
const CORRECTION_FADE: f64 = 0.3;

/// The cart-table solution the IK follows.
pub(super) struct Cart<'a> {
    /// The preview controller (reused for the corrections).
    pub preview: &'a PreviewController,
    /// Cart-table CoM state [c, ċ, c̈] (x) per sample.
    pub states: &'a [[f64; 3]],
    /// Cart-table ZMP per sample, m.
    pub zmp: &'a [f64],
}

/// The whole-body result.
pub(super) struct WholeBody {
    pub samples: Vec<PlanSample>,
    pub max_ik_residual: f64,
    pub at_limit: bool,
    pub zmp_multibody_error: f64,
    pub feedforward_base_residual: f64,
}

/// The joint an IK ended against, for the planner's error: ` with JOINT at its upper limit 1.3700 rad`.
fn limit_text(model: &Model, r: &super::ik::IkResult) -> String {
    match r.limit_joint {
        Some((i, upper)) => format!(
            " with {} at its {} limit {:.4} rad",
            model.joint_name[i],
            if upper { "upper" } else { "lower" },
            if upper { model.upper[i] } else { model.lower[i] }
        ),
        None => String::new(),
    }
}

/// The IK of every sample at CoM x `com_x` into `samples`; returns the largest task residual and whether a
/// joint touched its limit. Errors when the IK cannot reach a sample's tasks (naming the instant).
#[allow(clippy::too_many_arguments)]
fn ik_pass(
    model: &Model,
    spec: &GaitSpec,
    post: &PostureRef,
    layout: &[Layout],
    cart: &Cart,
    com_x: &[f64],
    ik: &mut Ik,
    d: &mut Data,
    samples: &mut Vec<PlanSample>,
    file: &str,
) -> Result<(f64, bool)> {
    samples.clear();
    let mut max_res: f64 = 0.0;
    let mut at_limit = false;
    let mut q = post.q.clone();
    kinematics::forward_kinematics(model, d, &q);
    let c0 = com::center_of_mass(model, d);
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
        at_limit |= r.at_limit();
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
                    limit_text(model, &r)
                ),
            ));
        }
        samples.push(PlanSample {
            t: l.t,
            q: q.clone(),
            v: vec![0.0; model.nv],
            zmp_ref: l.zmp,
            com: [com_x[i], cart.states[i][1], cart.states[i][2]],
            zmp_cart: cart.zmp[i],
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
    Ok((max_res, at_limit))
}

/// Rates and accelerations of the references by central differences (plan step `dt`), the multibody ZMP and
/// the feed-forward torques of every sample; returns the ZMP errors (multibody − reference) and the largest
/// feed-forward base residual.
fn dynamics_pass(model: &Model, samples: &mut [PlanSample], d: &mut Data, dt: f64) -> (Vec<f64>, f64) {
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
    let mut ff_residual: f64 = 0.0;
    for i in 0..m {
        let a: Vec<f64> = (0..model.nv).map(|j| diff(&|k| samples[k].v[j], i)).collect();
        let w = zmp::required_wrench(model, d, &samples[i].q, &samples[i].v, &a);
        let zm = zmp::zmp_of_wrench(w, samples[i].ground).unwrap_or(samples[i].zmp_ref);
        samples[i].zmp_multibody = zm;
        let mut tau = vec![0.0; model.nv];
        let residual = contact_consistent(model, d, d.tau.as_slice(), w, samples[i].weights, &mut tau);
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
    }
    (err, ff_residual)
}

/// Solves the whole body, correcting the CoM `gait.preview.corrections` times.
pub(super) fn solve(
    model: &Model,
    spec: &GaitSpec,
    post: &PostureRef,
    layout: &[Layout],
    cart: &Cart,
    duration: f64,
    file: &str,
) -> Result<WholeBody> {
    let dt = spec.preview.sample_time;
    let mut ik = Ik::new(model, &spec.ik, &post.q);
    let mut com_x: Vec<f64> = cart.states.iter().map(|s| s[0]).collect();
    let mut samples: Vec<PlanSample> = Vec::with_capacity(layout.len());
    let (mut max_res, mut at_limit, mut zmp_error, mut ff_residual) = (0.0, false, f64::NAN, 0.0);
    for pass in 0..=spec.preview.corrections {
        let mut d = Data::new(model);
        (max_res, at_limit) = ik_pass(
            model,
            spec,
            post,
            layout,
            cart,
            &com_x,
            &mut ik,
            &mut d,
            &mut samples,
            file,
        )?;
        let err;
        (err, ff_residual) = dynamics_pass(model, &mut samples, &mut d, dt);
        zmp_error = err.iter().fold(0.0, |w: f64, e| w.max(e.abs()));
        if pass == spec.preview.corrections {
            break;
        }
        let fade = |t: f64| smoothstep(t / CORRECTION_FADE) * smoothstep((duration - t) / CORRECTION_FADE);
        let neg: Vec<f64> = err.iter().zip(&samples).map(|(e, s)| -e * fade(s.t)).collect();
        let (dc, _) = cart.preview.run(&neg, [0.0, 0.0, 0.0]);
        for i in 0..samples.len() {
            com_x[i] += RELAX * dc[i][0];
        }
    }
    Ok(WholeBody {
        samples,
        max_ik_residual: max_res,
        at_limit,
        zmp_multibody_error: zmp_error,
        feedforward_base_residual: ff_residual,
    })
}
