//! A whole walking run: gait plan → controller → plant, sampled at the output rate.
//!
//! Per integration step: the plan's joint references (cubic Hermite between plan samples), the contact forces,
//! the controller, the accelerations; statistics (penetration, friction cone, torques, work, slip); contact-state
//! events; fall detection. Per output sample (a row of the [`WalkRecord`]): the state, torques, every contact
//! point's position and force, the ZMP both from the contact forces (centre of pressure) and from the model's
//! momentum rate (RNEA with the simulated accelerations), CoM, head position and error, foot contact states and
//! the DRMSI on the current contact state (one DRM workspace per distinct contact state, all built up front).
//! Nothing is allocated per step: samples and events go into buffers reserved before the loop
//! (`simulate::walk_loop`).
//!
//! A fall is any non-foot body touching the terrain, the head below `fall.head_height_fraction` of the
//! standing height above the terrain under it, or the waist or the trunk link carrying the head pitched beyond
//! `fall.trunk_pitch_deg`. A step counts as completed when, at the end of its double support, the robot has
//! not fallen and the swing foot is on the ground within [`LANDING_TOLERANCE`] of its planned ankle x.

pub use super::record::{SampleMeta, WalkRecord};
pub use super::summary::{DrmsiSummary, Event, EventKind, FallReason, Invariants, Stat, StepSummary, WalkSummary};
use super::walk_loop::Walker;
pub use super::walk_state::{EVENT_DEBOUNCE, LANDING_TOLERANCE, LIFTOFF_WINDOW, MAX_EVENTS};
use super::WalkInputs;
use crate::dynamics::contact::Contact;
use crate::error::{Error, Result};
use crate::gait::plan::GaitPlan;
use crate::posture::PostureSpec;

/// The ZMP margin after a touchdown is left out of `zmp_margin_min_settled` for this long, s.
pub const TOUCHDOWN_TRANSIENT: f64 = 0.02;
/// The progress callback is called every this many integration steps.
pub const PROGRESS_EVERY: usize = 1000;
/// What the gain means, echoed in each run's summary.
const GAIN_NOTE: &str =
    "K_p = diag[k_x, k_y, k_z] on the head position error (N/m); k_y (lateral) has no effect in the sagittal plane";

/// One run's output.
#[derive(Clone, Debug)]
pub struct WalkResult {
    /// The run's figures (`summary.json`).
    pub summary: WalkSummary,
    /// Every output sample.
    pub record: WalkRecord,
    /// Contact changes, slips, completed steps and the fall, in time order.
    pub events: Vec<Event>,
}

impl WalkResult {
    /// Number of output samples.
    pub fn samples(&self) -> usize {
        self.record.len()
    }
}

/// Builds the gait plan for a posture (shared by every gain set); the posture is checked against the model.
/// The gait and simulation sections are validated where they are loaded ([`super::SimulationSpec::validate`],
/// [`crate::gait::GaitSpec::validate`]).
pub fn prepare(inputs: &WalkInputs, posture: &PostureSpec) -> Result<GaitPlan> {
    posture.validate(inputs.model, inputs.file, "posture")?;
    GaitPlan::build(inputs.model, inputs.gait, inputs.terrain, posture, inputs.file)
}

/// Whether the gait planner accepts configuration `q` (model order) standing on `contacts`: `Ok`, or the
/// planner's error as text (the test [`crate::optimize::Optimization::choose`] applies to the optimiser's starts).
pub fn plannable(inputs: &WalkInputs, q: &[f64], contacts: &[Contact]) -> std::result::Result<(), String> {
    let posture = crate::posture::posture_from_q(inputs.model, q, contacts);
    prepare(inputs, &posture).map(|_| ()).map_err(|e| e.to_string())
}

/// Runs one walk with visual-lifting gain `gain` (K_p = diag[k_x, k_y, k_z], N/m, Eq. 27) on a prepared plan.
/// `progress(t, duration)` (s) is called every [`PROGRESS_EVERY`] steps. Errors: an invalid gain, or a
/// numerical blow-up (naming the time and the state).
pub fn run(
    inputs: &WalkInputs,
    plan: &GaitPlan,
    gain: [f64; 3],
    progress: &mut dyn FnMut(f64, f64),
) -> Result<WalkResult> {
    run_with(inputs, plan, gain, Box::new(super::physics::Native), progress)
}

/// [`run`] on the engine `physics` (our plant: [`super::physics::Native`]; MuJoCo: `simulate::mujoco`).
pub fn run_with<'a>(
    inputs: &WalkInputs<'a>,
    plan: &'a GaitPlan,
    gain: [f64; 3],
    physics: Box<dyn super::physics::Physics + 'a>,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<WalkResult> {
    let started = std::time::Instant::now();
    if gain.iter().any(|g| !g.is_finite() || *g < 0.0) {
        return Err(Error::invalid(
            inputs.file,
            "--gain",
            format!("must be three finite gains ≥ 0 N/m (got {gain:?})"),
        ));
    }
    let sim = inputs.simulation;
    let duration = if sim.duration > 0.0 {
        sim.duration
    } else {
        plan.duration
    };
    let nsteps = (duration / sim.dt).round() as usize;
    let mut w = Walker::new(inputs, plan, gain, nsteps, physics)?;
    for k in 0..=nsteps {
        let falling = w.step(k, k == nsteps)?;
        if (falling && sim.fall.stop) || k == nsteps {
            break;
        }
        w.physics.advance(inputs.model, &mut w.plant)?;
        if k % PROGRESS_EVERY == 0 {
            progress(w.plant.t, duration);
        }
    }
    progress(w.plant.t, duration);
    Ok(finish(w, gain, started.elapsed().as_secs_f64()))
}

