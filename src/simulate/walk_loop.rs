//! The walk loop's state and its per-step parts: control, statistics, foot events, fall detection, step
//! completion, output samples. [`super::walk::run`] drives it; every buffer is reserved in [`Walker::new`], so
//! a step allocates nothing.

use super::contact::{ContactModel, FootContact, FootState};
use super::controller::StiffnessMeter;
use super::drm_cache::WalkDrm;
use super::integrator::Plant;
use super::physics::Physics;
use super::record::{SampleMeta, SampleScalars, SampleState, WalkRecord};
use super::summary::{Event, EventKind, FallReason, StepSummary};
use super::walk_controller::WalkController;
use super::walk_state::{fall_points, record_names, Debounce, Stats};
use super::walk_state::{LANDING_TOLERANCE, LIFTOFF_WINDOW, MAX_EVENTS};
use super::{SimulationSpec, WalkInputs};
use crate::dynamics::contact::{Contact, ContactKind, Side};
use crate::dynamics::{com, zmp, Data};
use crate::error::Result;
use crate::gait::plan::{GaitPlan, Phase, PlanSample};
use crate::model::{Foot, Model, NONE};

/// Round-off allowance when comparing the simulated time with planned instants, s.
const TIME_EPS: f64 = 1e-9;

/// The control step's outcome the rest of the step reads.
struct Control {
    /// Index of the plan sample at or before t.
    sample: usize,
    /// Head-tip reference ψ_d (x, z), m.
    head_ref: [f64; 2],
    /// Both feet's contact, `[right, left]`, sensed before the control.
    feet: [FootContact; 2],
}

/// A run in progress.
pub(crate) struct Walker<'a> {
    pub model: &'a Model,
    pub sim: &'a SimulationSpec,
    pub plan: &'a GaitPlan,
    pub plant: Plant,
    /// The engine stepping the plant.
    pub physics: Box<dyn Physics + 'a>,
    /// The controller (plan, PD, feed-forward, visual lifting).
    pub wc: WalkController<'a>,
    pub kpd: StiffnessMeter,
    drm: WalkDrm,
    zdata: Data,
    /// Output every this many integration steps.
    pub every: usize,
    fpoints: Vec<(usize, [f64; 2])>,
    feet: [Foot; 2],
    head_point: usize,
    trunk_body: usize,
    waist: usize,
    standing: f64,
    pitch_limit: f64,
    pub record: WalkRecord,
    pub events: Vec<Event>,
    /// Surface-contact samples `(t, step, drmsi)`.
    pub surface: Vec<(f64, usize, f64)>,
    pub stats: Stats,
    debounce: Debounce,
    pub steps: Vec<StepSummary>,
    next_step_check: usize,
    pub fell: bool,
    pub fall_time: Option<f64>,
    pub fall_reason: Option<FallReason>,
    contacts: [Option<Contact>; 2],
}

impl<'a> Walker<'a> {
    /// Builds the plant, the controller and every buffer for a run of `nsteps` integration steps.
    pub fn new(
        inputs: &WalkInputs<'a>,
        plan: &'a GaitPlan,
        gain: [f64; 3],
        nsteps: usize,
        physics: Box<dyn Physics + 'a>,
    ) -> Result<Self> {
        let (model, sim, file) = (inputs.model, inputs.simulation, inputs.file);
        let n = model.nv;
        let dt = sim.dt;
        let every = ((1.0 / (sim.output_rate * dt)).round() as usize).max(1);
        let nsamples = nsteps / every + 2;
        let contact = ContactModel::new(model, &sim.contact, inputs.terrain);
        let (joints, actuated, points) = record_names(model, &contact);
        let q0 = plan.samples[0].q.clone();
        let plant = Plant::new(model, contact, dt, &q0, &vec![0.0; n]);
        let wc = WalkController::new(inputs, plan, gain)?;
        let use_ff = wc.use_ff;
        let (head_body, head_point) = model.head.expect("walking model has a head");
        let steps = plan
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
        Ok(Walker {
            model,
            sim,
            plan,
            plant,
            physics,
            wc,
            kpd: StiffnessMeter::new(n),
            drm: WalkDrm::new(model, inputs.index, file, inputs.drm),
            zdata: Data::new(model),
            every,
            fpoints: fall_points(model),
            feet: model.feet.expect("walking model has feet"),
            head_point,
            trunk_body: model.parent[head_body],
            waist: (0..n).rfind(|&i| !model.actuated[i]).unwrap_or(0),
            standing: crate::dynamics::standing_height(model),
            pitch_limit: sim.fall.trunk_pitch_deg.to_radians(),
            record: WalkRecord::with_capacity(joints, actuated, points, nsamples),
            events: Vec::with_capacity(MAX_EVENTS),
            surface: Vec::with_capacity(nsamples),
            stats: Stats::new(n, if use_ff { plan.feedforward_base_residual } else { 0.0 }),
            debounce: Debounce::new(),
            steps,
            next_step_check: 0,
            fell: false,
            fall_time: None,
            fall_reason: None,
            contacts: [None; 2],
        })
    }

