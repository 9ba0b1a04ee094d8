//! Compliant foot–terrain contact.
//!
//! Every foot contact point of the model (heel and ball on the foot, toe tip on the toe segment, per foot) is
//! tested against the terrain (flat, or a ladder with vertical risers). Geometry: the terrain is the solid
//! `z < h(x)`; a point inside it has a penetration depth `d` (distance to the nearest surface: the tread above
//! it or the face of a riser) and an outward unit normal `n` ((0, 1) on a tread, (±1, 0) on a riser face).
//!
//! Normal law (spring–damper): `N = max(0, k·d + c·ḋ)`, `ḋ = −v·n`; N ≥ 0 always (no pulling).
//!
//! Friction: regularised Coulomb of the elastic–plastic kind. At touchdown a point gets an anchor; while it
//! sticks, a tangential spring–damper holds it there, `F_t = −k_t·δ − c_t·v_t` with δ the tangential offset from
//! the anchor. The force is clamped, `|F_t| ≤ μ·N` always; when the clamp is active the anchor is dragged along
//! so that the spring alone gives the clamped force, i.e. the point slides with Coulomb friction. Unlike the
//! velocity-regularised law `μN·tanh(v/ε)` this does not creep under a steady tangential load (a standing
//! robot does not drift) while still allowing slip. A point is reported as slipping when its tangential speed
//! exceeds `slip_speed`; the distance its anchor has been dragged is its slip distance.
//!
//! Per-foot contact state ([`FootState`]): none, heel (heel only), toe (ball and/or toe tip without the
//! heel), surface (heel and a front point), slip (any point of the foot in contact and slipping).

use super::ContactSpec;
use crate::dynamics::contact::{Contact, ContactKind, Side};
use crate::dynamics::{kinematics, Data, Force};
use crate::model::Model;
use crate::terrain::{TerrainGeometry, TerrainSpec};

/// Which point of a foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointRole {
    /// The heel, on the foot body.
    Heel,
    /// The ball, on the foot body at the toe joint.
    Ball,
    /// The toe tip, on the toe segment (or on the foot of a rigid foot).
    ToeTip,
}

/// A foot contact point of the model.
#[derive(Clone, Debug)]
pub struct ContactPoint {
    /// Index into `model.points`.
    pub point: usize,
    /// The body (dof index) carrying it.
    pub body: usize,
    /// `[x, z]` in the body frame, m.
    pub local: [f64; 2],
    /// The foot it belongs to.
    pub side: Side,
    /// Which point of the foot.
    pub role: PointRole,
    /// The model's point name.
    pub name: String,
}

/// State and result of one contact point at the last evaluation (world frame).
#[derive(Clone, Copy, Debug, Default)]
pub struct PointState {
    /// World position `[x, z]`, m.
    pub position: [f64; 2],
    /// World velocity `[ẋ, ż]`, m/s.
    pub velocity: [f64; 2],
    /// Penetration depth, m (≤ 0 when outside the terrain).
    pub depth: f64,
    /// Outward surface normal at the nearest surface point.
    pub normal: [f64; 2],
    /// Contact force on the robot, N (world x, z).
    pub force: [f64; 2],
    /// Normal force N ≥ 0, N.
    pub normal_force: f64,
    /// Signed tangential force along the tangent `(n_z, −n_x)`, N.
    pub tangential_force: f64,
    /// Tangential speed, m/s.
    pub tangential_speed: f64,
    /// The normal force is positive (N > 0).
    pub in_contact: bool,
    /// In contact and sliding faster than `slip_speed`.
    pub slipping: bool,
    /// The friction clamp |F_t| = μN was active.
    pub saturated: bool,
    /// Total distance the friction anchor has been dragged (slip distance), m.
    pub slide: f64,
    anchor: [f64; 2],
    anchored: bool,
}

/// Contact state of one foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FootState {
    /// No point in contact.
    #[default]
    None,
    /// The heel only.
    Heel,
    /// The ball and/or toe tip without the heel.
    Toe,
    /// The heel and a front point.
    Surface,
    /// Any point of the foot in contact and slipping.
    Slip,
}

impl FootState {
    /// The state's name in outputs: `none`, `heel`, `toe`, `surface`, `slip`.
    pub fn name(self) -> &'static str {
        match self {
            FootState::None => "none",
            FootState::Heel => "heel",
            FootState::Toe => "toe",
            FootState::Surface => "surface",
            FootState::Slip => "slip",
        }
    }
}