/// DRMSI at the middle sample of each single-support phase's surface contact, `[t, drmsi]`.
fn surface_by_step(surface: &[(f64, usize, f64)]) -> Vec<[f64; 2]> {
    let mut by_step = Vec::new();
    let mut k = 0;
    while k < surface.len() {
        let step = surface[k].1;
        let end = surface[k..]
            .iter()
            .position(|s| s.1 != step)
            .map(|p| k + p)
            .unwrap_or(surface.len());
        let mid = surface[(k + end) / 2];
        if mid.2.is_finite() {
            by_step.push([mid.0, mid.2]);
        }
        k = end;
    }
    by_step
}

/// Smallest ZMP margin over the samples outside [`TOUCHDOWN_TRANSIENT`] after each touchdown (a contact event
/// from `none`), m (NaN when none).
fn settled_margin(rec: &WalkRecord, events: &[Event]) -> f64 {
    let touchdowns: Vec<f64> = events
        .iter()
        .filter(|e| e.kind == EventKind::Contact && e.from == Some(super::contact::FootState::None))
        .map(|e| e.t)
        .collect();
    let settled = (0..rec.len()).filter(|&i| {
        let t = rec.t[i];
        !touchdowns.iter().any(|&td| t >= td && t < td + TOUCHDOWN_TRANSIENT)
    });
    Stat::of(settled.map(|i| rec.scalars(i).zmp_margin)).min
}

/// The run's summary from the loop's statistics and record (`wall`: wall-clock time of the run, s).
fn finish(mut w: Walker, gain: [f64; 3], wall: f64) -> WalkResult {
    w.record.head_setpoint_offset = w.wc.ctrl.design.offset;
    let (model, plan, sim) = (w.model, w.plan, w.sim);
    let rec = &w.record;
    let s = &w.stats;
    let peak_torques = (0..model.nv)
        .filter(|&j| model.actuated[j])
        .map(|j| (model.joint_name[j].clone(), s.peak[j]))
        .collect();
    let count = |kind| w.events.iter().filter(|e| e.kind == kind).count();
    let summary = WalkSummary {
        label: gain_label(gain),
        engine: w.physics.name(),
        gain,
        gain_note: GAIN_NOTE,
        duration_planned: plan.duration,
        duration_simulated: w.plant.t,
        dt: sim.dt,
        output_rate: 1.0 / (w.every as f64 * sim.dt),
        steps_planned: plan.steps.len(),
        steps_completed: w.steps.iter().filter(|s| s.completed).count(),
        steps: w.steps.clone(),
        fell: w.fell,
        fall_time: w.fall_time,
        fall_reason: w.fall_reason,
        drmsi: DrmsiSummary {
            all: Stat::of((0..rec.len()).map(|i| rec.scalars(i).drmsi)),
            surface_contact: Stat::of(w.surface.iter().map(|s| s.2)),
            surface_contact_by_step: surface_by_step(&w.surface),
        },
        head_error_rms: if s.head_n > 0 {
            (s.head_sq / s.head_n as f64).sqrt()
        } else {
            f64::NAN
        },
        head_error_max: s.head_max,
        zmp_margin_min: s.margin_min,
        zmp_margin_min_time: s.margin_t,
        zmp_margin_min_settled: settled_margin(rec, &w.events),
        landing_error_max: w
            .steps
            .iter()
            .map(|s| (s.landed_x - s.planned_x).abs())
            .filter(|e| e.is_finite())
            .fold(0.0, f64::max),
        peak_torques,
        torque_limited_steps: s.torque_limited,
        mechanical_work_absolute: s.work_abs,
        mechanical_work_net: s.work_net,
        slip_distance: w.plant.contact.slip_distance(),
        slip_events: count(EventKind::Slip),
        contact_events: count(EventKind::Contact),
        invariants: s.inv.clone(),
        control_mode: sim.control.mode,
        head_vertical_stiffness_pd: w.kpd.mean(),
        lifting: w.wc.ctrl.design,
        surface_contact: super::lifting::surface_means(model, rec, gain),
        wall_time: wall,
        real_time_factor: if wall > 0.0 { w.plant.t / wall } else { f64::INFINITY },
    };
    WalkResult {
        summary,
        record: w.record,
        events: w.events,
    }
}

/// `kp_20_290_1000` for K_p = diag[20, 290, 1000]; a gain below 1e-4 (not 0) in exponent form, `kp_20_290_1e-300`.
pub fn gain_label(g: [f64; 3]) -> String {
    // Rust's shortest round-trip forms: `20` for 20.0, every distinct gain a distinct label (no integer cast). The
    // plain form of a tiny gain has hundreds of digits (1e-300 made a file name too long for the file system);
    // the exponent form has an `e`, which no plain form has, so the two never give the same label.
    let f = |v: f64| {
        if v != 0.0 && v.abs() < 1e-4 {
            format!("{v:e}")
        } else {
            format!("{}", v + 0.0)
        }
    };
    format!("kp_{}_{}_{}", f(g[0]), f(g[1]), f(g[2]))
}
