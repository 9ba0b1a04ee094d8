//! `columns.json`: what every column of a walk's CSV files means, machine-readable: per file pattern
//! (`timeseries_*.csv`, `events_*.csv`) the columns in file order, each with its name, unit, frame and meaning.
//! Written beside the CSVs by every command that writes a walk (`solve`, `simulate`, Python's `write`), from the
//! same record the CSV is written from, so it cannot miss a column.

use super::record::{WalkRecord, SCALAR_COLUMNS};
use serde::Serialize;

/// One column of a CSV file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Column {
    /// The column's header in the file.
    pub name: String,
    /// SI unit (`m`, `rad`, `N·m`, …); `1` for a pure number, `text` for a label, `index` for a count.
    pub unit: String,
    /// Frame or reference of the value: `world`, `joint`, `sample`, `-`.
    pub frame: String,
    /// What the value is.
    pub meaning: String,
}

fn col(name: impl Into<String>, unit: &str, frame: &str, meaning: impl Into<String>) -> Column {
    Column {
        name: name.into(),
        unit: unit.into(),
        frame: frame.into(),
        meaning: meaning.into(),
    }
}

/// Unit of a generalised coordinate: the planar base's translations are lengths, every other joint an angle.
fn q_unit(joint: &str) -> (&'static str, &'static str) {
    match joint {
        "base_x" | "base_z" => ("m", "m/s"),
        _ => ("rad", "rad/s"),
    }
}

/// Frame of a generalised coordinate: the planar base (the waist's x, z and pitch) is in the world frame, every
/// other joint relative to its parent body.
fn frame(joint: &str) -> &'static str {
    if joint.starts_with("base_") {
        "world"
    } else {
        "joint"
    }
}

/// Unit, frame and meaning of one of the record's scalar columns.
fn scalar(name: &str) -> (&'static str, &'static str, &'static str) {
    match name {
        "zmp_x" => ("m", "world", "centre of pressure of the contact forces on the plane zmp_plane_z, along x"),
        "zmp_momentum_x" => ("m", "world", "ZMP from the model's momentum rate, along x"),
        "zmp_ref_x" => ("m", "world", "the gait plan's reference ZMP, along x"),
        "zmp_plane_z" => ("m", "world", "height of the plane the ZMP is taken on"),
        "support_min_x" => ("m", "world", "rear edge of the support polygon along x"),
        "support_max_x" => ("m", "world", "front edge of the support polygon along x"),
        "zmp_margin" => ("m", "world", "distance of the ZMP inside the support polygon (negative: outside)"),
        "com_x" => ("m", "world", "centre of mass, x"),
        "com_z" => ("m", "world", "centre of mass, z"),
        "head_x" => ("m", "world", "head tip, x"),
        "head_z" => ("m", "world", "head tip, z"),
        "head_ref_x" => ("m", "world", "visual-lifting setpoint of the head tip, x"),
        "head_ref_z" => ("m", "world", "visual-lifting setpoint of the head tip, z"),
        "head_err_x" => ("m", "world", "head error, setpoint − actual head tip, x"),
        "head_err_z" => ("m", "world", "head error, setpoint − actual head tip, z"),
        "drmsi" => (
            "index",
            "-",
            "DRMSI on the current contact state (Eqs. 24–25; m⁻¹ and m⁻² terms summed with unit weights); empty without contact",
        ),
        _ => ("?", "?", "undocumented"),
    }
}

