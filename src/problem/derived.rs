//! Model-derived defaults of the gait and simulation sections, so that a problem file for a new robot (e.g. one
//! imported from its URDF) walks without tuning.
//!
//! The defaults of [`GaitSpec`](crate::gait::GaitSpec) and [`SimulationSpec`](crate::simulate::SimulationSpec)
//! were tuned on the bundled humanoid (the reference robot: leg length L₀, mass M₀). For another robot every
//! size-dependent default is scaled, *only where the problem file (after `--set`) does not give the field*:
//!
//! | field | scaled by |
//! |---|---|
//! | `gait.step_length`, `gait.step_range`, `gait.swing_clearance`, `gait.edge_margin` | s_L = L / L₀ |
//! | `optimize.waist_height` (the bounds) | s_B = B / B₀, B the base's height standing straight (the coordinate the bounds bound) |
//! | `gait.step_period`, `gait.initial_stand`, `gait.final_stand`, `gait.preview.horizon` | s_T = √s_L (Froude: same dimensionless speed) |
//! | `simulation.control.{leg,toe,trunk,neck,arm}` k_p | s_M·s_L (torque per radian ∝ m g L) |
//! | the same k_d | s_M·s_L·s_T |
//! | `simulation.contact.{stiffness,damping,tangential_stiffness,tangential_damping}` | s_M (same sinking under the weight) |
//!
//! with s_M = M / M₀. L is the leg length: the hip joint's height above the sole with the robot standing
//! straight (the highest joint between the base and a foot, at [`crate::dynamics::neutral`]); M the total mass. The CoM
//! height of the cart-table model is the chosen posture's own (in the gait plan), and the torque limits are the
//! model's `effort` (from the URDF's `<limit effort>` for an imported robot). For the bundled humanoid s_L = s_M
//! = 1 exactly, so its defaults are unchanged.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::posture::derive::{derive, DeriveTargets};
use serde_json::Value;
use std::sync::OnceLock;

/// Leg length of a biped: hip joint height above the lowest foot contact point at the neutral configuration, m.
/// `None` without feet or a floating base.
pub fn leg_length(model: &Model) -> Option<f64> {
    if !model.floating_base {
        return None;
    }
    crate::posture::derive::leg_length(model).filter(|l| l.is_finite() && *l > 0.0)
}

/// A problem whose posture gives contacts and no joint angle gets the derived posture
/// ([`crate::posture::derive`]): the leg joints are written into `spec.posture.joints` (the others rest), with
/// `posture.stance_length` defaulting to half of `gait.step_length` and the lift of a single-support posture to
/// `gait.swing_clearance`. Returns the `derived` line, or `None` when the posture is not derived. Call after
/// [`apply`] (the gait's size defaults) and after the posture is validated.
pub fn posture(model: &Model, spec: &mut super::ProblemSpec, file: &str) -> Result<Option<String>> {
    let p = &mut spec.posture;
    if !p.is_derived() || !model.floating_base || model.feet.is_none() || p.contacts.is_empty() {
        return Ok(None);
    }
    let t = DeriveTargets {
        waist_ratio: p.waist_ratio.unwrap_or(crate::posture::DEFAULT_WAIST_RATIO),
        stance: p.stance_length.unwrap_or(0.5 * spec.gait.step_length),
        lift: spec.gait.swing_clearance,
    };
    let dv = derive(model, &p.contacts, &t).map_err(|m| Error::invalid(file, "posture", m))?;
    let q = &dv.q;
    let groups = crate::model::joint_groups(model);
    let mut angles = Vec::new();
    for i in (0..model.nv).filter(|&i| groups[i] == crate::model::JointGroup::Leg) {
        p.joints.insert(model.joint_name[i].clone(), q[i]);
        angles.push(format!("{} {:.4}", model.joint_name[i], q[i]));
    }
    // The posture now names its joints; the derivation's own settings are spent.
    (p.waist_ratio, p.stance_length) = (None, None);
    let second = p.contacts.get(1).map_or("second", |c| c.side.name());
    let stance = if dv.stance == t.stance {
        format!("the {second} ankle {:.4} m ahead", dv.stance)
    } else {
        format!("the {second} ankle {:.4} m behind (ahead is outside the joint limits)", -dv.stance)
    };
    let walk = match crate::posture::derive::midstance(model, &p.contacts, dv.waist_ratio) {
        Ok(()) => String::new(),
        Err(e) => format!(
            "; warning: {e}, so a walk of this posture will be refused (a flat-foot gait at a constant waist \
             height needs it)"
        ),
    };
    Ok(Some(format!(
        "posture.joints = derived (hips at {:.3} of the leg length (asked {:.3}), waist pitch {:.4} rad, feet \
         flat, {stance}, CoM over the support, other joints at rest): {} rad{walk}",
        dv.waist_ratio,
        t.waist_ratio,
        dv.waist_pitch,
        angles.join(", ")
    )))
}

/// The base's height (world z of the base frame, the `waist_height` coordinate) with every joint at rest and
/// the right foot flat on the ground, m; `None` without feet.
fn base_height(model: &Model) -> Option<f64> {
    use crate::dynamics::contact::{Contact, ContactKind, Side};
    model.feet?;
    let mut q = crate::dynamics::neutral(model);
    let c = Contact {
        side: Side::Right,
        kind: ContactKind::Surface,
    };
    crate::posture::place_on_ground(model, &mut q, Some(&c));
    let z = q[crate::posture::WAIST_HEIGHT];
    (z.is_finite() && z > 0.0).then_some(z)
}

