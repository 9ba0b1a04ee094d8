//! `contact_snapshots.png` / `.svg` (the paper's Fig. 9): for each gain set's optimal walk, the robot with its
//! DRMEs at the surface-contact instants inside the Fig. 10 window, side by side ([`COLS`] panels a row, gain
//! set by gain set), all panels at one equal-axes scale and one ellipse scale.

use super::draw::{self, derr, Area, Drawing, PanelMap};
use super::stick::{self, Figure};
use super::time_series::WINDOW;
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

/// `contact_snapshots.png`: the robot with its DRMEs at the surface-contact instants of each gain set's walk (Fig. 9).
pub struct ContactSnapshots;

/// Most gain sets drawn.
pub const MAX_GAINS: usize = 4;
/// Most instants drawn per gain set.
pub const MAX_INSTANTS: usize = 3;
/// Panels per row.
pub const COLS: usize = 4;
/// Panel size (width, height), px.
pub const CELL: (u32, u32) = (300, 430);

impl Output for ContactSnapshots {
    fn file_name(&self) -> &'static str {
        "contact_snapshots.png"
    }
    fn caption(&self) -> &'static str {
        "The optimal walk (the nominal one where no optimal walk ran) of each visual-lifting gain set at its surface-contact instants in the \
         2.5–3.5 s window (cf. Fig. 9; the walk's first instants when the window holds none), with the DRMEs at \
         the index-link tips; each title gives the DRMSI at that sample. Equal axes, one ellipse scale; the \
         legend's bar is a semi-axis of the stated σ, ×10ᵏ marks an ellipse drawn 10ᵏ times larger."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        !rows(inputs).is_empty()
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        let n: usize = rows(inputs).iter().map(|r| r.1.len()).sum();
        // The full width whatever the columns: the legend row needs it.
        let size = (CELL.0 * COLS as u32, 90 + CELL.1 * n.div_ceil(cols(n)) as u32);
        draw::png_and_svg(path, size, &Plot(inputs))
    }
}

/// Columns of the grid for `n` panels: at least √n (no taller than wide) and at most [`COLS`], leaving the
/// fewest empty cells (the most columns on a tie): 6 panels are 3 × 2, not 4 + 2 with two empty slots.
pub fn cols(n: usize) -> usize {
    let least = ((n.max(1) as f64).sqrt().ceil() as usize).min(COLS);
    (least..=COLS)
        .rev()
        .min_by_key(|&c| n.max(1).div_ceil(c) * c - n.max(1))
        .unwrap_or(COLS)
}

/// The figure's title, from the postures of the walks it draws: "Nominal walks at …" when no gain set has an
/// optimal walk with snapshots.
pub fn title(inputs: &ReportInputs) -> String {
    let postures: Vec<&str> = rows(inputs).iter().map(|(w, _)| w.posture.as_str()).collect();
    format!(
        "{} at their surface-contact instants, with DRMEs",
        super::truth::postures_title(&postures)
    )
}

/// (walk, instants picked) per row: each gain set's optimal walk (else its first walk) with contact snapshots.
fn rows<'r>(inputs: &'r ReportInputs) -> Vec<(&'r WalkSeries, Vec<usize>)> {
    let mut gains: Vec<[f64; 3]> = Vec::new();
    for w in &inputs.walks {
        if !gains.contains(&w.gain) {
            gains.push(w.gain);
        }
    }
    gains
        .iter()
        .filter_map(|g| {
            let of_gain = || {
                inputs
                    .walks
                    .iter()
                    .filter(|w| w.gain == *g && !w.contact_snapshots.is_empty())
            };
            let w = of_gain()
                .find(|w| w.posture == "optimal")
                .or_else(|| of_gain().next())?;
            let s = &w.contact_snapshots;
            let mut picks: Vec<usize> = (0..s.len())
                .filter(|&i| s[i].0 >= WINDOW.0 && s[i].0 <= WINDOW.1)
                .collect();
            if picks.is_empty() {
                picks = (0..s.len()).collect();
            }
            picks.truncate(MAX_INSTANTS);
            Some((w, picks))
        })
        .take(MAX_GAINS)
        .collect()
}

struct Plot<'r, 'a>(&'r ReportInputs<'a>);