/// Geometric contact kind of a foot (what the DRMSI contact state uses), independent of slipping.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FootContact {
    /// The heel is in contact.
    pub heel: bool,
    /// The ball is in contact.
    pub ball: bool,
    /// The toe tip is in contact.
    pub toe_tip: bool,
    /// A point of the foot in contact slips.
    pub slipping: bool,
    /// Sum of the normal forces of the foot's points, N.
    pub load: f64,
    /// A rigid foot (no toe segment: every point on the foot body), where ball and toe tip together hold the
    /// foot flat, a surface contact.
    pub rigid: bool,
}

impl FootContact {
    /// Some point of the foot is in contact.
    pub fn any(&self) -> bool {
        self.heel || self.ball || self.toe_tip
    }

    /// The reported state: slip dominates, then the geometric state.
    pub fn state(&self) -> FootState {
        if !self.any() {
            FootState::None
        } else if self.slipping {
            FootState::Slip
        } else if self.heel && (self.ball || self.toe_tip) {
            FootState::Surface
        } else if self.heel {
            FootState::Heel
        } else {
            FootState::Toe
        }
    }

    /// The matching DRM contact kind ([`ContactKind`]): surface (heel and a front point), heel, toe (ball and
    /// toe tip: the toe segment flat, the foot rolling on it; on a rigid foot the foot flat, surface) or toe tip (toe tip, or the ball alone — the
    /// nearest available point contact). `None` without contact.
    pub fn kind(&self) -> Option<ContactKind> {
        if !self.any() {
            None
        } else if self.heel && (self.ball || self.toe_tip) {
            Some(ContactKind::Surface)
        } else if self.heel {
            Some(ContactKind::Heel)
        } else if self.ball && self.toe_tip {
            Some(if self.rigid {
                ContactKind::Surface
            } else {
                ContactKind::Toe
            })
        } else {
            Some(ContactKind::ToeTip)
        }
    }
}

/// The contact model: points, parameters, terrain and per-point state.
#[derive(Clone, Debug)]
pub struct ContactModel {
    /// The foot contact points: right heel, ball, toe tip, then the left ones.
    pub points: Vec<ContactPoint>,
    /// Per point of `points`, the last evaluation.
    pub state: Vec<PointState>,
    /// Contact law parameters.
    pub spec: ContactSpec,
    /// The terrain the points are tested against.
    pub terrain: TerrainGeometry,
}

impl ContactModel {
    /// The six foot points of a model with feet (none for a model without).
    pub fn new(model: &Model, spec: &ContactSpec, terrain: &TerrainSpec) -> Self {
        let mut points = Vec::new();
        if let Some(feet) = model.feet {
            for (s, side) in [Side::Right, Side::Left].into_iter().enumerate() {
                let f = feet[s];
                for (p, role) in [
                    (f.heel, PointRole::Heel),
                    (f.ball, PointRole::Ball),
                    (f.toe_tip, PointRole::ToeTip),
                ] {
                    let pt = &model.points[p];
                    points.push(ContactPoint {
                        point: p,
                        body: pt.body,
                        local: pt.local,
                        side,
                        role,
                        name: pt.name.clone(),
                    });
                }
            }
        }
        let n = points.len();
        ContactModel {
            points,
            state: vec![PointState::default(); n],
            spec: spec.clone(),
            terrain: TerrainGeometry::new(terrain),
        }
    }

    /// Forgets every anchor and slip distance (a new run).
    pub fn reset(&mut self) {
        for s in &mut self.state {
            *s = PointState::default();
        }
    }

