//! `drmsi_rises.png` (the paper's Fig. 12): DRMSI vs time per ladder rise on one shared axis, degraded walks
//! marked in their panel titles and in red under the legend, and per walk two bars on an axis from zero: the mean
//! over the samples in surface contact (the state the paper compares) and, pale beside it, the whole-walk mean
//! with its numerical noise. The plan is [`super::time_plan::rises_plan`].

use super::draw::{self, derr, Area, Drawing};
use super::series_panel;
use super::time_plan::{self, Bar};
use super::time_series::{curves, legend_strip, Layout, TALL};
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// `drmsi_rises.png`: DRMSI over time of the walks over several ladder rises (the paper's Fig. 12).
pub struct DrmsiRises;

impl Output for DrmsiRises {
    fn file_name(&self) -> &'static str {
        "drmsi_rises.png"
    }
    fn caption(&self) -> &'static str {
        "DRMSI at every sample of the walk over ladders of different rise (cf. Fig. 12), one panel per walk on a \
         shared axis, surface-contact instants marked; right, per walk the mean DRMSI over its samples in surface \
         contact and (pale) over all its samples, on an axis from zero, with an error bar for the numerical noise \
         (|mean at dt − mean at dt/2|) where that was computed. Degraded walks (a fall, missing steps, many slips \
         or a large head error) are named in red and their bars hatched."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.rises.iter().any(|w| !w.drmsi.is_empty())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render_rises(path, &inputs.rises).map(|_| ())
    }
}

/// Draws `drmsi_rises.png` (and its SVG).
pub fn render_rises(path: &Path, rises: &[WalkSeries]) -> Result<Layout> {
    draw::png_and_svg(path, TALL, &RisePlot(rises))
}

struct RisePlot<'w>(&'w [WalkSeries]);

impl Drawing for RisePlot<'_> {
    type Layout = Layout;
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<Layout> {
        let rises = self.0;
        let plan = time_plan::rises_plan(rises);
        let root = root.titled(&plan.title, draw::bold(draw::TITLE)).map_err(derr(path))?;
        let root = legend_strip(&root, &plan, path)?;
        let (w, h) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally(w * 62 / 100);
        let all: Vec<_> = plan.panels.iter().flat_map(|p| curves(rises, p)).collect();
        let span = plan.panels.first().map_or((0.0, 1.0), |p| p.span);
        // One y range for all rise panels, so that they compare.
        let shared = series_panel::y_range(&all, span);
        let n = plan.panels.len().max(1) as u32;
        let rows: Vec<u32> = (1..n).map(|k| h * k / n).collect();
        let mut panels = Vec::new();
        for (k, area) in left.split_by_breakpoints(Vec::<u32>::new(), rows).iter().enumerate() {
            let Some(p) = plan.panels.get(k) else { break };
            panels.push(series_panel::draw_panel(
                area,
                &curves(rises, p),
                p.span,
                Some(shared),
                &p.title,
                k + 1 == plan.panels.len(),
                path,
            )?);
        }
        let colours: Vec<RGBColor> = plan
            .panels
            .iter()
            .map(|p| {
                p.curves
                    .first()
                    .map_or(BLACK, |c| RGBColor(c.colour.0, c.colour.1, c.colour.2))
            })
            .collect();
        draw_means(&right, &plan.bars, plan.bar_axis, &colours, path)?;
        Ok(Layout { panels, plan })
    }
}

/// Text anchored at its bottom centre.
fn above() -> TextStyle<'static> {
    draw::font(draw::TICK - 3).pos(Pos::new(HPos::Center, VPos::Bottom))
}

