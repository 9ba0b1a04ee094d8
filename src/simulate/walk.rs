//! A whole walking run: gait plan → controller → plant, sampled at the output rate.
//!
//! Per integration step: the plan's joint references (cubic Hermite between plan samples), the contact forces,
//! the controller, the accelerations; statistics (penetration, friction cone, torques, work, slip); contact-state
//! events; fall detection. Per output sample: the state, torques, every contact point's position and force, the
//! ZMP both from the contact forces (centre of pressure) and from the model's momentum rate (RNEA with the
//! simulated accelerations), CoM, head position and error, foot contact states and the DRMSI on the current
//! contact state (one [`DrmWorkspace`] per distinct contact state, all built up front). Nothing is allocated per
//! step: samples and events go into buffers reserved before the loop.
//!
//! A fall is any non-foot body touching the terrain, the head below `fall.head_height_fraction` of the
//! standing height above the terrain under it, or the waist or the trunk link carrying the head pitched beyond
//! `fall.trunk_pitch_deg`. A step counts as completed when, at the end of its double support, the robot has
//! not fallen and the swing foot is on the ground within 5 cm of its planned ankle x.

use super::contact::{ContactModel, FootState};
use super::controller::{Controller, Targets};
use super::integrator::{Actuation, Plant};
use super::SimulationSpec;
use crate::dynamics::contact::{Contact, ContactKind, Side};
use crate::dynamics::{com, zmp, Data};
use crate::error::{Error, Result};
use crate::gait::plan::{GaitPlan, Phase};
use crate::manipulability::DrmWorkspace;
use crate::model::{Model, NONE};
use crate::problem::{PostureSpec, Problem};
use serde::Serialize;
use std::collections::BTreeMap;

/// A foot-state change is reported once it has lasted this long (contact chatter at touchdown is filtered), s.
pub const EVENT_DEBOUNCE: f64 = 0.002;

/// Non-numeric data of one output sample.
#[derive(Clone, Copy, Debug)]
pub struct SampleMeta {
    pub states: [FootState; 2],
    /// The DRM contact state (support first).
    pub contacts: [Option<Contact>; 2],
    pub phase: Phase,
    pub step: usize,
    pub support: Side,
}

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

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Event {
    pub t: f64,
    pub kind: EventKind,
    pub foot: Option<Side>,
    pub from: Option<FootState>,
    pub to: Option<FootState>,
    /// Step index for `step`, the offending value for `fall` (body index, head height m, pitch rad).
    pub value: f64,
    pub reason: Option<FallReason>,
}

