//! Reporting layer (issue 6, DESIGN.md §5 `report/`): PNG figures and an animated GIF drawn with plotters'
//! pure-Rust bitmap path (DejaVu Sans registered through ab_glyph, so nothing needs fontconfig or system fonts),
//! and `report.html` tying them together with the summary tables, the problem file and links to the data files.
//!
//! One file per output kind, each an [`Output`]; [`write_report`] renders every output whose data is present into a
//! staging folder inside the target folder and only then renames the files into place, so a failed run leaves no
//! half-written report. Units: SI throughout (s, m, rad); DRMSI in the index's own unit (see
//! [`crate::manipulability::settings::IndexSettings`]).

mod convergence;
pub mod draw;
pub mod gif;
mod html;
pub mod postures;
mod snapshots;
mod sweep;
pub mod time_series;
mod walk_detail;

use crate::dynamics::contact::Contact;
use crate::error::{Error, Result};
use crate::optimize::IterRecord;
use crate::problem::Problem;
use std::path::{Path, PathBuf};

pub use draw::PanelMap;

/// A posture to draw with its DRMEs (the paper's Fig. 7). The figure recomputes the DRMEs with a
/// [`crate::manipulability::drm::DrmWorkspace`] built from the problem's `index` settings and `contacts`.
#[derive(Clone, Debug)]
pub struct PostureFigure {
    /// Panel label, e.g. "nominal" or "optimal".
    pub label: String,
    /// Configuration in model order (base x m, base z m, base pitch rad, joints rad).
    pub q: Vec<f64>,
    /// Contact state (the first contact is the support foot of the index chain).
    pub contacts: Vec<Contact>,
    /// DRMSI reported by the caller (shown in the panel title; the figure's own evaluation is drawn).
    pub drmsi: f64,
}

/// Time series of one simulated walk. All vectors indexed like `t`.
#[derive(Clone, Debug, Default)]
pub struct WalkSeries {
    /// Legend label, e.g. "optimal, Kp = diag[20, 290, 1050]".
    pub label: String,
    /// "nominal" or "optimal".
    pub posture: String,
    /// Visual-lifting gain diagonal K_p.
    pub gain: [f64; 3],
    /// Ladder rise of this run, m (Fig. 12).
    pub rise: f64,
    /// Sample times, s.
    pub t: Vec<f64>,
    /// DRMSI at each sample.
    pub drmsi: Vec<f64>,
    /// Support foot in surface contact at that sample.
    pub surface_contact: Vec<bool>,
    /// Head-tip height, m.
    pub head_z: Vec<f64>,
    /// Head height error (actual − target), m.
    pub head_error: Vec<f64>,
    /// ZMP x, m.
    pub zmp_x: Vec<f64>,
    /// Support polygon [min, max] along x, m.
    pub support_min: Vec<f64>,
    pub support_max: Vec<f64>,
    /// Contact state per foot: 0 none, 1 heel, 2 toe, 3 surface, 4 slip.
    pub contact_right: Vec<u8>,
    pub contact_left: Vec<u8>,
    /// (t s, q, contacts) for snapshot figures and the GIF.
    pub snapshots: Vec<(f64, Vec<f64>, Vec<Contact>)>,
}

/// A walk's sample table as the simulator keeps it (`WalkResult::columns` / `rows`), plus what is not numeric.
#[derive(Clone, Copy, Debug)]
pub struct SampleTable<'a> {
    /// Column names: `t`, `q_<joint>` for every joint in model order, `zmp_x`, `support_min_x`, `support_max_x`,
    /// `head_z`, `head_err_z`, `drmsi` (others are ignored; all but `t` and `drmsi` optional).
    pub columns: &'a [String],
    /// Row-major samples, `columns.len()` values each.
    pub rows: &'a [f64],
    /// Foot states per sample, `[right, left]` (index = `Side::index()`), coded 0 none, 1 heel, 2 toe, 3 surface, 4 slip (may be empty).
    pub feet: &'a [[u8; 2]],
    /// DRM contact state per sample, support foot first (may be empty: then no snapshots and no surface marks).
    pub contacts: &'a [Vec<Contact>],
    /// Snapshot spacing, s (snapshots need the `q_` columns and `contacts`); 0 for none.
    pub snapshot_dt: f64,
}