/// The columns of `timeseries_*.csv` for a walk recorded as `rec`, in file order.
pub fn timeseries_columns(rec: &WalkRecord) -> Vec<Column> {
    let mut c = vec![col(
        "t",
        "s",
        "-",
        "sample time; the state is at t, forces and torques are those of the step starting at t",
    )];
    for j in &rec.joints {
        c.push(col(format!("q_{j}"), q_unit(j).0, frame(j), format!("position of {j}")));
    }
    for j in &rec.joints {
        c.push(col(
            format!("qd_{j}"),
            q_unit(j).1,
            frame(j),
            format!("velocity of {j}"),
        ));
    }
    for j in &rec.actuated {
        c.push(col(
            format!("tau_{j}"),
            "N·m",
            "joint",
            format!("torque applied at {j}"),
        ));
    }
    for p in &rec.points {
        c.push(col(format!("{p}_x"), "m", "world", format!("contact point {p}, x")));
        c.push(col(format!("{p}_z"), "m", "world", format!("contact point {p}, z")));
        c.push(col(
            format!("{p}_fx"),
            "N",
            "world",
            format!("ground force on the robot at {p}, x"),
        ));
        c.push(col(
            format!("{p}_fz"),
            "N",
            "world",
            format!("ground force on the robot at {p}, z"),
        ));
    }
    for s in SCALAR_COLUMNS {
        let (u, f, m) = scalar(s);
        c.push(col(s, u, f, m));
    }
    let state = "none, heel, toe, surface or slip";
    c.push(col(
        "state_right",
        "text",
        "-",
        format!("right foot's contact state: {state}"),
    ));
    c.push(col(
        "state_left",
        "text",
        "-",
        format!("left foot's contact state: {state}"),
    ));
    c.push(col(
        "contacts",
        "text",
        "-",
        "the DRM contact state, support foot first (e.g. right:surface+left:toe)",
    ));
    c.push(col("phase", "text", "-", "gait phase: stand, single or double support"));
    c.push(col("step", "index", "-", "index of the gait step under way"));
    c
}

/// The columns of `events_*.csv`, in file order.
pub fn event_columns() -> Vec<Column> {
    vec![
        col("t", "s", "-", "time of the event"),
        col(
            "event",
            "text",
            "-",
            "contact (a foot's state changed), slip, step (completed) or fall",
        ),
        col(
            "foot",
            "text",
            "-",
            "the foot concerned: right or left (empty for a fall)",
        ),
        col("from", "text", "-", "foot state before a contact change"),
        col("to", "text", "-", "foot state after a contact change"),
        col(
            "value",
            "1",
            "-",
            "step index for a completed step; the offending value for a fall",
        ),
        col("reason", "text", "-", "why the robot fell (empty otherwise)"),
    ]
}

/// The text of `columns.json` for files matching each pattern: `{"timeseries_*.csv": [columns…], …}`.
pub fn columns_json(files: &[(&str, Vec<Column>)]) -> String {
    let map: serde_json::Map<String, serde_json::Value> = files
        .iter()
        .map(|(p, c)| (p.to_string(), serde_json::to_value(c).unwrap_or_default()))
        .collect();
    serde_json::to_string_pretty(&serde_json::json!({
        "about": "The columns of every CSV file in this folder, in file order: name, SI unit, frame, meaning. \
                  Numbers are written with 9 significant digits; an empty cell is a value that does not exist.",
        "files": map,
    }))
    .unwrap_or_default()
}

/// The `columns.json` of a folder of walk files recorded like `rec`.
pub fn walk_columns_json(rec: &WalkRecord) -> String {
    columns_json(&[
        ("timeseries_*.csv", timeseries_columns(rec)),
        ("events_*.csv", event_columns()),
    ])
}

/// The Markdown tables of a `columns.json` text (`docs/columns.md` is this for the default humanoid): one table
/// per file pattern, a row per column (name, unit, frame, meaning). `None` if the text is not a columns document.
pub fn markdown(columns_json: &str) -> Option<String> {
    let v: serde_json::Value = serde_json::from_str(columns_json).ok()?;
    let mut md = String::from(
        "# The columns of a walk's CSV files\n\n\
         Generated from the `columns.json` that `solve`, `simulate` and Python's `Simulation.write` write beside \
         the CSV files (here for the default humanoid, `problems/models/humanoid18.json`); another model has its \
         own joint and contact-point names. Do not edit: `UPDATE_DOCS=1 cargo test --test simulate_cli` \
         rewrites it.\n\n",
    );
    md.push_str(v.get("about")?.as_str()?);
    md.push('\n');
    for (pattern, cols) in v.get("files")?.as_object()? {
        md.push_str(&format!(
            "\n## `{pattern}`\n\n| # | column | unit | frame | meaning |\n|---|---|---|---|---|\n"
        ));
        for (i, c) in cols.as_array()?.iter().enumerate() {
            let f = |k: &str| c.get(k).and_then(|x| x.as_str()).unwrap_or("").replace('|', "\\|");
            md.push_str(&format!(
                "| {} | `{}` | {} | {} | {} |\n",
                i + 1,
                f("name"),
                f("unit"),
                f("frame"),
                f("meaning")
            ));
        }
    }
    Some(md)
}