impl Serialize for FootState {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// Summary of one step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepSummary {
    pub index: usize,
    pub foot: Side,
    pub planned_x: f64,
    /// Ankle x of the swing foot at the end of the step, m.
    pub landed_x: f64,
    pub liftoff_time: Option<f64>,
    pub touchdown_time: Option<f64>,
    pub completed: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Stat {
    pub mean: f64,
    pub min: f64,
    pub max: f64,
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
    pub label: String,
    /// Visual-lifting gain K_p = diag[k_x, k_y, k_z], N/m.
    pub gain: [f64; 3],
    pub gain_note: &'static str,
    pub duration_planned: f64,
    pub duration_simulated: f64,
    pub dt: f64,
    pub output_rate: f64,
    pub steps_planned: usize,
    pub steps_completed: usize,
    pub steps: Vec<StepSummary>,
    pub fell: bool,
    pub fall_time: Option<f64>,
    pub fall_reason: Option<FallReason>,
    pub drmsi: DrmsiSummary,
    /// Head-tip position error |ψ_d − ψ| over the output samples, m.
    pub head_error_rms: f64,
    pub head_error_max: f64,
    /// Smallest distance of the ZMP (CoP of the contact forces) inside the support interval, m, and when.
    pub zmp_margin_min: f64,
    pub zmp_margin_min_time: f64,
    /// Peak |τ| per actuated joint, N·m.
    pub peak_torques: BTreeMap<String, f64>,
    /// Integration steps with some joint at its torque limit.
    pub torque_limited_steps: usize,
    /// ∫ Σ|τ_i q̇_i| dt and ∫ Σ τ_i q̇_i dt over the actuated joints, J.
    pub mechanical_work_absolute: f64,
    pub mechanical_work_net: f64,
    /// Total sliding distance of the contact points (friction anchors dragged), m.
    pub slip_distance: f64,
    pub slip_events: usize,
    pub contact_events: usize,
    pub invariants: Invariants,
    /// `simulation.control.mode`.
    pub control_mode: super::ControlMode,
    /// Effective vertical stiffness of the joint PD at the head tip, k_PD,z = 1/C_zz, C = J_h K⁻¹ J_hᵀ over the
    /// support chain with the support foot fixed (K = diag kp), mean over the output samples, N/m. Compare with
    /// k_z: the lifting gain changes the head height only when the two are of the same order.
    pub head_vertical_stiffness_pd: f64,
    /// Means over the surface-contact samples (head error, sag, waist height, DRMSI).
    pub surface_contact: super::lifting::SurfaceMeans,
    /// Wall-clock time of the run and simulated seconds per wall second.
    pub wall_time: f64,
    pub real_time_factor: f64,
}

/// One run's output.
#[derive(Clone, Debug)]
pub struct WalkResult {
    pub summary: WalkSummary,
    /// CSV column names of the numeric part of a sample.
    pub columns: Vec<String>,
    /// Numeric samples, row-major, `columns.len()` per row.
    pub rows: Vec<f64>,
    pub meta: Vec<SampleMeta>,
    pub events: Vec<Event>,
}

impl WalkResult {
    pub fn samples(&self) -> usize {
        self.meta.len()
    }
    /// Value of column `name` in sample `i` (panics on an unknown column; for tests and reports).
    pub fn value(&self, i: usize, name: &str) -> f64 {
        let c = self.column(name).unwrap_or_else(|| panic!("no column {name}"));
        self.rows[i * self.columns.len() + c]
    }
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

/// Validates the gait and simulation sections and builds the gait plan for a posture (shared by every gain set).
pub fn prepare(problem: &Problem, posture: &PostureSpec) -> Result<GaitPlan> {
    let s = &problem.spec;
    s.simulation.validate(&problem.file)?;
    s.gait.validate(&problem.file)?;
    posture.validate(&problem.model, &problem.file, "posture")?;
    GaitPlan::build(&problem.model, &s.gait, &s.terrain, posture, &problem.file)
}

/// DRMSI workspaces for every contact state (support side × support kind × other foot's kind or none).
struct DrmCache {
    ws: Vec<Option<DrmWorkspace>>,
}

const KINDS: [ContactKind; 4] = [
    ContactKind::Surface,
    ContactKind::Toe,
    ContactKind::ToeTip,
    ContactKind::Heel,
];

fn kind_index(k: ContactKind) -> usize {
    KINDS.iter().position(|x| *x == k).unwrap_or(0)
}

impl DrmCache {
    fn new(problem: &Problem) -> Self {
        let mut ws = Vec::with_capacity(40);
        for side in [Side::Right, Side::Left] {
            for k0 in KINDS {
                for k1 in [None, Some(KINDS[0]), Some(KINDS[1]), Some(KINDS[2]), Some(KINDS[3])] {
                    let mut c = vec![Contact { side, kind: k0 }];
                    if let Some(k) = k1 {
                        c.push(Contact {
                            side: side.other(),
                            kind: k,
                        });
                    }
                    ws.push(DrmWorkspace::new(&problem.model, &problem.spec.index, &c, &problem.file).ok());
                }
            }
        }
        DrmCache { ws }
    }

    fn key(c: &[Option<Contact>; 2]) -> Option<usize> {
        let c0 = c[0]?;
        let side = if c0.side == Side::Right { 0 } else { 1 };
        let other = c[1].map(|k| kind_index(k.kind) + 1).unwrap_or(0);
        Some(side * 20 + kind_index(c0.kind) * 5 + other)
    }

