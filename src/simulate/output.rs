//! Output files of `posture-opt simulate`, as text (the binary writes them atomically).
//!
//! * `timeseries_<label>.csv`: one row per output sample. Columns: `t` (s); `q_<joint>` and `qd_<joint>` for
//!   every joint in URDF joint order (m or rad, m/s or rad/s, base first); `tau_<joint>` for the actuated joints
//!   (N·m, the applied torque); per contact point `<point>_x`, `_z` (m, world) and `_fx`, `_fz` (N, force on the
//!   robot); `zmp_x` (centre of pressure of the contact forces on the plane `zmp_plane_z`), `zmp_momentum_x`
//!   (ZMP from the model's momentum rate), `zmp_ref_x`, `zmp_plane_z`, `support_min_x`, `support_max_x`,
//!   `zmp_margin` (m); `com_x`, `com_z`; `head_x`, `head_z`, `head_ref_x`, `head_ref_z`, `head_err_x`,
//!   `head_err_z` (m); `drmsi` (on the current contact state; empty without contact); then `state_right`,
//!   `state_left` (none, heel, toe, surface, slip), `contacts` (the DRM contact state, support first, e.g.
//!   `right:surface+left:toe`), `phase` (stand, single, double) and `step`. The state (q, q̇) is at time t; the
//!   contact forces, torques, accelerations and ZMPs are those of the step starting at t (evaluated at the
//!   leapfrog's half-step configuration, see [`super::integrator`]).
//! * `events_<label>.csv`: `t,event,foot,from,to,value,reason` — contact-state changes (debounced 2 ms), slips,
//!   completed steps (value = step index) and falls (reason and value).
//! * `summary.json`: the problem, overrides, posture, settings, the gait plan's figures and one
//!   [`super::walk::WalkSummary`] per gain set.

use super::walk::{Event, WalkResult};
use crate::gait::plan::GaitPlan;
use crate::problem::Problem;
use serde_json::json;
use std::fmt::Write;

fn num(out: &mut String, v: f64) {
    if v.is_finite() {
        let _ = write!(out, "{v:.7e}");
    }
}

/// The time series CSV of one run.
pub fn timeseries_csv(r: &WalkResult) -> String {
    let w = r.columns.len();
    let mut out = String::with_capacity(r.samples() * w * 15 + 1024);
    out.push_str(&r.columns.join(","));
    out.push_str(",state_right,state_left,contacts,phase,step\n");
    for (i, m) in r.meta.iter().enumerate() {
        for (c, v) in r.rows[i * w..(i + 1) * w].iter().enumerate() {
            if c > 0 {
                out.push(',');
            }
            num(&mut out, *v);
        }
        let contacts: Vec<String> = m
            .contacts
            .iter()
            .flatten()
            .map(|c| format!("{}:{}", c.side.name(), c.kind.name()))
            .collect();
        let _ = writeln!(
            out,
            ",{},{},{},{},{}",
            m.states[0].name(),
            m.states[1].name(),
            contacts.join("+"),
            m.phase.name(),
            m.step
        );
    }
    out
}

/// The events CSV of one run.
pub fn events_csv(events: &[Event]) -> String {
    let mut out = String::from("t,event,foot,from,to,value,reason\n");
    for e in events {
        let kind = serde_json::to_value(e.kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string));
        let reason = e
            .reason
            .and_then(|r| serde_json::to_value(r).ok())
            .and_then(|v| v.as_str().map(str::to_string));
        let _ = writeln!(
            out,
            "{:.4},{},{},{},{},{},{}",
            e.t,
            kind.unwrap_or_default(),
            e.foot.map(|s| s.name()).unwrap_or(""),
            e.from.map(|s| s.name()).unwrap_or(""),
            e.to.map(|s| s.name()).unwrap_or(""),
            e.value,
            reason.unwrap_or_default()
        );
    }
    out
}

/// File names of one run's outputs.
pub fn file_names(r: &WalkResult) -> (String, String) {
    (
        format!("timeseries_{}.csv", r.summary.label),
        format!("events_{}.csv", r.summary.label),
    )
}

/// The `summary.json` document for the runs of one problem and posture.
pub fn summary_json(problem: &Problem, posture: &str, plan: &GaitPlan, runs: &[WalkResult]) -> serde_json::Value {
    let model = &problem.model;
    let footsteps: Vec<_> = plan
        .footsteps
        .iter()
        .map(|f| json!({"foot": f.side.name(), "ankle_x": f.x, "ground_z": f.z}))
        .collect();
    let runs: Vec<_> = runs
        .iter()
        .map(|r| {
            let (ts, ev) = file_names(r);
            let mut v = serde_json::to_value(&r.summary).unwrap_or(serde_json::Value::Null);
            if let Some(o) = v.as_object_mut() {
                o.insert("files".into(), json!({"timeseries": ts, "events": ev}));
            }
            v
        })
        .collect();
    json!({
        "problem": problem.spec.name,
        "file": problem.file,
        "overrides": problem.overrides,
        "derived_defaults": problem.derived,
        "model": model.name,
        "posture": posture,
        "q_order": model.joint_name,
        "terrain": problem.spec.terrain,
        "gait": problem.spec.gait,
        "simulation": problem.spec.simulation,
        "plan": {
            "duration": plan.duration,
            "sample_time": plan.sample_time,
            "footsteps": footsteps,
            "waist_height": plan.posture.waist_height,
            "head_height": plan.posture.head_height,
            "com_height": plan.posture.com_height,
            "preview_riccati_iterations": plan.preview_iterations,
            "cart_table_zmp_error_max": plan.zmp_tracking_error,
            "multibody_zmp_error_max": plan.zmp_multibody_error,
            "ik_residual_max": plan.max_ik_residual,
            "joint_at_limit": plan.at_limit,
        },
        "runs": runs,
    })
}
