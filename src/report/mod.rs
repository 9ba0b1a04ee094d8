//! Reporting layer (`report/`): PNG figures and an animated GIF drawn with plotters'
//! pure-Rust bitmap path (DejaVu Sans registered through ab_glyph, so nothing needs fontconfig or system fonts),
//! and `report.html` tying them together with the summary tables, the problem file and links to the data files.
//!
//! One file per output kind, each an [`Output`]; [`write_report`] renders every output whose data is present into
//! the folder it is given: the staging folder of an output set (`scenario::staging`), swapped in whole, so a failed
//! run leaves no half-written report. Units: SI throughout (s, m, rad); DRMSI in the index's own unit (see
//! [`crate::manipulability::settings::IndexSettings`]).

pub mod contact_snapshots;
mod convergence;
pub mod draw;
pub mod gif;
mod gif_encode;
mod html;
pub mod postures;
pub mod rises;
pub mod series_panel;
mod snapshots;
pub mod stick;
mod sweep;
mod table;
pub mod time_plan;
pub mod time_series;
pub mod truth;
pub mod viewer;
mod walk_detail;
mod walk_series;

use crate::dynamics::contact::Contact;
use crate::error::{Error, Result};
use crate::manipulability::IndexSettings;
use crate::model::Model;
use crate::optimize::IterRecord;
use crate::terrain::TerrainSpec;
use std::path::{Path, PathBuf};

pub use convergence::title as convergence_title;
pub use draw::PanelMap;
pub use table::Table;
pub use walk_series::{SampleTable, WalkSeries};

/// What the report needs of the problem it draws: the robot, the index settings the DRMEs are recomputed with,
/// the terrain under the figures, the joints drawn as frozen, and what names the run in the HTML. The problem
/// layer builds it (`Problem::report_inputs`); the report never sees the problem itself.
#[derive(Clone, Debug)]
pub struct ReportProblem<'a> {
    /// The robot (q layout, bodies, feet).
    pub model: &'a Model,
    /// DRM / DRMSI settings the figures evaluate the DRMEs with.
    pub index: &'a IndexSettings,
    /// The ground drawn under every stick figure (world frame, m).
    pub terrain: &'a TerrainSpec,
    /// Names of the joints the optimiser freezes (their bodies are drawn pale, behind the rest).
    pub frozen_joints: Vec<String>,
    /// Problem name (the report's title).
    pub name: &'a str,
    /// Problem description (the report's first paragraph).
    pub description: &'a str,
    /// Problem file name, as loaded (shown in the report and in errors).
    pub file: &'a str,
    /// `--set PATH=VALUE` overrides applied on top of the file, in order.
    pub overrides: &'a [String],
    /// The DRM workspaces every figure of the report evaluates its DRMEs with, one per contact state, built on
    /// first use and shared by all figures and GIF frames (behind a lock: figures may be drawn in parallel).
    pub drm: std::sync::Arc<std::sync::Mutex<crate::manipulability::DrmCache>>,
}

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

/// A one-variable sweep of the optimum DRMSI (or of the DRMSI) against a fixed variable.
#[derive(Clone, Debug, Default)]
pub struct SweepCurve {
    /// Variable name: a joint name (values in rad) or `waist_height` / another length (values in m).
    pub var: String,
    /// Values of the variable (rad or m), in sweep order.
    pub values: Vec<f64>,
    /// Optimum DRMSI at each value (the index's own unit).
    pub drmsi: Vec<f64>,
    /// (value, DRMSI) of the free optimum, marked on the curve.
    pub optimum: Option<(f64, f64)>,
}

