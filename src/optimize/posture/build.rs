//! Building the posture problem: decision variables and their bounds, the foot-placement equalities on the
//! terrain, the support polygon, the lifted foot's clearance points and the head task.

use super::{EqKind, EqRow, PostureProblem};
use crate::dynamics::contact::{Contact, ContactKind};
use crate::dynamics::{kinematics, Data};
use crate::error::{Error, Result};
use crate::manipulability::{DrmCache, DrmWorkspace, IndexSettings, RankMode};
use crate::model::Model;
use crate::optimize::spec::{GradientKind, OptimizeSpec};
use crate::optimize::OptimizeInputs;
use crate::posture::{BASE_X, WAIST_HEIGHT};
use crate::terrain::TerrainSpec;
use nalgebra::DMatrix;
use std::cell::{Cell, RefCell};

/// Bounds of a floating base's x (world, m): wide enough never to bind (the feet's equalities place the base).
pub const BASE_X_BOUND: f64 = 10.0;
/// Bounds of a floating base's pitch (rad, ±57°): wide enough never to bind at a standing posture.
pub const BASE_PITCH_BOUND: f64 = 1.0;
/// Two terrain heights closer than this (m) are the same tread.
const SAME_TREAD: f64 = 1e-12;
/// Projection that finds the default head height: tolerance (m or rad) and iteration limit.
const HEAD_PROJECTION_TOLERANCE: f64 = 1e-12;
const HEAD_PROJECTION_ITERATIONS: usize = 50;

/// The foot equalities, support polygon and clearance points of a contact state.
struct Stance {
    eqs: Vec<EqRow>,
    /// Support polygon `[x_min, x_max]`, world, m.
    polygon: Option<[f64; 2]>,
    /// Terrain height under the support foot, m.
    support_height: f64,
    /// Points of the lifted foot (single support).
    swing_points: Vec<usize>,
}

impl PostureProblem {
    /// The index settings the optimiser evaluates DRMSI with: `index` with the structural rank (so that DRMSI is
    /// continuous in q). A [`DrmCache`] of these settings serves every start.
    pub fn index_settings(index: &IndexSettings) -> IndexSettings {
        let mut settings = index.clone();
        settings.rank = RankMode::Structural;
        settings
    }

    /// Builds the problem of `inp`; `q_start` (q order) is the configuration the defaults (step length, head
    /// height) are read from (normally the nominal posture). `fix` optionally fixes one q index at a value, m or
    /// rad (sweeps). Builds its own DRM workspace; [`PostureProblem::with_workspace`] takes one from a cache.
    pub fn new(inp: &OptimizeInputs, q_start: &[f64], fix: Option<(usize, f64)>) -> Result<PostureProblem> {
        let mut cache = DrmCache::new(&Self::index_settings(inp.index));
        let ws = cache.checkout(inp.model, &inp.posture.contacts, inp.file)?;
        Self::with_workspace(inp, ws, q_start, fix)
    }

