//! Walkability as part of the problem (issue 22): the optimum is a posture the gait planner accepts, and for a
//! robot whose gait was scaled from the bundled one the step is shortened until its nominal posture walks.
//!
//! Both use the gait planner ([`crate::simulate::walk::plannable`]) as the test. The optimiser proposes; the
//! planner (its whole-body IK inside the joint limits over every sample of the gait) disposes:
//! 1. [`Problem::optimize_walkable`]: the best start the planner accepts; when it accepts none, the waist-height
//!    bound is tightened towards the nominal's waist height by bisection (the gait carries the waist at the
//!    posture's height, so a waist too high leaves the legs no reach over the step) and the optimiser re-run.
//! 2. [`adapt_step_length`]: a derived `gait.step_length` (never one the file gives) is shortened by
//!    [`STEP_SHRINK`] until the planner accepts the nominal posture, at most [`STEP_TRIES`] times.

use super::Problem;
use crate::error::Result;
use crate::optimize::{optimize, Choice, Method, Optimization, OptimizeInputs};
use crate::posture::WAIST_HEIGHT;

/// Factor a derived step length is multiplied by when the nominal posture does not walk.
pub const STEP_SHRINK: f64 = 0.8;
/// Largest number of step-length reductions.
pub const STEP_TRIES: usize = 5;
/// Bisection steps on the waist-height bound.
const WAIST_BISECTIONS: usize = 6;

impl Problem {
    /// True for a model the gait can walk (floating base, feet and a head).
    fn walks(&self) -> bool {
        let m = &self.model;
        m.floating_base && m.feet.is_some() && m.head.is_some()
    }

    /// The gait planner's verdict on configuration `q` in this problem's contact state.
    fn plannable(&self, q: &[f64]) -> std::result::Result<(), String> {
        crate::simulate::walk::plannable(&self.walk_inputs(), q, &self.spec.posture.contacts)
    }

    /// The optimisation whose optimum the gait can walk (see the module doc): [`optimize`] (method from the
    /// file unless `method`) and [`Optimization::choose`] with the gait planner; when no start walks and the
    /// nominal does, the waist-height bound is bisected between the nominal's and the optimum's waist height.
    /// For a model that does not walk, the optimiser's own optimum. The [`Choice`] lists the refused starts.
    pub fn optimize_walkable(&self, method: Option<Method>) -> Result<(Optimization, Choice)> {
        let inp = self.optimize_inputs();
        let mut o = optimize(&inp, method, None)?;
        if !self.walks() {
            return Ok((o, Choice::default()));
        }
        let mut choice = o.choose(&mut |q| self.plannable(q));
        if choice.accepted.is_some() || choice.rejected.is_empty() || self.plannable(&o.nominal.q).is_err() {
            return Ok((o, choice));
        }
        let (w_nom, w_opt) = (o.nominal.q[WAIST_HEIGHT], o.optimal.q[WAIST_HEIGHT]);
        let (mut good, mut bad) = (w_nom, w_opt);
        let mut spec = self.spec.optimize.clone();
        for _ in 0..WAIST_BISECTIONS {
            let mid = 0.5 * (good + bad);
            // Between the nominal's waist (inside the bounds) and `mid`.
            if w_opt > w_nom {
                spec.waist_height.upper = mid;
            } else {
                spec.waist_height.lower = mid;
            }
            let mut ok = optimize(&OptimizeInputs { spec: &spec, ..inp }, method, None)?;
            let c = ok.choose(&mut |q| self.plannable(q));
            if c.accepted.is_some() {
                good = mid;
                choice.accepted = c.accepted;
                choice.waist_bound = Some(mid);
                o = ok;
            } else {
                bad = mid;
            }
        }
        Ok((o, choice))
    }
}

/// Shortens a derived `gait.step_length` (and the lower end of `gait.step_range` with it) until the gait planner
/// accepts the nominal posture; returns the `derived` line, or `None` when nothing changed (the step was given,
/// the model does not walk, the nominal already walks, no nominal exists, or no shorter step helps).
pub(super) fn adapt_step_length(pb: &mut Problem, given: bool) -> Option<String> {
    if given || !pb.walks() {
        return None;
    }
    let (_, point) = crate::optimize::nominal(&pb.optimize_inputs()).ok()?;
    let first = pb.plannable(&point.q).err()?;
    let original = pb.spec.gait.step_length;
    for k in 1..=STEP_TRIES {
        let len = original * STEP_SHRINK.powi(k as i32);
        pb.spec.gait.step_length = len;
        pb.spec.gait.step_range[0] = pb.spec.gait.step_range[0].min(len);
        if pb.plannable(&point.q).is_ok() {
            return Some(format!(
                "gait.step_length = {len:.4} m (shortened from {original:.4} m so that the nominal posture walks; \
                 at {original:.4} m: {first})"
            ));
        }
    }
    pb.spec.gait.step_length = original;
    None
}