/// Everything the report draws. Empty parts are skipped. `Problem::report_inputs` gives one with the problem's
/// part filled and every other part empty; callers fill the rest (`ReportInputs { postures, ..pb.report_inputs() }`).
pub struct ReportInputs<'a> {
    /// What the report needs of the problem.
    pub problem: ReportProblem<'a>,
    /// Postures to compare, typically [nominal, optimal].
    pub postures: Vec<PostureFigure>,
    /// Optimiser history (objective = −DRMSI / DRMSI_nominal; accepted steps only).
    pub history: Vec<IterRecord>,
    /// Iterations the optimiser ran (the history may end earlier: rejected steps leave no record).
    pub iterations: usize,
    /// Which start the history is of, as the convergence figure says it (`start "random 4", the best of 8`);
    /// empty when unknown.
    pub history_start: String,
    /// Walks to plot (nominal and optimal per gain set, typically).
    pub walks: Vec<WalkSeries>,
    /// Walks over several ladder rises (Fig. 12); may be empty.
    pub rises: Vec<WalkSeries>,
    /// The waist-height (or another variable's) sweep of the optimum DRMSI, if one was run.
    pub sweep: Option<SweepCurve>,
    /// Summary tables, each written once as an HTML table.
    pub tables: Vec<Table>,
    /// Paragraphs of plain text after the tables (e.g. the verdict), one per line.
    pub notes: Vec<String>,
    /// Embed the images as data URIs, so that `report.html` alone is the whole report.
    pub embed_images: bool,
    /// The problem file as run (with overrides), echoed in the HTML.
    pub problem_json: serde_json::Value,
    /// Relative names of CSV/JSON files already in the output folder, linked from the HTML.
    pub data_files: Vec<String>,
}

impl<'a> ReportInputs<'a> {
    /// Inputs with `problem` filled and nothing to draw yet (no postures, walks, sweep, tables or notes); the
    /// problem JSON echoed in the HTML is `problem_json`.
    pub fn new(problem: ReportProblem<'a>, problem_json: serde_json::Value) -> ReportInputs<'a> {
        ReportInputs {
            problem,
            postures: Vec::new(),
            history: Vec::new(),
            iterations: 0,
            history_start: String::new(),
            walks: Vec::new(),
            rises: Vec::new(),
            sweep: None,
            tables: Vec::new(),
            notes: Vec::new(),
            embed_images: false,
            problem_json,
            data_files: Vec::new(),
        }
    }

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
    /// Renders to `path` (in the folder [`write_report`] was given).
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()>;
}

/// Every figure output, in report order (the HTML page is written last, by [`write_report`]).
pub fn outputs() -> Vec<Box<dyn Output>> {
    vec![
        Box::new(postures::Postures),
        Box::new(time_series::DrmsiTime),
        Box::new(rises::DrmsiRises),
        Box::new(walk_detail::WalkDetail),
        Box::new(snapshots::Snapshots),
        Box::new(contact_snapshots::ContactSnapshots),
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
        if w.snapshots
            .iter()
            .chain(&w.contact_snapshots)
            .any(|(_, q, _)| q.len() != nq)
        {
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
/// `report.html` into `dir` (created if missing). Returns the files written. The inputs are checked before
/// anything is written; `dir` is meant to be a staging folder (`scenario::staging::OutputSet`), so that a failure
/// while rendering leaves the output folder as it was.
pub fn write_report(dir: &Path, inputs: &ReportInputs) -> Result<Vec<PathBuf>> {
    validate(inputs)?;
    draw::ensure_fonts()?;
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let names = render_all(dir, inputs)?;
    Ok(names.into_iter().map(|n| dir.join(n)).collect())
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
    let page = html::page(inputs, &done, stage, stage);
    let p = stage.join("report.html");
    std::fs::write(&p, page).map_err(|e| io_err(&p, e))?;
    let mut names: Vec<String> = Vec::new();
    for (n, _) in done {
        // Figures drawn by `draw::png_and_svg` have an SVG twin.
        let svg = draw::svg_path(Path::new(&n)).display().to_string();
        let has_svg = n.ends_with(".png") && stage.join(&svg).is_file();
        names.push(n);
        if has_svg {
            names.push(svg);
        }
    }
    names.push("report.html".into());
    Ok(names)
}