/// Leg length, mass and standing base height of the bundled humanoid (the reference the defaults were tuned on).
fn reference() -> (f64, f64, f64) {
    static REF: OnceLock<(f64, f64, f64)> = OnceLock::new();
    *REF.get_or_init(|| {
        let m = Model::default_humanoid();
        let legs = "the default humanoid has legs";
        (
            leg_length(&m).expect(legs),
            m.total_mass(),
            base_height(&m).expect(legs),
        )
    })
}

/// Scale factors (s_L, s_M, s_T) of a model relative to the bundled humanoid; `None` for a model without legs.
pub fn scales(model: &Model) -> Option<(f64, f64, f64)> {
    let l = leg_length(model)?;
    let (l0, m0, _) = reference();
    let sl = l / l0;
    Some((sl, model.total_mass() / m0, sl.sqrt()))
}

/// True when the problem document gives the field at `path`.
pub(super) fn given(json: &Value, path: &[&str]) -> bool {
    let mut v = json;
    for k in path {
        match v.get(k) {
            Some(x) => v = x,
            None => return false,
        }
    }
    true
}

/// Applies the scaled defaults to `spec` for every field absent from `json` (the problem document after
/// overrides). Returns `path = value` lines of what was derived (empty for the bundled humanoid's scale).
pub fn apply(model: &Model, json: &Value, spec: &mut super::ProblemSpec) -> Vec<String> {
    let Some((sl, sm, st)) = scales(model) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    if sl == 1.0 && sm == 1.0 {
        return out;
    }
    let g = crate::gait::GaitSpec::default();
    let mut set = |path: &[&str], f: &mut dyn FnMut() -> String| {
        if !given(json, path) {
            let v = f();
            out.push(format!("{} = {v}", path.join(".")));
        }
    };
    let gait = &mut spec.gait;
    set(&["gait", "step_length"], &mut || {
        gait.step_length = g.step_length * sl;
        format!("{:.4} m", gait.step_length)
    });
    set(&["gait", "step_range"], &mut || {
        gait.step_range = [g.step_range[0] * sl, g.step_range[1] * sl];
        format!("[{:.4}, {:.4}] m", gait.step_range[0], gait.step_range[1])
    });
    set(&["gait", "swing_clearance"], &mut || {
        gait.swing_clearance = g.swing_clearance * sl;
        format!("{:.4} m", gait.swing_clearance)
    });
    set(&["gait", "edge_margin"], &mut || {
        gait.edge_margin = g.edge_margin * sl;
        format!("{:.4} m", gait.edge_margin)
    });
    set(&["gait", "step_period"], &mut || {
        gait.step_period = g.step_period * st;
        format!("{:.4} s", gait.step_period)
    });
    set(&["gait", "initial_stand"], &mut || {
        gait.initial_stand = g.initial_stand * st;
        format!("{:.4} s", gait.initial_stand)
    });
    set(&["gait", "final_stand"], &mut || {
        gait.final_stand = g.final_stand * st;
        format!("{:.4} s", gait.final_stand)
    });
    set(&["gait", "preview", "horizon"], &mut || {
        gait.preview.horizon = g.preview.horizon * st;
        format!("{:.4} s", gait.preview.horizon)
    });
    let w0 = crate::optimize::OptimizeSpec::default().waist_height;
    let w = &mut spec.optimize.waist_height;
    let sb = base_height(model).map_or(sl, |b| b / reference().2);
    set(&["optimize", "waist_height"], &mut || {
        (w.lower, w.upper) = (w0.lower * sb, w0.upper * sb);
        format!("[{:.4}, {:.4}] m", w.lower, w.upper)
    });
    let c0 = crate::simulate::ControlSpec::default();
    let ctrl = &mut spec.simulation.control;
    let scale_pd = |pd: [f64; 2]| [pd[0] * sm * sl, pd[1] * sm * sl * st];
    for (name, slot, d) in [
        ("leg", &mut ctrl.leg, c0.leg),
        ("toe", &mut ctrl.toe, c0.toe),
        ("trunk", &mut ctrl.trunk, c0.trunk),
        ("neck", &mut ctrl.neck, c0.neck),
        ("arm", &mut ctrl.arm, c0.arm),
    ] {
        set(&["simulation", "control", name], &mut || {
            *slot = scale_pd(d);
            format!("[{:.1}, {:.2}]", slot[0], slot[1])
        });
    }
    let k0 = crate::simulate::ContactSpec::default();
    let con = &mut spec.simulation.contact;
    for (name, slot, d) in [
        ("stiffness", &mut con.stiffness, k0.stiffness),
        ("damping", &mut con.damping, k0.damping),
        (
            "tangential_stiffness",
            &mut con.tangential_stiffness,
            k0.tangential_stiffness,
        ),
        ("tangential_damping", &mut con.tangential_damping, k0.tangential_damping),
    ] {
        set(&["simulation", "contact", name], &mut || {
            *slot = d * sm;
            format!("{:.1}", *slot)
        });
    }
    out
}