/// Bars of each walk's surface-contact and whole-walk mean DRMSI, ± its numerical noise, on `(y0, y1)` (from 0).
fn draw_means<DB: DrawingBackend>(
    area: &Area<DB>,
    bars: &[Bar],
    (y0, y1): (f64, f64),
    colours: &[RGBColor],
    path: &Path,
) -> Result<()> {
    let title = if bars.iter().any(|b| b.noise > 0.0) {
        "mean DRMSI per walk (axis from 0), ± noise"
    } else {
        "mean DRMSI per walk (axis from 0)"
    };
    let area = area.titled(title, draw::font(draw::TICK)).map_err(derr(path))?;
    let n = bars.len().max(1) as f64;
    let mut chart = ChartBuilder::on(&area)
        .margin(10)
        .margin_right(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..n, y0..y1)
        .map_err(derr(path))?;
    let ylab = |v: &f64| draw::short(*v);
    let xlab = |v: &f64| {
        let k = v.floor() as usize;
        if (v - k as f64 - 0.5).abs() < 1e-6 {
            bars.get(k).map(|b| b.label.clone()).unwrap_or_default()
        } else {
            String::new()
        }
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * bars.len() + 1)
        .x_label_formatter(&xlab)
        .y_label_formatter(&ylab)
        .y_desc("mean DRMSI")
        .axis_desc_style(draw::font(draw::TICK))
        .label_style(draw::font(draw::TICK - 2))
        .bold_line_style(BLACK.mix(0.1))
        .light_line_style(BLACK.mix(0.03))
        .draw()
        .map_err(derr(path))?;
    let (bx, by) = area.get_base_pixel();
    for (k, b) in bars.iter().enumerate() {
        let x = k as f64;
        let c = colours.get(k).copied().unwrap_or(BLACK);
        let alpha = if b.degraded.is_some() { 0.3 } else { 0.85 };
        for (x0, x1, v, a) in [(0.12, 0.48, b.surface, alpha), (0.52, 0.88, b.value, alpha * 0.35)] {
            if !v.is_finite() {
                continue;
            }
            let rect = [(x + x0, y0), (x + x1, v.min(y1))];
            chart
                .draw_series([
                    Rectangle::new(rect, c.mix(a).filled()),
                    Rectangle::new(rect, c.stroke_width(1)),
                ])
                .map_err(derr(path))?;
            if b.degraded.is_some() {
                // Hatching: diagonal strokes through the bar.
                let steps = 8;
                let hatch = (0..steps).map(|i| {
                    let f = i as f64 / steps as f64;
                    PathElement::new(vec![(x + x0, v * f), (x + x1, (v * (f + 0.12)).min(v))], BLACK.mix(0.5))
                });
                chart.draw_series(hatch).map_err(derr(path))?;
            }
            let (px, py) = chart.backend_coord(&(x + 0.5 * (x0 + x1), v.min(y1)));
            area.draw(&Text::new(draw::full(v), (px - bx, py - by - 4), above()))
                .map_err(derr(path))?;
        }
        let (m, e) = (b.value, b.noise);
        if e > 0.0 && m.is_finite() {
            let (a, t) = ((m - e).max(y0), (m + e).min(y1));
            let s = BLACK.stroke_width(2);
            chart
                .draw_series([
                    PathElement::new(vec![(x + 0.7, a), (x + 0.7, t)], s),
                    PathElement::new(vec![(x + 0.64, a), (x + 0.76, a)], s),
                    PathElement::new(vec![(x + 0.64, t), (x + 0.76, t)], s),
                ])
                .map_err(derr(path))?;
            let (px, py) = chart.backend_coord(&(x + 0.7, t));
            area.draw(&Text::new(
                format!("± {}", draw::short(e)),
                (px - bx, py - by - 22),
                above(),
            ))
            .map_err(derr(path))?;
        }
        if b.degraded.is_some() {
            let (px, py) = chart.backend_coord(&(x + 0.5, y0));
            let f = draw::bold(draw::TICK - 3)
                .color(&RGBColor(180, 30, 30))
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            area.draw(&Text::new("DEGRADED", (px - bx, py - by - 6), f))
                .map_err(derr(path))?;
        }
    }
    Ok(())
}
