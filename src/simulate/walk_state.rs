//! The walk loop's bookkeeping: running statistics, the foot-state debouncer, the fall-check points and the
//! record's column groups.

use super::contact::{ContactModel, FootState};
use super::summary::Invariants;
use crate::dynamics::contact::Side;
use crate::model::Model;

/// A foot-state change is reported once it has lasted this long (contact chatter at touchdown is filtered), s.
pub const EVENT_DEBOUNCE: f64 = 0.002;

/// A foot's lift-off and touchdown are attributed to a step of that foot when they start within this long before
/// its planned lift-off (or later, up to the step's end), s: the swing foot may unload slightly early.
pub const LIFTOFF_WINDOW: f64 = 0.2;

/// A step is completed when the swing foot's ankle lands within this distance of its planned x, m.
pub const LANDING_TOLERANCE: f64 = 0.05;

/// Capacity of a run's event buffer (reserved before the loop; further events are dropped).
pub const MAX_EVENTS: usize = 4096;

/// Running statistics over every integration step (or output sample where said).
pub(crate) struct Stats {
    /// Peak |τ| per joint, N·m.
    pub peak: Vec<f64>,
    /// ∫ Σ|τ q̇| dt and ∫ Σ τ q̇ dt, J.
    pub work_abs: f64,
    pub work_net: f64,
    /// Integration steps with some joint at its torque limit.
    pub torque_limited: usize,
    pub inv: Invariants,
    /// Σ |δψ|², max |δψ| and the count over the output samples.
    pub head_sq: f64,
    pub head_max: f64,
    pub head_n: usize,
    /// Smallest ZMP margin, m, and when, s.
    pub margin_min: f64,
    pub margin_t: f64,
}

impl Stats {
    /// Zero statistics for `nv` joints; `ff_residual`: the plan's feed-forward base residual when it is used.
    pub fn new(nv: usize, ff_residual: f64) -> Self {
        Stats {
            peak: vec![0.0; nv],
            work_abs: 0.0,
            work_net: 0.0,
            torque_limited: 0,
            inv: Invariants {
                max_penetration: 0.0,
                max_friction_cone_excess: f64::NEG_INFINITY,
                max_zmp_difference: 0.0,
                max_feedforward_base_residual: ff_residual,
            },
            head_sq: 0.0,
            head_max: 0.0,
            head_n: 0,
            margin_min: f64::INFINITY,
            margin_t: 0.0,
        }
    }
}

/// Debounced foot states: a change is reported once it has lasted [`EVENT_DEBOUNCE`].
pub(crate) struct Debounce {
    pub stable: [FootState; 2],
    pub candidate: [FootState; 2],
    pub since: [f64; 2],
    /// No state seen yet (the first one is taken as stable).
    pub first: bool,
}

/// What the foot-state debouncer reports for one foot at one step.
pub(crate) struct FootChange {
    pub side: Side,
    pub from: FootState,
    pub to: FootState,
    /// When the new state started, s.
    pub since: f64,
}

impl Debounce {
    /// No state seen yet.
    pub fn new() -> Self {
        Debounce {
            stable: [FootState::None; 2],
            candidate: [FootState::None; 2],
            since: [0.0; 2],
            first: true,
        }
    }

    /// Feeds foot `s`'s state at time `t`; returns the change once it has lasted long enough.
    pub fn feed(&mut self, s: usize, state: FootState, t: f64) -> Option<FootChange> {
        if self.first {
            self.stable[s] = state;
            self.candidate[s] = state;
        }
        if state != self.candidate[s] {
            self.candidate[s] = state;
            self.since[s] = t;
        }
        if self.candidate[s] != self.stable[s] && t - self.since[s] >= EVENT_DEBOUNCE - 1e-12 {
            let change = FootChange {
                side: if s == 0 { Side::Right } else { Side::Left },
                from: self.stable[s],
                to: self.candidate[s],
                since: self.since[s],
            };
            self.stable[s] = self.candidate[s];
            return Some(change);
        }
        None
    }
}

/// Points checked for "a non-foot body touches the terrain": the origin and tip of every real body other than
/// the feet and toes.
pub(crate) fn fall_points(model: &Model) -> Vec<(usize, [f64; 2])> {
    let mut foot_bodies = Vec::new();
    if let Some(feet) = model.feet {
        for f in feet {
            foot_bodies.extend([f.foot, f.toe]);
        }
    }
    let mut v = Vec::new();
    for b in 0..model.nv {
        if model.real_body[b] && !foot_bodies.contains(&b) {
            v.push((b, [0.0, 0.0]));
            v.push((b, model.tip[b]));
        }
    }
    v
}

/// The record's column groups: joint names, actuated joint names, contact point names.
pub(crate) fn record_names(model: &Model, contact: &ContactModel) -> (Vec<String>, Vec<String>, Vec<String>) {
    let actuated = (0..model.nv)
        .filter(|&i| model.actuated[i])
        .map(|i| model.joint_name[i].clone())
        .collect();
    let points = contact.points.iter().map(|p| p.name.clone()).collect();
    (model.joint_name.clone(), actuated, points)
}
