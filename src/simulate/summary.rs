//! The summary of a walking run (`summary.json`): steps, events, DRMSI statistics, invariants, the lifting
//! figures. [`super::walk::run`] fills it from the run's statistics and its [`super::record::WalkRecord`].

use super::contact::FootState;
use crate::dynamics::contact::Side;
use serde::Serialize;
use std::collections::BTreeMap;

/// Kind of event.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A foot's contact state changed (from → to).
    Contact,
    /// A foot started slipping (its state became `slip`).
    Slip,
    /// A step was completed (the swing foot landed and the robot stands).
    Step,
    /// The robot fell.
    Fall,
}

/// Why a fall was declared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FallReason {
    /// A non-foot body touches the terrain.
    BodyContact,
    /// The head is below the fraction of its standing height.
    HeadLow,
    /// The trunk pitch exceeds its limit.
    TrunkPitch,
}

/// One event of a run (a row of `events_<label>.csv`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Event {
    /// When it happened, s (a debounced contact change: when the new state started).
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// The foot concerned (none for a fall).
    pub foot: Option<Side>,
    /// A contact change's previous foot state.
    pub from: Option<FootState>,
    /// A contact change's new foot state.
    pub to: Option<FootState>,
    /// Step index for `step`, the offending value for `fall` (body index, head height m, pitch rad).
    pub value: f64,
    /// Why a fall was declared.
    pub reason: Option<FallReason>,
}

/// Summary of one step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepSummary {
    /// Step index in the plan (1-based).
    pub index: usize,
    /// The swing foot.
    pub foot: Side,
    /// Planned ankle x of the swing foot's landing, m.
    pub planned_x: f64,
    /// Ankle x of the swing foot at the end of the step, m.
    pub landed_x: f64,
    /// When the swing foot left the ground, s.
    pub liftoff_time: Option<f64>,
    /// When it touched down again, s.
    pub touchdown_time: Option<f64>,
    /// Landed within [`super::walk::LANDING_TOLERANCE`] of its planned x without a fall (see [`super::walk`]).
    pub completed: bool,
}

/// Mean, min and max of a quantity over the finite values, and how many there were.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stat {
    /// Mean of the finite values (NaN when none).
    pub mean: f64,
    /// Smallest finite value (NaN when none).
    pub min: f64,
    /// Largest finite value (NaN when none).
    pub max: f64,
    /// Number of finite values.
    pub count: usize,
}

impl Stat {
    /// Mean, min and max over the finite values (NaN and count 0 when there are none).
    pub(crate) fn of(v: impl Iterator<Item = f64>) -> Stat {
        let (mut n, mut s, mut lo, mut hi) = (0usize, 0.0, f64::INFINITY, f64::NEG_INFINITY);
        for x in v.filter(|x| x.is_finite()) {
            n += 1;
            s += x;
            lo = lo.min(x);
            hi = hi.max(x);
        }
        if n == 0 {
            Stat {
                mean: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
                count: 0,
            }
        } else {
            Stat {
                mean: s / n as f64,
                min: lo,
                max: hi,
                count: n,
            }
        }
    }
}

/// DRMSI along the walk.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DrmsiSummary {
    /// Over every sample with a valid contact state.
    pub all: Stat,
    /// At the instants of single support with the support foot in surface contact (the paper's Fig. 9 (a)-5 …).
    pub surface_contact: Stat,
    /// Those instants' values, `[t, drmsi]`, one per single-support phase (its middle sample).
    pub surface_contact_by_step: Vec<[f64; 2]>,
}

/// Physical invariants measured over every integration step (or output sample where said).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Invariants {
    /// Largest penetration of a contact point in contact, m.
    pub max_penetration: f64,
    /// Largest |F_t| − μN over every point and step, N (≤ 0: the cone holds).
    pub max_friction_cone_excess: f64,
    /// Largest |ZMP from momentum rate − CoP of contact forces| over the output samples, m.
    pub max_zmp_difference: f64,
    /// Largest base-row residual of the feed-forward torques, N or N·m: those of the plan's inverse dynamics
    /// (`feedforward = inverse_dynamics`) or of the gravity compensation at every step (`gravity`); ≈ 0 means
    /// the feed-forward is contact-consistent (the base needs no force the feet do not supply).
    pub max_feedforward_base_residual: f64,
}