impl WalkSeries {
    /// Builds a series from a sample table. Errors name the missing column or the inconsistent length.
    pub fn from_table(
        label: &str,
        posture: &str,
        gain: [f64; 3],
        rise: f64,
        model: &crate::model::Model,
        table: &SampleTable,
    ) -> Result<WalkSeries> {
        let file = "walk sample table";
        let nc = table.columns.len();
        if nc == 0 || table.rows.len() % nc != 0 {
            return Err(Error::invalid(
                file,
                "rows",
                format!("{} values do not fill rows of {nc} columns", table.rows.len()),
            ));
        }
        let n = table.rows.len() / nc;
        for (name, len) in [("feet", table.feet.len()), ("contacts", table.contacts.len())] {
            if len != 0 && len != n {
                return Err(Error::invalid(file, name, format!("{len} entries for {n} samples")));
            }
        }
        let col = |name: &str| table.columns.iter().position(|c| c == name);
        let series = |name: &str| -> Vec<f64> {
            col(name)
                .map(|k| (0..n).map(|i| table.rows[i * nc + k]).collect())
                .unwrap_or_default()
        };
        let required = |name: &str| -> Result<Vec<f64>> {
            col(name)
                .map(|k| (0..n).map(|i| table.rows[i * nc + k]).collect())
                .ok_or_else(|| Error::invalid(file, "columns", format!("no `{name}` column")))
        };
        let t = required("t")?;
        let drmsi = required("drmsi")?;
        let qcols: Option<Vec<usize>> = model.joint_name.iter().map(|j| col(&format!("q_{j}"))).collect();
        let mut snapshots = Vec::new();
        if let (Some(qc), true) = (&qcols, table.snapshot_dt > 0.0 && !table.contacts.is_empty()) {
            let mut next = f64::NEG_INFINITY;
            for i in 0..n {
                // Samples without a contact state (e.g. before the first contact detection) are skipped.
                if t[i] + 1e-9 >= next && !table.contacts[i].is_empty() {
                    let q = qc.iter().map(|&k| table.rows[i * nc + k]).collect();
                    snapshots.push((t[i], q, table.contacts[i].clone()));
                    next = t[i] + table.snapshot_dt;
                }
            }
        }
        // Support foot (first DRM contact) in surface contact, and that foot's own state surface when states are
        // given. The sample where the support passes to the other foot counts as not in contact, so that every
        // new support foot's surface contact starts a run (its first sample is an instant marked in Fig. 10).
        let support = |i: usize| table.contacts.get(i).and_then(|c| c.first().copied());
        let surface_contact = (0..table.contacts.len())
            .map(|i| {
                let Some(c) = support(i) else { return false };
                let own = table.feet.get(i).is_none_or(|f| f[c.side.index()] == 3);
                let switched = i > 0 && support(i - 1).is_some_and(|p| p.side != c.side);
                c.kind == crate::dynamics::contact::ContactKind::Surface && own && !switched
            })
            .collect();
        Ok(WalkSeries {
            label: label.to_string(),
            posture: posture.to_string(),
            gain,
            rise,
            drmsi,
            surface_contact,
            head_z: series("head_z"),
            head_error: series("head_err_z"),
            zmp_x: series("zmp_x"),
            support_min: series("support_min_x"),
            support_max: series("support_max_x"),
            contact_right: table.feet.iter().map(|f| f[0]).collect(),
            contact_left: table.feet.iter().map(|f| f[1]).collect(),
            snapshots,
            t,
        })
    }
}

/// A one-variable sweep of the optimum DRMSI (or of the DRMSI) against a fixed variable.
#[derive(Clone, Debug, Default)]
pub struct SweepCurve {
    /// Variable name: a joint name (values in rad) or `waist_height` / another length (values in m).
    pub var: String,
    pub values: Vec<f64>,
    pub drmsi: Vec<f64>,
    /// (value, DRMSI) of the free optimum, marked on the curve.
    pub optimum: Option<(f64, f64)>,
}

/// Everything the report draws. Empty parts are skipped.
pub struct ReportInputs<'a> {
    pub problem: &'a Problem,
    /// Postures to compare, typically [nominal, optimal].
    pub postures: Vec<PostureFigure>,
    /// Optimiser history (objective = −DRMSI / DRMSI_nominal).
    pub history: Vec<IterRecord>,
    pub walks: Vec<WalkSeries>,
    /// Walks over several ladder rises (Fig. 12); may be empty.
    pub rises: Vec<WalkSeries>,
    pub sweep: Option<SweepCurve>,
    /// (title, preformatted text table).
    pub tables: Vec<(String, String)>,
    /// The problem file as run (with overrides), echoed in the HTML.
    pub problem_json: serde_json::Value,
    /// Relative names of CSV/JSON files already in the output folder, linked from the HTML.
    pub data_files: Vec<String>,
}

impl ReportInputs<'_> {
    /// DRMSI of the nominal posture (the first posture labelled "nominal", else the first posture), if any.
    pub fn nominal_drmsi(&self) -> Option<f64> {
        self.postures
            .iter()
            .find(|p| p.label.eq_ignore_ascii_case("nominal"))
            .or(self.postures.first())
            .map(|p| p.drmsi)
            .filter(|d| d.is_finite() && *d > 0.0)
    }

    /// The walk animated in the GIF and shown in the snapshot strip: the first optimal walk with snapshots, else
    /// the first walk with snapshots.
    pub fn animated_walk(&self, optimal_only: bool) -> Option<&WalkSeries> {
        let with = |w: &&WalkSeries| !w.snapshots.is_empty();
        let opt = self.walks.iter().filter(with).find(|w| w.posture == "optimal");
        if optimal_only {
            opt
        } else {
            opt.or_else(|| self.walks.iter().find(with))
        }
    }
}