    /// One integration step's work before the plant advances (`k`: step number, `last`: the final step).
    /// Returns whether a fall is detected now.
    pub fn step(&mut self, k: usize, last: bool) -> Result<bool> {
        let t = self.plant.t;
        let c = self.control(t)?;
        let states = [c.feet[0].state(), c.feet[1].state()];
        self.accumulate();
        self.foot_events(t, states);
        let fall_now = self.detect_fall();
        self.complete_steps(t, &c.feet, fall_now.is_some());
        if k % self.every == 0 || last || fall_now.is_some() {
            self.sample(t, &c, states);
        }
        if let Some((reason, value)) = fall_now {
            self.record_fall(t, reason, value);
        }
        Ok(fall_now.is_some())
    }

    /// The sensed state and contacts, the controller on the plan at t, the engine's forces and accelerations.
    fn control(&mut self, t: f64) -> Result<Control> {
        let model = self.model;
        self.physics.sense(model, &mut self.plant)?;
        let feet = [
            self.plant.contact.foot(Side::Right),
            self.plant.contact.foot(Side::Left),
        ];
        let toe_support = feet.map(|f| matches!(f.kind(), Some(ContactKind::Toe | ContactKind::ToeTip)));
        let p = &self.plant;
        let cs = self.wc.actuate(t, &p.qh, &p.data, toe_support);
        self.physics.evaluate(model, &mut self.plant, &self.wc.act)?;
        Ok(Control {
            sample: cs.sample,
            head_ref: cs.head_ref,
            feet,
        })
    }

    /// Per-step statistics: feed-forward residual, penetration, friction cone, peak torques, work, saturation.
    fn accumulate(&mut self) {
        let (model, plant, s) = (self.model, &self.plant, &mut self.stats);
        if !self.wc.use_ff {
            s.inv.max_feedforward_base_residual = s.inv.max_feedforward_base_residual.max(self.wc.ctrl.base_residual);
        }
        s.inv.max_penetration = s.inv.max_penetration.max(plant.contact.max_penetration());
        s.inv.max_friction_cone_excess = s.inv.max_friction_cone_excess.max(plant.contact.max_cone_violation());
        let dt = self.sim.dt;
        let mut limited = false;
        for j in 0..model.nv {
            if model.actuated[j] {
                s.peak[j] = s.peak[j].max(plant.tau[j].abs());
                let p = plant.tau[j] * plant.v[j];
                s.work_abs += p.abs() * dt;
                s.work_net += p * dt;
                limited |= plant.saturated[j];
            }
        }
        s.torque_limited += limited as usize;
    }

    /// Pushes an event if the buffer has room (it never grows in the loop).
    fn push_event(&mut self, e: Event) {
        if self.events.len() < self.events.capacity() {
            self.events.push(e);
        }
    }

    /// Debounced contact-state events, and the lift-off and touchdown times of the current step's swing foot.
    fn foot_events(&mut self, t: f64, states: [FootState; 2]) {
        for s in 0..2 {
            let Some(ch) = self.debounce.feed(s, states[s], t) else {
                continue;
            };
            self.push_event(Event {
                t: ch.since,
                kind: if ch.to == FootState::Slip {
                    EventKind::Slip
                } else {
                    EventKind::Contact
                },
                foot: Some(ch.side),
                from: Some(ch.from),
                to: Some(ch.to),
                value: 0.0,
                reason: None,
            });
            let step = self
                .plan
                .steps
                .iter()
                .position(|p| p.side == ch.side && ch.since >= p.t_liftoff - LIFTOFF_WINDOW && ch.since < p.t_end);
            if let Some(st) = step {
                let ss = &mut self.steps[st];
                if ch.to == FootState::None && ss.liftoff_time.is_none() {
                    ss.liftoff_time = Some(ch.since);
                } else if ch.from == FootState::None && ss.liftoff_time.is_some() && ss.touchdown_time.is_none() {
                    ss.touchdown_time = Some(ch.since);
                }
            }
        }
        self.debounce.first = false;
    }

    /// A fall now: a non-foot body touching the terrain, the head too low, or the waist or trunk pitched too far.
    fn detect_fall(&self) -> Option<(FallReason, f64)> {
        let (model, plant) = (self.model, &self.plant);
        for &(b, local) in &self.fpoints {
            if plant.contact.terrain.penetration(plant.data.body_point(b, local)).0 > 0.0 {
                return Some((FallReason::BodyContact, b as f64));
            }
        }
        let ph = plant.data.point_position(model, self.head_point);
        let head_above = ph[1] - plant.contact.terrain.height(ph[0]);
        if head_above < self.sim.fall.head_height_fraction * self.standing {
            return Some((FallReason::HeadLow, head_above));
        }
        let mut fall = None;
        for b in [self.waist, self.trunk_body] {
            if b != NONE && plant.data.angle[b].abs() > self.pitch_limit {
                fall = Some((FallReason::TrunkPitch, plant.data.angle[b]));
            }
        }
        fall
    }