    /// Evaluates every point's contact force at the kinematics and velocities in `data` (needs
    /// [`kinematics::forward_kinematics_vel`]) and accumulates the spatial forces on their bodies into `fext`
    /// (which is zeroed first; one entry per body). Updates anchors (stick/slip). Allocation-free.
    pub fn compute(&mut self, data: &Data, fext: &mut [Force]) {
        for f in fext.iter_mut() {
            *f = Force::ZERO;
        }
        let sp = &self.spec;
        for (cp, st) in self.points.iter().zip(self.state.iter_mut()) {
            let p = data.body_point(cp.body, cp.local);
            let v = kinematics::point_velocity(data, cp.body, cp.local);
            let (depth, n) = self.terrain.penetration(p);
            st.position = p;
            st.velocity = v;
            st.depth = depth;
            st.normal = n;
            st.force = [0.0, 0.0];
            st.normal_force = 0.0;
            st.tangential_force = 0.0;
            st.saturated = false;
            let t = [n[1], -n[0]];
            let vt = v[0] * t[0] + v[1] * t[1];
            st.tangential_speed = vt.abs();
            let ddot = -(v[0] * n[0] + v[1] * n[1]);
            let nf = if depth > 0.0 {
                (sp.stiffness * depth + sp.damping * ddot).max(0.0)
            } else {
                0.0
            };
            if nf <= 0.0 {
                st.in_contact = false;
                st.slipping = false;
                st.anchored = false;
                continue;
            }
            if !st.anchored {
                st.anchor = p;
                st.anchored = true;
            }
            let delta = (p[0] - st.anchor[0]) * t[0] + (p[1] - st.anchor[1]) * t[1];
            let mut ft = -sp.tangential_stiffness * delta - sp.tangential_damping * vt;
            let limit = sp.friction * nf;
            if ft.abs() > limit {
                ft = limit.copysign(ft);
                st.saturated = true;
                // Drag the anchor so that the spring alone gives the clamped force.
                let delta_new = -ft / sp.tangential_stiffness;
                let shift = delta - delta_new;
                st.anchor[0] += shift * t[0];
                st.anchor[1] += shift * t[1];
                st.slide += shift.abs();
            }
            st.in_contact = true;
            st.slipping = st.tangential_speed > sp.slip_speed;
            st.normal_force = nf;
            st.tangential_force = ft;
            st.force = [nf * n[0] + ft * t[0], nf * n[1] + ft * t[1]];
            let fb = &mut fext[cp.body];
            *fb = *fb + Force::at_point(p, st.force);
        }
    }

    /// Contact summary of one foot at the last evaluation.
    pub fn foot(&self, side: Side) -> FootContact {
        let mut fc = FootContact::default();
        let mut body = None;
        fc.rigid = true;
        for cp in self.points.iter().filter(|cp| cp.side == side) {
            fc.rigid &= *body.get_or_insert(cp.body) == cp.body;
        }
        for (cp, st) in self.points.iter().zip(&self.state) {
            if cp.side != side || !st.in_contact {
                continue;
            }
            match cp.role {
                PointRole::Heel => fc.heel = true,
                PointRole::Ball => fc.ball = true,
                PointRole::ToeTip => fc.toe_tip = true,
            }
            fc.slipping |= st.slipping;
            fc.load += st.normal_force;
        }
        fc
    }

    /// The DRM contact state of the current contacts, support foot first (`support` if it is in contact, else
    /// the other foot). Written into `out` (cleared); returns the number of contacts (0, 1 or 2).
    pub fn contact_state(&self, support: Side, out: &mut [Option<Contact>; 2]) -> usize {
        *out = [None, None];
        let mut n = 0;
        for side in [support, support.other()] {
            if let Some(kind) = self.foot(side).kind() {
                out[n] = Some(Contact { side, kind });
                n += 1;
            }
        }
        n
    }

    /// Total contact force and the centre of pressure on the plane z = h (the ZMP from contact forces):
    /// `(x_cop, F_x, F_z)`; x_cop is NaN without normal force.
    pub fn center_of_pressure(&self, h: f64) -> (f64, f64, f64) {
        let mut w = Force::ZERO;
        for st in &self.state {
            if st.in_contact {
                w = w + Force::at_point(st.position, st.force);
            }
        }
        let x = crate::dynamics::zmp::zmp_of_wrench(w, h).unwrap_or(f64::NAN);
        (x, w.x, w.z)
    }

    /// x-extent of the points in contact (the support polygon in the plane), or None.
    pub fn support_interval(&self) -> Option<(f64, f64)> {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for st in &self.state {
            if st.in_contact {
                lo = lo.min(st.position[0]);
                hi = hi.max(st.position[0]);
            }
        }
        (lo <= hi).then_some((lo, hi))
    }

    /// Largest penetration among points in contact, m.
    pub fn max_penetration(&self) -> f64 {
        self.state
            .iter()
            .filter(|s| s.in_contact)
            .map(|s| s.depth)
            .fold(0.0, f64::max)
    }

    /// Largest |F_t| − μN over the points (≤ 0 when the friction cone holds).
    pub fn max_cone_violation(&self) -> f64 {
        self.state
            .iter()
            .map(|s| s.tangential_force.abs() - self.spec.friction * s.normal_force)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Total slip distance of all points, m.
    pub fn slip_distance(&self) -> f64 {
        self.state.iter().map(|s| s.slide).sum()
    }
}