impl Drawing for Plot<'_, '_> {
    type Layout = ();
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<()> {
        let inputs = self.0;
        let pb = &inputs.problem;
        let rows = rows(inputs);
        let mut figs: Vec<Vec<Figure>> = rows
            .iter()
            .map(|(w, picks)| {
                picks
                    .iter()
                    .map(|&i| {
                        let (_, q, c) = &w.contact_snapshots[i];
                        stick::posture_figure(pb, q, c, None)
                    })
                    .collect()
            })
            .collect();
        let all = || figs.iter().flatten();
        let height = all().map(stick::body_height).fold(0.0, f64::max).max(0.1);
        let semi = 0.5 * super::postures::BODY_FRACTION * height;
        let scale = stick::ellipse_scale(all().map(|f| f.sigma_max), semi);
        // Common window: the widest body (plus the ellipse room) and the z range of all.
        let (mut wx, mut z0, mut z1) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
        for f in figs.iter_mut().flatten() {
            let mut body = f.clone();
            body.ellipses.clear();
            let b = body.bbox();
            if b.iter().all(|v| v.is_finite()) {
                wx = wx.max(b[1] - b[0]);
                z0 = z0.min(b[2]);
                z1 = z1.max(b[3]);
            }
            stick::rescale(f, scale);
        }
        if !z0.is_finite() {
            (wx, z0, z1) = (0.6, 0.0, 1.6);
        }
        let (wx, z0, z1) = (wx + 2.0 * semi, z0.min(0.0) - 0.05, z1 + semi);
        let root = root
            .titled(&title(inputs), draw::bold(draw::TITLE - 2))
            .map_err(derr(path))?;
        let (ww, hh) = root.dim_in_pixel();
        let (grid, legend_row) = root.split_vertically(hh - 44);
        let n: usize = rows.iter().map(|r| r.1.len()).sum();
        let nc = cols(n);
        let nr = n.div_ceil(nc).max(1) as u32;
        let row_breaks: Vec<u32> = (1..nr).map(|k| (hh - 44) * k / nr).collect();
        let col_breaks: Vec<u32> = (1..nc as u32).map(|k| ww * k / nc as u32).collect();
        let cells = grid.split_by_breakpoints(col_breaks, row_breaks);
        let (margin, xl, yl) = (6u32, 44u32, 54u32);
        let mut px_per_m = f64::NAN;
        let panels = rows
            .iter()
            .zip(&mut figs)
            .flat_map(|((w, picks), fs)| picks.iter().zip(fs.iter_mut()).map(move |(&i, f)| (*w, i, f)));
        for ((w, i, f), area) in panels.zip(cells.iter()) {
            let t = w.contact_snapshots[i].0;
            let d = super::snapshots::interp(w, t).unwrap_or(f.drmsi);
            let head = super::truth::gain_name(w.gain);
            let area = area.titled(&head, draw::font(draw::TICK - 2)).map_err(derr(path))?;
            let area = area
                .titled(
                    &format!("t = {t:.2} s, DRMSI {}", draw::full(d)),
                    draw::font(draw::TICK - 2),
                )
                .map_err(derr(path))?;
            let b = f.bbox();
            let cx = if b[0].is_finite() { 0.5 * (b[0] + b[1]) } else { 0.0 };
            let mut chart =
                draw::equal_axes_chart(&area, [cx - 0.5 * wx, cx + 0.5 * wx, z0, z1], margin, xl, yl, path)?;
            let map = PanelMap::of(&chart);
            px_per_m = (map.px.1 - map.px.0) as f64 / (map.x.1 - map.x.0);
            stick::magnify_small(f, px_per_m);
            let lab = |v: &f64| format!("{v:.1}");
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("z (m)")
                .axis_desc_style(draw::font(draw::TICK - 2))
                .label_style(draw::font(draw::TICK - 3))
                .x_label_formatter(&lab)
                .y_label_formatter(&lab)
                .x_labels(4)
                .y_labels(5)
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .draw()
                .map_err(derr(path))?;
            draw::draw_terrain(&mut chart, pb.terrain, path)?;
            stick::draw_figure(&mut chart, f, None, 2, path)?;
        }
        stick::legend_row(&legend_row, scale * px_per_m, stick::sigma_unit(pb.index), path)
    }
}
