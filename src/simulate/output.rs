//! Output files of `posture-opt simulate`, as text (the binary writes them atomically).
//!
//! * `timeseries_<posture>_<label>.csv`: one row per output sample (numbers at 9 significant digits). Columns: `t` (s); `q_<joint>` and `qd_<joint>` for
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
//! * `events_<posture>_<label>.csv`: `t,event,foot,from,to,value,reason` — contact-state changes (debounced 2 ms), slips,
//!   completed steps (value = step index) and falls (reason and value).
//! * `columns.json`: every column's name, unit, frame and meaning ([`super::columns`]).
//! * `summary.json`: the problem, overrides, posture, settings, the gait plan's figures and one
//!   [`super::walk::WalkSummary`] per gain set.

use super::record::WalkRecord;
use super::walk::{Event, WalkResult};
use super::WalkInputs;
use crate::gait::plan::GaitPlan;
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;
use serde_json::json;

/// A number of the time series at the precision it carries: 9 significant digits, in the shortest form that
/// reads back as that 9-digit value (`0.75`, `1234.56789`, `2.0785e-20`), `0` for zero (also `-0`); empty when
/// not finite.
pub struct Sig9(pub f64);

impl Sig9 {
    /// The text of the number.
    pub fn text(v: f64) -> String {
        if !v.is_finite() {
            return String::new();
        }
        if v == 0.0 {
            return "0".into();
        }
        let r: f64 = format!("{v:.8e}").parse().unwrap_or(v);
        if (1e-4..1e9).contains(&r.abs()) {
            format!("{r}")
        } else {
            format!("{r:e}")
        }
    }
}

impl Serialize for Sig9 {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&Sig9::text(self.0))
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
            seq.serialize_element(&Sig9(v))?;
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

/// The name of a walk in every command's files: `<posture>_<gain label>`, e.g. `nominal_kp_20_290_1050`
/// (`posture`: nominal, optimal, file, or a posture file's name reduced to letters, digits, `-` and `_`).
pub fn walk_name(posture: &str, r: &WalkResult) -> String {
    let stem = std::path::Path::new(posture)
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_default();
    let tag: String = stem
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' })
        .collect();
    let tag = if tag.is_empty() { "posture".to_string() } else { tag };
    format!("{tag}_{}", r.summary.label)
}

/// File names of one walk's outputs, the same from `solve`, `simulate`, `study` and Python:
/// (`timeseries_<name>.csv`, `events_<name>.csv`) with the name of [`walk_name`].
pub fn file_names(posture: &str, r: &WalkResult) -> (String, String) {
    let n = walk_name(posture, r);
    (format!("timeseries_{n}.csv"), format!("events_{n}.csv"))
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
            let (ts, ev) = file_names(posture, r);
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