/// Summary of one run (`summary.json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WalkSummary {
    /// The run's label, [`super::walk::gain_label`] of its gain (file names).
    pub label: String,
    /// The engine that stepped the robot: `posture-opt` (our simulator) or `mujoco`.
    pub engine: &'static str,
    /// Visual-lifting gain K_p = diag[k_x, k_y, k_z], N/m.
    pub gain: [f64; 3],
    /// What the gain means (echoed in `summary.json`).
    pub gain_note: &'static str,
    /// The plan's duration, s.
    pub duration_planned: f64,
    /// Simulated time (shorter after a fall with `fall.stop`), s.
    pub duration_simulated: f64,
    /// Integration step, s.
    pub dt: f64,
    /// Actual output rate (1 / (a whole number of steps × dt)), Hz.
    pub output_rate: f64,
    /// Steps of the plan.
    pub steps_planned: usize,
    /// Steps completed (see [`StepSummary::completed`]).
    pub steps_completed: usize,
    /// Every step of the plan.
    pub steps: Vec<StepSummary>,
    /// Whether the robot fell.
    pub fell: bool,
    /// When it fell, s.
    pub fall_time: Option<f64>,
    /// Why it fell.
    pub fall_reason: Option<FallReason>,
    /// DRMSI along the walk.
    pub drmsi: DrmsiSummary,
    /// RMS over the output samples of the head task's error, the head tip against the planned (designed) head
    /// (ψ_d less the lifting offset), m.
    pub head_error_rms: f64,
    /// Largest head task error over the output samples, m.
    pub head_error_max: f64,
    /// Smallest distance of the ZMP (CoP of the contact forces) inside the support interval, m.
    pub zmp_margin_min: f64,
    /// When the smallest ZMP margin occurred, s.
    pub zmp_margin_min_time: f64,
    /// Smallest ZMP margin outside the [`super::walk::TOUCHDOWN_TRANSIENT`] after each touchdown (the impact's
    /// CoP transient, while the landing foot's contact points engage one by one), m.
    pub zmp_margin_min_settled: f64,
    /// Largest |landed − planned ankle x| over the steps that ended, m.
    pub landing_error_max: f64,
    /// Peak |τ| per actuated joint, N·m.
    pub peak_torques: BTreeMap<String, f64>,
    /// Integration steps with some joint at its torque limit.
    pub torque_limited_steps: usize,
    /// ∫ Σ|τ_i q̇_i| dt over the actuated joints (absolute), J.
    pub mechanical_work_absolute: f64,
    /// ∫ Σ τ_i q̇_i dt over the actuated joints (net), J.
    pub mechanical_work_net: f64,
    /// Total sliding distance of the contact points (friction anchors dragged), m.
    pub slip_distance: f64,
    /// Number of slip events.
    pub slip_events: usize,
    /// Number of contact-change events.
    pub contact_events: usize,
    /// Physical invariants of the run.
    pub invariants: Invariants,
    /// `simulation.control.mode`.
    pub control_mode: super::ControlMode,
    /// Effective vertical stiffness of the joint PD at the head tip, k_PD,z = 1/C_zz, C = J_h K⁻¹ J_hᵀ over the
    /// support chain with the support foot fixed (K = diag kp), mean over the output samples, N/m. Compare with
    /// k_z: the lifting gain changes the head height only when the two are of the same order.
    pub head_vertical_stiffness_pd: f64,
    /// The lifting design: servo stiffness k_s, design gain k_z*, design force F*, setpoint offset, share.
    pub lifting: super::lifting::LiftDesign,
    /// Means over the surface-contact samples (head error, sag, lifting force, waist height, DRMSI).
    pub surface_contact: super::lifting::SurfaceMeans,
    /// Wall-clock time of the run, s.
    pub wall_time: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
}

/// Below this share of the weight the lifting force cannot make the gain sets differ (issue 21).
pub const INERT_LIFTING_SHARE: f64 = 0.01;

/// The controller mode of the walks, the servo's vertical stiffness at the head, the design gain and the
/// lifting force at surface contact as a share of the weight (range over the walks), in one sentence; and
/// whether the gain sets can differ (the share ≥ [`INERT_LIFTING_SHARE`] in some walk). None without walks.
pub fn statement(sums: &[&WalkSummary]) -> Option<(String, bool)> {
    let first = sums.first()?;
    let shares: Vec<f64> = sums
        .iter()
        .map(|s| s.surface_contact.lifting_force / s.lifting.weight)
        .collect();
    let (lo, hi) = shares
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let (forces_lo, forces_hi) = sums
        .iter()
        .map(|s| s.surface_contact.lifting_force)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let d = first.lifting;
    let mode = first.control_mode.name();
    let acts = hi >= INERT_LIFTING_SHARE;
    let mut text = format!(
        "Controller mode {mode}: lifting force at surface contact {forces_lo:.1}–{forces_hi:.1} N = {:.1}–{:.1} % of the \
         weight ({:.0} N)",
        100.0 * lo,
        100.0 * hi,
        d.weight
    );
    if first.control_mode == super::ControlMode::VisualLifting {
        text += &format!(
            "; leg servo stiffness at the head k_s = {:.0} N/m, design gain k_z* = {:.0} N/m (the designed posture is \
             the loaded equilibrium there; ψ_d sits {:.1} mm above the designed head)",
            d.servo_stiffness,
            d.design_gain,
            1e3 * d.offset
        );
    }
    if acts {
        text.push('.');
    } else {
        text += &format!(
            ". Below {:.0} % of the weight the gain sets cannot differ here: their rows are one walk within \
             round-off, not a factor (the visual_lifting mode is where Eq. 27 acts).",
            100.0 * INERT_LIFTING_SHARE
        );
    }
    Some((text, acts))
}