/// One output file of the report.
pub trait Output {
    /// File name inside the report folder.
    fn file_name(&self) -> &'static str;
    /// One-line caption for the HTML.
    fn caption(&self) -> &'static str;
    /// Whether the inputs hold the data this output needs.
    fn applies(&self, inputs: &ReportInputs) -> bool;
    /// Renders to `path` (a staging file; [`write_report`] moves it into place).
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()>;
}

/// Every figure output, in report order (the HTML page is written last, by [`write_report`]).
pub fn outputs() -> Vec<Box<dyn Output>> {
    vec![
        Box::new(postures::Postures),
        Box::new(time_series::DrmsiTime),
        Box::new(time_series::DrmsiRises),
        Box::new(walk_detail::WalkDetail),
        Box::new(snapshots::Snapshots),
        Box::new(sweep::Sweep),
        Box::new(convergence::Convergence),
        Box::new(gif::WalkGif),
    ]
}

fn io_err(file: &Path, err: std::io::Error) -> Error {
    Error::Io {
        file: file.display().to_string(),
        err,
    }
}

/// Checks what a renderer would otherwise trip on: series of unequal length, non-finite times.
fn validate(inputs: &ReportInputs) -> Result<()> {
    let bad = |what: String| {
        Error::invalid(
            "report inputs",
            what,
            "every series of a walk must have as many samples as t",
        )
    };
    for (k, w) in inputs.walks.iter().chain(&inputs.rises).enumerate() {
        let n = w.t.len();
        let lens = [
            ("drmsi", w.drmsi.len()),
            ("surface_contact", w.surface_contact.len()),
            ("head_z", w.head_z.len()),
            ("head_error", w.head_error.len()),
            ("zmp_x", w.zmp_x.len()),
            ("support_min", w.support_min.len()),
            ("support_max", w.support_max.len()),
            ("contact_right", w.contact_right.len()),
            ("contact_left", w.contact_left.len()),
        ];
        for (name, l) in lens {
            // Optional series may be empty; present ones must match.
            if l != 0 && l != n {
                return Err(bad(format!("walk {k} ({}) {name}: {l} samples, t has {n}", w.label)));
            }
        }
        if w.t.iter().any(|t| !t.is_finite()) {
            return Err(Error::invalid(
                "report inputs",
                format!("walk {k} t"),
                "times must be finite",
            ));
        }
        let nq = inputs.problem.model.nv;
        if w.snapshots.iter().any(|(_, q, _)| q.len() != nq) {
            return Err(Error::invalid(
                "report inputs",
                format!("walk {k} snapshots"),
                format!("each q must have {nq} entries"),
            ));
        }
    }
    let nq = inputs.problem.model.nv;
    for (k, p) in inputs.postures.iter().enumerate() {
        if p.q.len() != nq {
            return Err(Error::invalid(
                "report inputs",
                format!("postures[{k}].q"),
                format!("{} entries, the model has {nq}", p.q.len()),
            ));
        }
    }
    if let Some(s) = &inputs.sweep {
        if s.values.len() != s.drmsi.len() {
            return Err(Error::invalid(
                "report inputs",
                "sweep",
                "values and drmsi differ in length",
            ));
        }
    }
    Ok(())
}

/// Writes every figure whose data is present, the GIF (if an optimal walk with snapshots exists) and
/// `report.html` into `dir` (created if missing). Returns the files written. Everything is rendered into a staging
/// folder inside `dir` first; only when all succeeded are the files renamed into place (each rename atomic), so a
/// failure leaves the folder as it was.
pub fn write_report(dir: &Path, inputs: &ReportInputs) -> Result<Vec<PathBuf>> {
    validate(inputs)?;
    draw::ensure_fonts()?;
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let stage = dir.join(format!(".report-staging-{}", std::process::id()));
    if stage.exists() {
        std::fs::remove_dir_all(&stage).map_err(|e| io_err(&stage, e))?;
    }
    std::fs::create_dir(&stage).map_err(|e| io_err(&stage, e))?;
    let result = render_all(&stage, inputs).and_then(|names| {
        let mut written = Vec::new();
        for name in names {
            let (from, to) = (stage.join(&name), dir.join(&name));
            std::fs::rename(&from, &to).map_err(|e| io_err(&to, e))?;
            written.push(to);
        }
        Ok(written)
    });
    let _ = std::fs::remove_dir_all(&stage);
    result
}

/// Renders all outputs into `stage`; returns their file names, `report.html` last.
fn render_all(stage: &Path, inputs: &ReportInputs) -> Result<Vec<String>> {
    let mut done: Vec<(String, String)> = Vec::new();
    for o in outputs() {
        if o.applies(inputs) {
            o.render(&stage.join(o.file_name()), inputs)?;
            done.push((o.file_name().to_string(), o.caption().to_string()));
        }
    }
    let page = html::page(inputs, &done, stage.parent().unwrap_or(Path::new(".")));
    let p = stage.join("report.html");
    std::fs::write(&p, page).map_err(|e| io_err(&p, e))?;
    let mut names: Vec<String> = done.into_iter().map(|(n, _)| n).collect();
    names.push("report.html".into());
    Ok(names)
}
