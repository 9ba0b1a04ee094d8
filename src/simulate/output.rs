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

use super::record::WalkRecord;
use super::walk::{Event, WalkResult};
use super::WalkInputs;
use crate::gait::plan::GaitPlan;
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;
use serde_json::json;

/// A number in the time series' fixed format, `{:.7e}` (8 significant digits); empty when not finite.
pub struct Sci7(pub f64);

impl Serialize for Sci7 {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.collect_str(&format_args!("{:.7e}", self.0))
        } else {
            s.serialize_str("")
        }
    }
}

/// A number in Rust's shortest round-trip form (`{}`: `20` for 20.0, `NaN`, `inf`).
pub struct Shortest(pub f64);

impl Serialize for Shortest {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_str(&self.0)
    }
}

/// A CSV text: the `header` line (written even without rows), then one line per serde row (`\n`-terminated,
/// fields quoted only where they must be).
pub fn csv_text<H: AsRef<[u8]>, R: Serialize>(
    header: impl IntoIterator<Item = H>,
    rows: impl IntoIterator<Item = R>,
    capacity: usize,
) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::with_capacity(capacity));
    w.write_record(header).expect("CSV into memory");
    for r in rows {
        w.serialize(r).expect("CSV into memory");
    }
    String::from_utf8(w.into_inner().expect("CSV into memory")).expect("CSV of UTF-8 fields")
}

/// The DRM contact state as text, support first: `right:surface+left:toe`.
pub fn contacts_text(c: &[Option<crate::dynamics::contact::Contact>; 2]) -> String {
    let names: Vec<String> = c
        .iter()
        .flatten()
        .map(|c| format!("{}:{}", c.side.name(), c.kind.name()))
        .collect();
    names.join("+")
}

/// One row of the time series: the record's numeric columns, then the foot states, contacts, phase and step.
struct TimeseriesRow<'a> {
    rec: &'a WalkRecord,
    i: usize,
}

impl Serialize for TimeseriesRow<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let m = &self.rec.meta[self.i];
        let mut seq = s.serialize_seq(None)?;
        for v in self.rec.numeric_row(self.i) {
            seq.serialize_element(&Sci7(v))?;
        }
        seq.serialize_element(m.states[0].name())?;
        seq.serialize_element(m.states[1].name())?;
        seq.serialize_element(&contacts_text(&m.contacts))?;
        seq.serialize_element(m.phase.name())?;
        seq.serialize_element(&m.step)?;
        seq.end()
    }
}

/// The time series CSV of one run (columns: see the module docs).
pub fn timeseries_csv(r: &WalkResult) -> String {
    let rec = &r.record;
    let mut header = rec.column_names();
    let width = header.len();
    header.extend(["state_right", "state_left", "contacts", "phase", "step"].map(String::from));
    let rows = (0..rec.len()).map(|i| TimeseriesRow { rec, i });
    csv_text(&header, rows, rec.len() * width * 15 + 1024)
}

/// The events CSV's columns ([`EventRow`]'s fields).
const EVENT_COLUMNS: [&str; 7] = ["t", "event", "foot", "from", "to", "value", "reason"];

/// One row of the events CSV.
#[derive(Serialize)]
struct EventRow<'a> {
    /// s, 4 decimals.
    t: String,
    event: &'a str,
    foot: &'a str,
    from: &'a str,
    to: &'a str,
    value: Shortest,
    reason: &'a str,
}

/// The snake_case name serde gives a unit enum value (`body_contact`).
fn serde_name<T: Serialize>(v: T) -> String {
    serde_json::to_value(v)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// The events CSV of one run: `t,event,foot,from,to,value,reason`.
pub fn events_csv(events: &[Event]) -> String {
    let names: Vec<(String, String)> = events
        .iter()
        .map(|e| (serde_name(e.kind), e.reason.map(serde_name).unwrap_or_default()))
        .collect();
    let rows = events.iter().zip(&names).map(|(e, (kind, reason))| EventRow {
        t: format!("{:.4}", e.t),
        event: kind,
        foot: e.foot.map(|s| s.name()).unwrap_or(""),
        from: e.from.map(|s| s.name()).unwrap_or(""),
        to: e.to.map(|s| s.name()).unwrap_or(""),
        value: Shortest(e.value),
        reason,
    });
    csv_text(EVENT_COLUMNS, rows, 64 * events.len() + 64)
}

/// The numeric samples as CSV with the shortest round-trip numbers (`solve`'s `walk_<posture>_<gain>.csv`):
/// the record's numeric columns only.
pub fn samples_csv(rec: &WalkRecord) -> String {
    let header = rec.column_names();
    let rows = (0..rec.len()).map(|i| rec.numeric_row(i).map(Shortest).collect::<Vec<_>>());
    csv_text(&header, rows, rec.len() * header.len() * 20 + 1024)
}

/// What `summary.json` echoes besides the walk inputs: the problem's name, its `--set` overrides and the
/// defaults derived from the model's size (`Problem::summary_inputs` borrows them).
#[derive(Clone, Copy, Debug)]
pub struct SummaryInputs<'a> {
    /// The walk's inputs (model, terrain, gait, simulation, file name).
    pub walk: WalkInputs<'a>,
    /// The problem's `name`.
    pub problem: &'a str,
    /// `PATH=VALUE` overrides applied, in order.
    pub overrides: &'a [String],
    /// Derived defaults (`path = value`).
    pub derived: &'a [String],
}

/// File names of one run's outputs.
pub fn file_names(r: &WalkResult) -> (String, String) {
    (
        format!("timeseries_{}.csv", r.summary.label),
        format!("events_{}.csv", r.summary.label),
    )
}

/// The `summary.json` document for the runs of one problem and posture.
pub fn summary_json(inputs: &SummaryInputs, posture: &str, plan: &GaitPlan, runs: &[WalkResult]) -> serde_json::Value {
    let w = &inputs.walk;
    let model = w.model;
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
        "problem": inputs.problem,
        "file": w.file,
        "overrides": inputs.overrides,
        "derived_defaults": inputs.derived,
        "model": model.name,
        "posture": posture,
        "q_order": model.joint_name,
        "terrain": w.terrain,
        "gait": w.gait,
        "simulation": w.simulation,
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