    /// [`PostureProblem::new`] with the DRM workspace of the posture's contact state given, built with
    /// [`PostureProblem::index_settings`] (e.g. a clone of a [`DrmCache`]'s).
    pub fn with_workspace(
        inp: &OptimizeInputs,
        mut ws: DrmWorkspace,
        q_start: &[f64],
        fix: Option<(usize, f64)>,
    ) -> Result<PostureProblem> {
        let model = inp.model.clone();
        let spec: &OptimizeSpec = inp.spec;
        let contacts = inp.posture.contacts.clone();
        ws.geometry = false;
        let (free, lower, upper) = decision_variables(&model, spec, fix);
        let mut q_fixed = q_start.to_vec();
        if let Some((i, v)) = fix {
            q_fixed[i] = v;
        }
        let nv = model.nv;
        let data = Data::new(&model);
        let terrain = inp.terrain.clone();
        let stance = if model.floating_base {
            stance(&model, spec, &terrain, &contacts, q_start, inp.file)?
        } else {
            Stance {
                eqs: Vec::new(),
                polygon: None,
                support_height: 0.0,
                swing_points: Vec::new(),
            }
        };
        let zmp_interval = stance.polygon.map(|p| [p[0] + spec.zmp.margin, p[1] - spec.zmp.margin]);
        let task_body = ws.chain.task_body;
        let task_local = ws.chain.task_local;
        let task_frame = ws.chain.task_frame.clone();
        let mut p = PostureProblem {
            model,
            contacts,
            terrain,
            free,
            q_fixed,
            lower,
            upper,
            eqs: stance.eqs,
            zmp_interval,
            polygon: stance.polygon,
            support_height: stance.support_height,
            zmp_mode: spec.zmp.mode,
            com_acc: spec.zmp.com_acceleration,
            swing_points: stance.swing_points,
            clearance: spec.stance.swing_clearance,
            f_scale: 1.0,
            fd_step: spec.solver.fd_step,
            analytic_gradient: spec.solver.gradient == GradientKind::Analytic,
            grad_q: RefCell::new(vec![0.0; nv]),
            ws: RefCell::new(ws),
            data: RefCell::new(data),
            jac: RefCell::new(DMatrix::zeros(3, nv)),
            q_scratch: RefCell::new(vec![0.0; nv]),
            evaluations: Cell::new(0),
            task_body,
            task_local,
            task_frame,
        };
        p.add_head_task(spec, q_start);
        Ok(p)
    }

    /// Head task: the task point's height (and x if given) at its target; the desired height defaults to the
    /// start's head height once the feet are in place. The task point is the index chain's (body, local point),
    /// used as is: nothing is added to the model.
    fn add_head_task(&mut self, spec: &OptimizeSpec, q_start: &[f64]) {
        let head_z = match spec.head.height {
            Some(h) => h,
            None => {
                let x0 = self.x_of(q_start);
                let proj =
                    crate::optimize::project::project(self, &x0, HEAD_PROJECTION_TOLERANCE, HEAD_PROJECTION_ITERATIONS);
                self.head_position(&proj.x)[1]
            }
        };
        let (body, local) = (self.task_body, self.task_local);
        self.eqs.push(EqRow {
            kind: EqKind::Z { body, local },
            target: head_z,
            name: format!("head height ({})", self.task_frame),
        });
        if let Some(hx) = spec.head.x {
            self.eqs.push(EqRow {
                kind: EqKind::X { body, local },
                target: hx,
                name: format!("head x ({})", self.task_frame),
            });
        }
    }
}

/// The decision variables (q indices, every q index except the frozen joints and the fixed one) and their
/// bounds: joint limits (or `optimize.joint_bounds`), ±[`BASE_X_BOUND`] for the base x, the waist-height bounds
/// for the base z, ±[`BASE_PITCH_BOUND`] for the base pitch.
fn decision_variables(
    model: &Model,
    spec: &OptimizeSpec,
    fix: Option<(usize, f64)>,
) -> (Vec<usize>, Vec<f64>, Vec<f64>) {
    let frozen = spec.frozen_joints(model);
    let mut free = Vec::new();
    let (mut lower, mut upper) = (Vec::new(), Vec::new());
    for i in 0..model.nv {
        if frozen.contains(&model.joint_name[i]) || fix.map(|f| f.0) == Some(i) {
            continue;
        }
        free.push(i);
        let (lo, hi) = if model.actuated[i] {
            match spec.joint_bounds.get(&model.joint_name[i]) {
                Some(b) => (b.lower, b.upper),
                None => (model.lower[i], model.upper[i]),
            }
        } else {
            match i {
                BASE_X => (-BASE_X_BOUND, BASE_X_BOUND),
                WAIST_HEIGHT => (spec.waist_height.lower, spec.waist_height.upper),
                _ => (-BASE_PITCH_BOUND, BASE_PITCH_BOUND),
            }
        };
        lower.push(lo);
        upper.push(hi);
    }
    (free, lower, upper)
}

/// x of a foot point relative to the toe joint (ball) with foot and toe level, m; exact for the ball and for
/// points on the toe segment whatever the foot's angle.
fn level_x(model: &Model, toe: usize, pt: usize) -> f64 {
    let p = &model.points[pt];
    if p.body == toe {
        p.local[0]
    } else {
        p.local[0] - model.joint_origin[toe][0]
    }
}