    /// Steps whose double support ends by t: completed if the robot stands and the swing foot is down within
    /// [`LANDING_TOLERANCE`] of its planned x.
    fn complete_steps(&mut self, t: f64, feet: &[FootContact; 2], falling: bool) {
        let plan = self.plan;
        while self.next_step_check < plan.steps.len() && t >= plan.steps[self.next_step_check].t_end - TIME_EPS {
            let sp = &plan.steps[self.next_step_check];
            let s = sp.side.index();
            let ankle_x = self.plant.data.origin[self.feet[s].foot][0];
            let ok = !self.fell && !falling && feet[s].any() && (ankle_x - sp.swing.x1).abs() < LANDING_TOLERANCE;
            self.steps[self.next_step_check].landed_x = ankle_x;
            self.steps[self.next_step_check].completed = ok;
            if ok {
                self.push_event(Event {
                    t,
                    kind: EventKind::Step,
                    foot: Some(sp.side),
                    from: None,
                    to: None,
                    value: sp.index as f64,
                    reason: None,
                });
            }
            self.next_step_check += 1;
        }
    }

    /// The ZMP quantities of an output sample: CoP and momentum-rate ZMP on the support plane, the support
    /// interval and the margin (updating the ZMP invariants).
    fn zmp_sample(&mut self, t: f64, ps: &PlanSample, s: &mut SampleScalars) {
        let (model, plant) = (self.model, &self.plant);
        let plane = plant
            .contact
            .terrain
            .height(plant.data.origin[self.feet[ps.support.index()].foot][0]);
        let (cop, _, _) = plant.contact.center_of_pressure(plane);
        let zm = zmp::zmp_from_accelerations(model, &mut self.zdata, &plant.qh, &plant.v, &plant.a, plane)
            .unwrap_or(f64::NAN);
        if cop.is_finite() && zm.is_finite() {
            self.stats.inv.max_zmp_difference = self.stats.inv.max_zmp_difference.max((cop - zm).abs());
        }
        let (lo, hi) = plant.contact.support_interval().unwrap_or((f64::NAN, f64::NAN));
        let margin = (cop - lo).min(hi - cop);
        if margin.is_finite() && margin < self.stats.margin_min {
            self.stats.margin_min = margin;
            self.stats.margin_t = t;
        }
        s.zmp_x = cop;
        s.zmp_momentum_x = zm;
        s.zmp_ref_x = ps.zmp_ref;
        s.zmp_plane_z = plane;
        s.support_min_x = lo;
        s.support_max_x = hi;
        s.zmp_margin = margin;
    }

    /// One output sample into the record: state, torques, contact points, ZMP, CoM, head, DRMSI, foot states.
    fn sample(&mut self, t: f64, c: &Control, states: [FootState; 2]) {
        let (model, plan) = (self.model, self.plan);
        let ps = &plan.samples[c.sample];
        let mut s = SampleScalars::default();
        self.zmp_sample(t, ps, &mut s);
        let plant = &self.plant;
        s.com = com::center_of_mass(model, &plant.data);
        s.head = plant.data.point_position(model, self.head_point);
        s.head_ref = c.head_ref;
        self.kpd.sample(model, &plant.data, ps.support, &self.wc.ctrl);
        s.head_err = self.wc.ctrl.head_error;
        let e = s.head_err[0].hypot(s.head_err[1] - self.wc.ctrl.design.offset); // against the designed head
        self.stats.head_sq += e * e;
        self.stats.head_max = self.stats.head_max.max(e);
        self.stats.head_n += 1;
        let ncont = plant.contact.contact_state(ps.support, &mut self.contacts);
        s.drmsi = if ncont > 0 {
            self.drm.evaluate(model, &self.contacts, &plant.qh)
        } else {
            f64::NAN
        };
        let state = SampleState {
            t,
            q: &plant.q,
            v: &plant.v,
            tau: &plant.tau,
            actuated: &model.actuated,
        };
        let points = plant
            .contact
            .state
            .iter()
            .map(|p| [p.position[0], p.position[1], p.force[0], p.force[1]]);
        let meta = SampleMeta {
            states,
            contacts: self.contacts,
            phase: ps.phase,
            step: ps.step,
            support: ps.support,
        };
        self.record.push(&state, points, &s, meta);
        let (support_state, other_state) = (states[ps.support.index()], states[ps.support.other().index()]);
        if ps.phase == Phase::Single && support_state == FootState::Surface && other_state == FootState::None {
            self.surface.push((t, ps.step, s.drmsi));
        }
    }

    /// Records the first fall (its time, reason and event).
    fn record_fall(&mut self, t: f64, reason: FallReason, value: f64) {
        if self.fell {
            return;
        }
        self.fell = true;
        self.fall_time = Some(t);
        self.fall_reason = Some(reason);
        self.push_event(Event {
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
