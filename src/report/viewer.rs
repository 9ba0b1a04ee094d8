//! The interactive walk viewer of report.html: a time slider that scrubs the nominal and optimal walks of one gain
//! set side by side with their DRMEs, cursor-linked to DRMSI(t), head height and ZMP margin, with zoomable time
//! axes. Offline: the data is JSON inside the page and the drawing a small script of our own writing SVG (no
//! library, no network). `report.html#t=3.0` opens it at t = 3.0 s.
//!
//! Frames are the walks' snapshots (every 1/[`super::gif::FPS`] s, as walk.gif); the series are the walks' output
//! samples, thinned to at most [`MAX_POINTS`] per curve for the page's size.

use super::stick::{self, Figure};
use super::walk_series::WalkSeries;
use super::ReportInputs;
use serde_json::{json, Value};

/// Most points per time-series curve in the page.
pub const MAX_POINTS: usize = 800;

/// Rounds a length (m) or a σ-scaled length to 0.1 mm: the page's drawing resolution.
fn mm(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

/// A snapshot's drawing: segments `[x1, z1, x2, z2, left]`, the frozen (pale) ones, DRMEs
/// `[cx, cz, a, b, angle]` (m, m, m, m, rad) already scaled, and the DRMSI at that state.
fn frame(t: f64, f: &Figure, scale: f64) -> Value {
    let seg: Vec<Value> = f
        .segments
        .iter()
        .map(|(a, b, left)| json!([mm(a[0]), mm(a[1]), mm(b[0]), mm(b[1]), u8::from(*left)]))
        .collect();
    let frozen: Vec<Value> = f
        .frozen
        .iter()
        .map(|(a, b)| json!([mm(a[0]), mm(a[1]), mm(b[0]), mm(b[1])]))
        .collect();
    let ell: Vec<Value> = f
        .ellipses
        .iter()
        .map(|e| {
            let (a, b) = (scale * e.semi_axes[0], scale * e.semi_axes[1]);
            json!([
                mm(e.centre[0]),
                mm(e.centre[1]),
                mm(a),
                mm(b),
                (e.angle * 1e4).round() / 1e4
            ])
        })
        .collect();
    let drmsi = if f.drmsi.is_finite() {
        json!(f.drmsi)
    } else {
        Value::Null
    };
    json!({"t": (t * 1e4).round() / 1e4, "drmsi": drmsi, "seg": seg, "frozen": frozen, "ell": ell})
}

/// Every `stride`-th value of `v` (and its last), finite values only kept as numbers.
fn thin(v: &[f64], stride: usize) -> Vec<Value> {
    let mut idx: Vec<usize> = (0..v.len()).step_by(stride.max(1)).collect();
    if v.len() > 1 && idx.last() != Some(&(v.len() - 1)) {
        idx.push(v.len() - 1);
    }
    idx.iter()
        .map(|&i| if v[i].is_finite() { json!(v[i]) } else { Value::Null })
        .collect()
}

/// The walk's curves: time (s), DRMSI, head height (m) and ZMP margin (mm, distance to the nearer support edge).
fn series(w: &WalkSeries) -> Value {
    let n = w.t.len();
    let stride = n.div_ceil(MAX_POINTS).max(1);
    // walk_detail.png's margin; NaN where a walk has no ZMP series (the curves stay aligned with t).
    let mut margin = super::walk_detail::zmp_margin_mm(w);
    margin.resize(n, f64::NAN);
    json!({
        "t": thin(&w.t, stride),
        "drmsi": thin(&w.drmsi, stride),
        "head_z": thin(&w.head_z, stride),
        "zmp_margin_mm": thin(&margin, stride),
    })
}

/// The viewer's data: the animated walks (walk.gif's: the first gain set's nominal and optimal), their frames at
/// one ellipse scale and their curves; `None` without a walk that has snapshots.
pub fn data(inputs: &ReportInputs) -> Option<Value> {
    let walks = super::gif::animated(inputs);
    if walks.iter().all(|w| w.snapshots.is_empty()) {
        return None;
    }
    let pb = &inputs.problem;
    let figs: Vec<Vec<(f64, Figure)>> = walks
        .iter()
        .map(|w| {
            w.snapshots
                .iter()
                .map(|(t, q, c)| (*t, stick::posture_figure(pb, q, c, None)))
                .collect()
        })
        .collect();
    let (scale, _, bb) = super::gif::frame_scale(figs.iter().flatten().map(|f| &f.1));
    let out: Vec<Value> = walks
        .iter()
        .zip(&figs)
        .map(|(w, fs)| {
            let frames: Vec<Value> = fs.iter().map(|(t, f)| frame(*t, f, scale)).collect();
            json!({"posture": w.posture, "label": w.label, "frames": frames, "series": series(w)})
        })
        .collect();
    let g = walks[0].gain;
    let pad = 0.5 * (bb[3] - bb[2]).max(0.1);
    let (surf, _) = super::draw::terrain_polygon(pb.terrain, bb[0] - pad, bb[1] + pad, bb[2]);
    let terrain: Vec<Value> = surf.iter().map(|(x, z)| json!([mm(*x), mm(*z)])).collect();
    Some(json!({
        "terrain": terrain,
        "gain": format!("K_p = diag[{}, {}, {}] N/m", g[0], g[1], g[2]),
        "sigma_unit": stick::sigma_unit(pb.index),
        "scale": scale,
        "bbox": bb.map(mm),
        "walks": out,
    }))
}

/// The viewer's section of report.html (empty without data): the markup, the data and the script.
pub fn section(inputs: &ReportInputs) -> String {
    let Some(d) = data(inputs) else { return String::new() };
    // `</` cannot end the script early: JSON strings are escaped for it.
    let json = d.to_string().replace("</", "<\\/");
    format!(
        "<h2 id=\"viewer-h2\">Walk viewer</h2>\n{MARKUP}\n<script type=\"application/json\" id=\"viewer-data\">{json}\
         </script>\n<script>{SCRIPT}</script>\n"
    )
}

const MARKUP: &str = include_str!("viewer.html");
const SCRIPT: &str = include_str!("viewer.js");