/// The foot equalities of every contact (reference point at its target on the terrain, the foot or toe segment
/// level), the support polygon, and in single support the lifted foot's points. The support foot's target x is
/// `optimize.stance.support_x`; the second foot's is `step_length` ahead (default: where `q_start` puts it).
fn stance(
    model: &Model,
    spec: &OptimizeSpec,
    terrain: &TerrainSpec,
    contacts: &[Contact],
    q_start: &[f64],
    file: &str,
) -> Result<Stance> {
    let mut data = Data::new(model);
    kinematics::forward_kinematics(model, &mut data, q_start);
    let feet = model.feet.expect("validated: contacts need feet");
    let ref_x0 = contacts
        .first()
        .map(|c| data.point_position(model, c.body_and_point(model).1)[0]);
    let mut st = Stance {
        eqs: Vec::new(),
        polygon: None,
        support_height: 0.0,
        swing_points: Vec::new(),
    };
    for (k, c) in contacts.iter().enumerate() {
        let f = feet[c.side.index()];
        let (body, rp) = c.body_and_point(model);
        let x_target = if k == 0 {
            spec.stance.support_x
        } else {
            let nominal = data.point_position(model, rp)[0] - ref_x0.unwrap();
            spec.stance.support_x + spec.stance.step_length.unwrap_or(nominal)
        };
        let field = if k == 0 {
            "optimize.stance.support_x"
        } else {
            "optimize.stance.step_length"
        };
        // The contacting part must rest on one level of the terrain.
        let (lo_pt, hi_pt) = match c.kind {
            ContactKind::Surface => (f.heel, f.toe_tip),
            ContactKind::Toe => (f.ball, f.toe_tip),
            ContactKind::ToeTip => (f.toe_tip, f.toe_tip),
            ContactKind::Heel => (f.heel, f.heel),
        };
        let x_lo = x_target + level_x(model, f.toe, lo_pt) - level_x(model, f.toe, rp);
        let x_hi = x_target + level_x(model, f.toe, hi_pt) - level_x(model, f.toe, rp);
        let h = terrain.height(x_target);
        if (terrain.height(x_lo) - h).abs() > SAME_TREAD || (terrain.height(x_hi) - h).abs() > SAME_TREAD {
            return Err(Error::invalid(
                file,
                field,
                format!(
                    "the {} foot's {} contact [{x_lo:.3}, {x_hi:.3}] m crosses a step edge; place it on one tread",
                    c.side.name(),
                    c.kind.name()
                ),
            ));
        }
        if k == 0 {
            st.support_height = h;
        }
        let (pb, pl) = (model.points[rp].body, model.points[rp].local);
        let name = |what: &str| format!("{} foot {} {what}", c.side.name(), c.kind.name());
        st.eqs.push(EqRow {
            kind: EqKind::X { body: pb, local: pl },
            target: x_target,
            name: name("x"),
        });
        st.eqs.push(EqRow {
            kind: EqKind::Z { body: pb, local: pl },
            target: h,
            name: name("height"),
        });
        match c.kind {
            ContactKind::Surface => {
                st.eqs.push(EqRow {
                    kind: EqKind::Pitch(body),
                    target: 0.0,
                    name: name("level"),
                });
                if f.has_toe() {
                    st.eqs.push(EqRow {
                        kind: EqKind::Pitch(f.toe),
                        target: 0.0,
                        name: name("toe level"),
                    });
                }
            }
            ContactKind::Toe => st.eqs.push(EqRow {
                kind: EqKind::Pitch(body),
                target: 0.0,
                name: name("toe level"),
            }),
            _ => {}
        }
        let (a, b) = (x_lo.min(x_hi), x_lo.max(x_hi));
        st.polygon = Some(match st.polygon {
            None => [a, b],
            Some(p) => [p[0].min(a), p[1].max(b)],
        });
    }
    if contacts.len() == 1 {
        let f = feet[contacts[0].side.other().index()];
        st.swing_points = vec![f.heel, f.ball, f.toe_tip];
    }
    Ok(st)
}