    fn evaluate(&mut self, model: &Model, c: &[Option<Contact>; 2], q: &[f64]) -> f64 {
        match Self::key(c).and_then(|k| self.ws[k].as_mut()) {
            Some(ws) => ws.evaluate(model, q).unwrap_or(f64::NAN),
            None => f64::NAN,
        }
    }
}

/// Column names of a sample.
fn columns(model: &Model, contact: &ContactModel) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    for j in &model.joint_name {
        c.push(format!("q_{j}"));
    }
    for j in &model.joint_name {
        c.push(format!("qd_{j}"));
    }
    for (i, j) in model.joint_name.iter().enumerate() {
        if model.actuated[i] {
            c.push(format!("tau_{j}"));
        }
    }
    for p in &contact.points {
        for s in ["x", "z", "fx", "fz"] {
            c.push(format!("{}_{s}", p.name));
        }
    }
    for s in [
        "zmp_x",
        "zmp_momentum_x",
        "zmp_ref_x",
        "zmp_plane_z",
        "support_min_x",
        "support_max_x",
        "zmp_margin",
        "com_x",
        "com_z",
        "head_x",
        "head_z",
        "head_ref_x",
        "head_ref_z",
        "head_err_x",
        "head_err_z",
        "drmsi",
    ] {
        c.push(s.to_string());
    }
    c
}

/// Points checked for "a non-foot body touches the terrain": the origin and tip of every real body other than
/// the feet and toes.
fn fall_points(model: &Model) -> Vec<(usize, [f64; 2])> {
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

/// Runs one walk with visual-lifting gain `gain` on a prepared plan. `progress(t, duration)` is called every
/// 1000 steps. Errors: invalid settings, or a numerical blow-up (naming the time and the state).
pub fn run(
    problem: &Problem,
    plan: &GaitPlan,
    gain: [f64; 3],
    progress: &mut dyn FnMut(f64, f64),
) -> Result<WalkResult> {
    let started = std::time::Instant::now();
    let model = &problem.model;
    let file = &problem.file;
    let sim: &SimulationSpec = &problem.spec.simulation;
    sim.validate(file)?;
    if gain.iter().any(|g| !g.is_finite() || *g < 0.0) {
        return Err(Error::invalid(
            file,
            "--gain",
            format!("must be three finite gains ≥ 0 N/m (got {gain:?})"),
        ));
    }
    let n = model.nv;
    let dt = sim.dt;
    let duration = if sim.duration > 0.0 {
        sim.duration
    } else {
        plan.duration
    };
    let nsteps = (duration / dt).round() as usize;
    let every = ((1.0 / (sim.output_rate * dt)).round() as usize).max(1);
    let nsamples = nsteps / every + 2;
    let contact = ContactModel::new(model, &sim.contact, &problem.spec.terrain);
    let cols = columns(model, &contact);
    let width = cols.len();
    let q0 = plan.samples[0].q.clone();
    let mut plant = Plant::new(model, contact, dt, &q0, &vec![0.0; n]);
    let mut ctrl = Controller::new(model, &sim.control, gain, file)?;
    super::lifting::prepare(&ctrl, file)?;
    let mut kpd = super::lifting::StiffnessMeter::new(n);
    let mut act = Actuation::passive(model);
    let mut drm = DrmCache::new(problem);
    let mut zdata = Data::new(model);
    let mut qref = vec![0.0; n];
    let mut vref = vec![0.0; n];
    let mut tff = vec![0.0; n];
    let use_ff = sim.control.feedforward == super::Feedforward::InverseDynamics;
    let fpoints = fall_points(model);
    let feet = model.feet.expect("walking model has feet");
    let (head_body, head_point) = model.head.expect("walking model has a head");
    let trunk_body = model.parent[head_body];
    let waist = (0..n).rfind(|&i| !model.actuated[i]).unwrap_or(0);
    let standing = crate::dynamics::standing_height(model);
    let pitch_limit = sim.fall.trunk_pitch_deg.to_radians();
    // Buffers (reserved up front: no allocation in the loop).
    let mut rows: Vec<f64> = Vec::with_capacity(nsamples * width);
    let mut meta: Vec<SampleMeta> = Vec::with_capacity(nsamples);
    let mut events: Vec<Event> = Vec::with_capacity(4096);
    let mut surface: Vec<(f64, usize, f64)> = Vec::with_capacity(nsamples);
    let mut peak = vec![0.0_f64; n];
    let (mut work_abs, mut work_net) = (0.0, 0.0);
    let mut torque_limited = 0usize;
    let mut inv = Invariants {
        max_penetration: 0.0,
        max_friction_cone_excess: f64::NEG_INFINITY,
        max_zmp_difference: 0.0,
        max_feedforward_base_residual: if use_ff { plan.feedforward_base_residual } else { 0.0 },
    };
    let (mut head_sq, mut head_max, mut head_n) = (0.0, 0.0_f64, 0usize);
    let (mut margin_min, mut margin_t) = (f64::INFINITY, 0.0);
    // Debounced foot states for events.
    let mut stable = [FootState::None; 2];
    let mut candidate = [FootState::None; 2];
    let mut since = [0.0; 2];
    let mut first = true;
    // Steps.
    let mut steps: Vec<StepSummary> = plan
        .steps
        .iter()
        .map(|s| StepSummary {
            index: s.index,
            foot: s.side,
            planned_x: s.swing.x1,
            landed_x: f64::NAN,
            liftoff_time: None,
            touchdown_time: None,
            completed: false,
        })
        .collect();
    let mut next_step_check = 0usize;
    let (mut fell, mut fall_time, mut fall_reason) = (false, None, None);
    let mut contacts = [None; 2];
    for k in 0..=nsteps {
        let t = plant.t;
        let i = plan.reference(t, &mut qref, &mut vref);
        let ps = &plan.samples[i];
        let head_ref = plan.head(t);
        if use_ff {
            plan.feedforward(t, &mut tff);
        }
        let targets = Targets {
            q_ref: &qref,
            v_ref: &vref,
            head: head_ref,
            support: ps.support,
            weights: plan.weights(t),
            tau_ff: use_ff.then_some(&tff[..]),
        };
        plant.sense(model);
        let fc = [plant.contact.foot(Side::Right), plant.contact.foot(Side::Left)];
        let states = [fc[0].state(), fc[1].state()];
        let toe_support = [
            matches!(fc[0].kind(), Some(ContactKind::Toe | ContactKind::ToeTip)),
            matches!(fc[1].kind(), Some(ContactKind::Toe | ContactKind::ToeTip)),
        ];
        ctrl.compute(model, &plant.qh, &plant.data, &targets, toe_support, &mut act);
        plant.evaluate(model, &act);
        if !use_ff {
            inv.max_feedforward_base_residual = inv.max_feedforward_base_residual.max(ctrl.base_residual);
        }
        // Statistics.
        inv.max_penetration = inv.max_penetration.max(plant.contact.max_penetration());
        inv.max_friction_cone_excess = inv.max_friction_cone_excess.max(plant.contact.max_cone_violation());
        let mut limited = false;
        for j in 0..n {
            if model.actuated[j] {
                peak[j] = peak[j].max(plant.tau[j].abs());
                let p = plant.tau[j] * plant.v[j];
                work_abs += p.abs() * dt;
                work_net += p * dt;
                limited |= plant.saturated[j];
            }
        }
        torque_limited += limited as usize;
        // Events (debounced).
        for s in 0..2 {
            if first {
                stable[s] = states[s];
                candidate[s] = states[s];
            }
            if states[s] != candidate[s] {
                candidate[s] = states[s];
                since[s] = t;
            }
            if candidate[s] != stable[s] && t - since[s] >= EVENT_DEBOUNCE - 1e-12 {
                let side = if s == 0 { Side::Right } else { Side::Left };
                let kind = if candidate[s] == FootState::Slip {
                    EventKind::Slip
                } else {
                    EventKind::Contact
                };
                if events.len() < events.capacity() {
                    events.push(Event {
                        t: since[s],
                        kind,
                        foot: Some(side),
                        from: Some(stable[s]),
                        to: Some(candidate[s]),
                        value: 0.0,
                        reason: None,
                    });
                }
                // Lift-off and touchdown of the current step's swing foot.
                if let Some(st) = plan
                    .steps
                    .iter()
                    .position(|p| p.side == side && since[s] >= p.t_liftoff - 0.2 && since[s] < p.t_end)
                {
                    let ss = &mut steps[st];
                    if candidate[s] == FootState::None && ss.liftoff_time.is_none() {
                        ss.liftoff_time = Some(since[s]);
                    } else if stable[s] == FootState::None && ss.liftoff_time.is_some() && ss.touchdown_time.is_none() {
                        ss.touchdown_time = Some(since[s]);
                    }
                }
                stable[s] = candidate[s];
            }
        }
        first = false;
        // Fall detection.
        let mut fall_now = None;
        for &(b, local) in &fpoints {
            if plant.contact.terrain.penetration(plant.data.body_point(b, local)).0 > 0.0 {
                fall_now = Some((FallReason::BodyContact, b as f64));
                break;
            }
        }
        let ph = plant.data.point_position(model, head_point);
        let head_above = ph[1] - plant.contact.terrain.height(ph[0]);
        if fall_now.is_none() && head_above < sim.fall.head_height_fraction * standing {
            fall_now = Some((FallReason::HeadLow, head_above));
        }
        if fall_now.is_none() {
            for b in [waist, trunk_body] {
                if b != NONE && plant.data.angle[b].abs() > pitch_limit {
                    fall_now = Some((FallReason::TrunkPitch, plant.data.angle[b]));
                }
            }
        }
        // Step completion.
        while next_step_check < plan.steps.len() && t >= plan.steps[next_step_check].t_end - 1e-9 {
            let sp = &plan.steps[next_step_check];
            let s = sp.side.index();
            let ankle_x = plant.data.origin[feet[s].foot][0];
            let ok = !fell && fall_now.is_none() && fc[s].any() && (ankle_x - sp.swing.x1).abs() < 0.05;
            steps[next_step_check].landed_x = ankle_x;
            steps[next_step_check].completed = ok;
            if ok && events.len() < events.capacity() {
                events.push(Event {
                    t,
                    kind: EventKind::Step,
                    foot: Some(sp.side),
                    from: None,
                    to: None,
                    value: sp.index as f64,
                    reason: None,
                });
            }
            next_step_check += 1;
        }
        // Output sample.
        let last = k == nsteps || fall_now.is_some();
        if k % every == 0 || last {
            let base = rows.len();
            rows.push(t);
            rows.extend_from_slice(&plant.q);
            rows.extend_from_slice(&plant.v);
            for j in 0..n {
                if model.actuated[j] {
                    rows.push(plant.tau[j]);
                }
            }
            for st in &plant.contact.state {
                rows.extend_from_slice(&[st.position[0], st.position[1], st.force[0], st.force[1]]);
            }
            let plane = plant
                .contact
                .terrain
                .height(plant.data.origin[feet[ps.support.index()].foot][0]);
            let (cop, _, _) = plant.contact.center_of_pressure(plane);
            let zm = zmp::zmp_from_accelerations(model, &mut zdata, &plant.qh, &plant.v, &plant.a, plane)
                .unwrap_or(f64::NAN);
            if cop.is_finite() && zm.is_finite() {
                inv.max_zmp_difference = inv.max_zmp_difference.max((cop - zm).abs());
            }
            let (lo, hi) = plant.contact.support_interval().unwrap_or((f64::NAN, f64::NAN));
            let margin = (cop - lo).min(hi - cop);
            if margin.is_finite() && margin < margin_min {
                margin_min = margin;
                margin_t = t;
            }
            let c = com::center_of_mass(model, &plant.data);
            kpd.sample(model, &plant.data, ps.support, &ctrl);
            let he = ctrl.head_error;
            let e = (he[0] * he[0] + he[1] * he[1]).sqrt();
            head_sq += e * e;
            head_max = head_max.max(e);
            head_n += 1;
            let ncont = plant.contact.contact_state(ps.support, &mut contacts);
            let d = if ncont > 0 {
                drm.evaluate(model, &contacts, &plant.qh)
            } else {
                f64::NAN
            };
            rows.extend_from_slice(&[
                cop,
                zm,
                ps.zmp_ref,
                plane,
                lo,
                hi,
                margin,
                c[0],
                c[1],
                ph[0],
                ph[1],
                head_ref[0],
                head_ref[1],
                he[0],
                he[1],
                d,
            ]);
            debug_assert_eq!(rows.len() - base, width);
            let support_state = states[ps.support.index()];
            let other_state = states[ps.support.other().index()];
            if ps.phase == Phase::Single && support_state == FootState::Surface && other_state == FootState::None {
                surface.push((t, ps.step, d));
            }
            meta.push(SampleMeta {
                states,
                contacts,
                phase: ps.phase,
                step: ps.step,
                support: ps.support,
            });
        }
        if let Some((reason, value)) = fall_now {
            if !fell {
                fell = true;
                fall_time = Some(t);
                fall_reason = Some(reason);
                if events.len() < events.capacity() {
                    events.push(Event {
                        t,
                        kind: EventKind::Fall,
                        foot: None,
                        from: None,
                        to: None,
                        value,
                        reason: Some(reason),
                    });
                }
            }
            if sim.fall.stop {
                break;
            }
        }
        if k == nsteps {
            break;
        }
        plant.advance(model)?;
        if k % 1000 == 0 {
            progress(plant.t, duration);
        }
    }
    progress(plant.t, duration);
    // Summary.
    let width = cols.len();
    let dcol = cols.iter().position(|c| c == "drmsi").unwrap_or(0);
    let all = Stat::of((0..meta.len()).map(|i| rows[i * width + dcol]));
    let surface_stat = Stat::of(surface.iter().map(|s| s.2));
    let mut by_step: Vec<[f64; 2]> = Vec::new();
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
    let peak_torques = (0..n)
        .filter(|&j| model.actuated[j])
        .map(|j| (model.joint_name[j].clone(), peak[j]))
        .collect();
    let contact_events = events.iter().filter(|e| e.kind == EventKind::Contact).count();
    let slip_events = events.iter().filter(|e| e.kind == EventKind::Slip).count();
    let wall = started.elapsed().as_secs_f64();
    let summary = WalkSummary {
        label: gain_label(gain),
        gain,
        gain_note: "K_p = diag[k_x, k_y, k_z] on the head position error (N/m); k_y (lateral) has no effect in the sagittal plane",
        duration_planned: plan.duration,
        duration_simulated: plant.t,
        dt,
        output_rate: 1.0 / (every as f64 * dt),
        steps_planned: plan.steps.len(),
        steps_completed: steps.iter().filter(|s| s.completed).count(),
        steps,
        fell,
        fall_time,
        fall_reason,
        drmsi: DrmsiSummary {
            all,
            surface_contact: surface_stat,
            surface_contact_by_step: by_step,
        },
        head_error_rms: if head_n > 0 { (head_sq / head_n as f64).sqrt() } else { f64::NAN },
        head_error_max: head_max,
        zmp_margin_min: margin_min,
        zmp_margin_min_time: margin_t,
        peak_torques,
        torque_limited_steps: torque_limited,
        mechanical_work_absolute: work_abs,
        mechanical_work_net: work_net,
        slip_distance: plant.contact.slip_distance(),
        slip_events,
        contact_events,
        invariants: inv,
        control_mode: sim.control.mode,
        head_vertical_stiffness_pd: kpd.mean(),
        surface_contact: super::lifting::SurfaceMeans::default(),
        wall_time: wall,
        real_time_factor: if wall > 0.0 { plant.t / wall } else { f64::INFINITY },
    };
    let mut r = WalkResult {
        summary,
        columns: cols,
        rows,
        meta,
        events,
    };
    r.summary.surface_contact = super::lifting::surface_means(model, &r);
    Ok(r)
}

/// `kp_20_290_1000` for K_p = diag[20, 290, 1000].
pub fn gain_label(g: [f64; 3]) -> String {
    // Rust's shortest round-trip form: `20` for 20.0, every distinct gain a distinct label (no integer cast).
    let f = |v: f64| format!("{}", v + 0.0);
    format!("kp_{}_{}_{}", f(g[0]), f(g[1]), f(g[2]))
}
