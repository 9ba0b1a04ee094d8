//! `drmsi_time.png` (the paper's Fig. 10: DRMSI vs time over the 2.5–3.5 s window, one panel per gain set with
//! its surface-contact means, plus a whole-walk panel) and `drmsi_rises.png` (Fig. 12, drawn in
//! [`super::rises`]). What is drawn is decided by [`super::time_plan`]; this file executes the plan.

use super::draw::{self, derr, Area, Drawing};
use super::series_panel::{self, Curve, Panel};
use super::time_plan::{self, PanelPlan, Plan};
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

pub use super::time_plan::{MAX_PANELS, WINDOW};

/// `drmsi_time.png`: DRMSI over time of every walk, then one panel per gain set (the paper's Fig. 10).
pub struct DrmsiTime;

/// Size of the two multi-panel figures, px.
pub const TALL: (u32, u32) = (1200, 1000);

impl Output for DrmsiTime {
    fn file_name(&self) -> &'static str {
        "drmsi_time.png"
    }
    fn caption(&self) -> &'static str {
        "DRMSI at every simulation sample (not a mean) along the walk (cf. Fig. 10): top, the whole walk; below, \
         the paper's 2.5–3.5 s window, one panel per visual-lifting gain set on one shared y axis. Nominal \
         dashed, optimal solid; filled circles mark the samples where the support foot comes into surface \
         contact, and each window panel's title gives the mean over those surface-contact samples (the number \
         the paper's claim rests on). Curves that coincide are drawn stacked (widest first) and the panel title \
         says so. Log axis only where the data span more than a factor 20."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.walks.iter().any(|w| !w.drmsi.is_empty())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render_time(path, &inputs.walks).map(|_| ())
    }
}

/// What a figure drew: its DRMSI panels' pixel maps (for `drmsi_time`: the whole walk first, then one per gain
/// set) and the plan they were drawn from.
#[derive(Clone, Debug)]
pub struct Layout {
    /// The panels drawn, in drawing order.
    pub panels: Vec<Panel>,
    /// What was decided before drawing: titles, curve styles, legend, bars.
    pub plan: Plan,
}

/// Colour of a walk in `drmsi_time`: one per gain set.
pub fn series_color(walks: &[WalkSeries], k: usize) -> RGBColor {
    let gs = time_plan::gains(walks);
    let idx = gs.iter().position(|g| *g == walks[k].gain).unwrap_or(0);
    draw::PALETTE[idx % draw::PALETTE.len()]
}

/// Draws `drmsi_time.png` (and its SVG).
pub fn render_time(path: &Path, walks: &[WalkSeries]) -> Result<Layout> {
    draw::png_and_svg(path, TALL, &TimePlot(walks))
}

/// The curves of a planned panel.
pub fn curves<'w>(walks: &'w [WalkSeries], p: &PanelPlan) -> Vec<Curve<'w>> {
    p.curves
        .iter()
        .map(|d| Curve {
            walk: &walks[d.walk],
            colour: RGBColor(d.colour.0, d.colour.1, d.colour.2),
            dashed: d.dashed,
            width: d.width,
        })
        .collect()
}

/// Splits off the legend strip (and one line per warning) at the top of `root`, draws it, returns the rest.
pub fn legend_strip<DB: DrawingBackend>(root: &Area<DB>, plan: &Plan, path: &Path) -> Result<Area<DB>> {
    let rows = if plan.legend.is_empty() { 0 } else { 64 };
    let h = rows + 24 * plan.warnings.len() as u32;
    if h == 0 {
        return Ok(root.clone());
    }
    let (top, rest) = root.split_vertically(h);
    let (legend, warn) = top.split_vertically(rows);
    if rows > 0 {
        series_panel::legend(&legend, &plan.legend, path)?;
    }
    let f = draw::font(draw::TICK - 1).color(&RGBColor(180, 30, 30));
    for (i, w) in plan.warnings.iter().enumerate() {
        warn.draw(&Text::new(w.clone(), (20, 24 * i as i32 + 2), f.clone()))
            .map_err(derr(path))?;
    }
    Ok(rest)
}

struct TimePlot<'w>(&'w [WalkSeries]);

impl Drawing for TimePlot<'_> {
    type Layout = Layout;
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<Layout> {
        let walks = self.0;
        let plan = time_plan::time_plan(walks);
        let root = root.titled(&plan.title, draw::bold(draw::TITLE)).map_err(derr(path))?;
        let rest = legend_strip(&root, &plan, path)?;
        let (_, h) = rest.dim_in_pixel();
        let (top, bottom) = rest.split_vertically(h * 45 / 100);
        let whole = &plan.panels[0];
        let mut panels = vec![series_panel::draw_panel(
            &top,
            &curves(walks, whole),
            whole.span,
            None,
            &whole.title,
            true,
            path,
        )?];
        let windows = &plan.panels[1..];
        let all: Vec<Curve> = windows.iter().flat_map(|p| curves(walks, p)).collect();
        let shared = windows.first().map(|p| series_panel::y_range(&all, p.span));
        let (w, _) = bottom.dim_in_pixel();
        let n = windows.len().max(1);
        let cols: Vec<u32> = (1..n).map(|k| w * k as u32 / n as u32).collect();
        for (p, area) in windows
            .iter()
            .zip(bottom.split_by_breakpoints(cols, Vec::<u32>::new()).iter())
        {
            panels.push(series_panel::draw_panel(
                area,
                &curves(walks, p),
                p.span,
                shared,
                &p.title,
                true,
                path,
            )?);
        }
        Ok(Layout { panels, plan })
    }
}
