//! One DRMSI-vs-time panel, shared by `drmsi_time` (Fig. 10) and `drmsi_rises` (Fig. 12): the y range is fitted
//! to the data (robust quantiles, so a lone spike does not flatten the rest), log only when the data span
//! decades, and every point is clamped into the plotting area (a clipped spike runs along the panel edge instead
//! of over the tick labels).

use super::draw::{self, derr, Area, PanelMap};
use super::truth::{LegendEntry, Stroke};
use super::WalkSeries;
use crate::error::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One curve of a panel.
pub struct Curve<'w> {
    /// The walk whose DRMSI series is drawn.
    pub walk: &'w WalkSeries,
    /// Line colour.
    pub colour: RGBColor,
    /// Dashed line (the nominal posture's walks).
    pub dashed: bool,
    /// Line width, px ([`super::truth::widths`]: coinciding curves are stacked widest first).
    pub width: u32,
}

/// Where a panel's data landed: its pixel map and whether y is log10(DRMSI).
#[derive(Clone, Copy, Debug)]
pub struct Panel {
    /// The panel's data-to-pixel map.
    pub map: PanelMap,
    /// Whether y is log10(DRMSI).
    pub log: bool,
}

impl Panel {
    /// Pixel of a (t, DRMSI) sample (unclamped).
    pub fn to_pixel(&self, t: f64, d: f64) -> (i32, i32) {
        self.map.to_pixel([t, if self.log { d.max(1e-300).log10() } else { d }])
    }
}

/// Ratio of the high to the low quantile above which the axis is logarithmic.
pub const LOG_RATIO: f64 = 20.0;

/// Fitted y range over the finite samples in `[t0, t1]`: (low, high, log). Quantiles 0.5 % and 99.5 %.
pub fn y_range(curves: &[Curve], (t0, t1): (f64, f64)) -> (f64, f64, bool) {
    let mut v: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.walk.t.iter().zip(&c.walk.drmsi))
        .filter(|(t, d)| **t >= t0 && **t <= t1 && d.is_finite())
        .map(|(_, d)| *d)
        .collect();
    if v.is_empty() {
        return (0.0, 1.0, false);
    }
    v.sort_by(f64::total_cmp);
    let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
    let (lo, hi) = (q(0.005), q(0.995));
    if lo > 0.0 && hi / lo > LOG_RATIO {
        let (a, b) = (lo.log10(), hi.log10());
        let pad = 0.06 * (b - a);
        (a - pad, b + pad, true)
    } else {
        let pad = 0.08 * (hi - lo).max(1e-6 * hi.abs()).max(1e-12);
        (lo - pad, hi + pad, false)
    }
}

/// Surface-contact instants of a walk: first samples of each surface-contact run.
pub fn contact_instants(w: &WalkSeries) -> Vec<usize> {
    let n = w.surface_contact.len().min(w.t.len()).min(w.drmsi.len());
    (0..n)
        .filter(|&i| w.surface_contact[i] && (i == 0 || !w.surface_contact[i - 1]))
        .collect()
}

/// Draws `curves` over `[t0, t1]` on `area` with `title`; `y_range` overrides the fitted range (shared panels).
pub fn draw_panel<DB: DrawingBackend>(
    area: &Area<DB>,
    curves: &[Curve],
    (t0, t1): (f64, f64),
    range: Option<(f64, f64, bool)>,
    title: &str,
    x_desc: bool,
    path: &Path,
) -> Result<Panel> {
    let (y0, y1, log) = range.unwrap_or_else(|| y_range(curves, (t0, t1)));
    let mut area = area.clone();
    for line in title.lines() {
        area = area.titled(line, draw::font(draw::TICK - 2)).map_err(derr(path))?;
    }
    let mut chart = ChartBuilder::on(&area)
        .margin(8)
        .margin_right(16)
        .x_label_area_size(if x_desc { 48 } else { 28 })
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(derr(path))?;
    let ylab = |v: &f64| draw::short(if log { 10f64.powf(*v) } else { *v });
    let tlab = |v: &f64| format!("{v:.1}");
    let mut mesh = chart.configure_mesh();
    if log {
        // Decade ticks are drawn below; plotters' ticks would sit at odd values of log10.
        mesh.y_labels(0).disable_y_mesh();
    } else {
        mesh.y_labels(5);
    }
    mesh.x_desc(if x_desc { "time t (s)" } else { "" })
        .y_desc(if log { "DRMSI (log)" } else { "DRMSI" })
        .axis_desc_style(draw::font(draw::TICK))
        .label_style(draw::font(draw::TICK - 2))
        .x_label_formatter(&tlab)
        .y_label_formatter(&ylab)
        .x_labels(8)
        .light_line_style(BLACK.mix(0.03))
        .bold_line_style(BLACK.mix(0.1))
        .draw()
        .map_err(derr(path))?;
    if log {
        let mut ticks = Vec::new();
        for e in (y0.floor() as i32)..=(y1.ceil() as i32) {
            for m in [1.0, 2.0, 5.0] {
                let v: f64 = m * 10f64.powi(e);
                if v.log10() >= y0 && v.log10() <= y1 {
                    ticks.push(v);
                }
            }
        }
        // Many decades: label only the powers of ten.
        if ticks.len() > 8 {
            ticks.retain(|v| (v.log10() - v.log10().round()).abs() < 1e-9);
        }
        chart
            .draw_series(
                ticks
                    .iter()
                    .map(|v| PathElement::new(vec![(t0, v.log10()), (t1, v.log10())], BLACK.mix(0.1).stroke_width(1))),
            )
            .map_err(derr(path))?;
        let tick_font = draw::font(draw::TICK - 2).pos(Pos::new(HPos::Right, VPos::Center));
        // backend_coord is in backend pixels; the area draws relative to its own corner.
        let (bx, by) = area.get_base_pixel();
        for v in &ticks {
            let (px, py) = chart.backend_coord(&(t0, v.log10()));
            let (px, py) = (px - bx, py - by);
            area.draw(&Text::new(draw::short(*v), (px - 8, py), tick_font.clone()))
                .map_err(derr(path))?;
            area.draw(&PathElement::new(vec![(px - 5, py), (px, py)], BLACK.stroke_width(1)))
                .map_err(derr(path))?;
        }
    }
    let tr = |d: f64| {
        let y = if log { d.max(1e-300).log10() } else { d };
        y.clamp(y0, y1)
    };
    for c in curves {
        let w = c.walk;
        let pts: Vec<(f64, f64)> =
            w.t.iter()
                .zip(&w.drmsi)
                .filter(|(t, d)| **t >= t0 && **t <= t1 && d.is_finite())
                .map(|(t, d)| (*t, tr(*d)))
                .collect();
        let style = c.colour.stroke_width(c.width);
        if c.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 10, 6, style))
                .map_err(derr(path))?;
        } else {
            let line = draw::polyline(&chart, &pts, style);
            chart.draw_series(line).map_err(derr(path))?;
        }
        let col = c.colour;
        let marks: Vec<(f64, f64)> = contact_instants(w)
            .into_iter()
            .filter(|&i| w.t[i] >= t0 && w.t[i] <= t1 && w.drmsi[i].is_finite())
            .map(|i| (w.t[i], tr(w.drmsi[i])))
            .collect();
        chart
            .draw_series(
                marks.iter().map(|p| {
                    EmptyElement::at(*p) + Circle::new((0, 0), 6, col.filled()) + Circle::new((0, 0), 6, BLACK)
                }),
            )
            .map_err(derr(path))?;
    }
    Ok(Panel {
        map: PanelMap::of(&chart),
        log,
    })
}

/// A legend strip: the entries (stroke and width as drawn) and the contact-instant marker, left to right.
pub fn legend<DB: DrawingBackend>(area: &Area<DB>, entries: &[LegendEntry], path: &Path) -> Result<()> {
    let (w, h) = area.dim_in_pixel();
    let rows = if h >= 56 { 2 } else { 1 };
    let mut y = h as i32 / (2 * rows);
    let f = draw::font(draw::TICK - 1);
    let mut x = 20;
    let room = |x: i32, text: &str| -> Result<bool> {
        let tw = area.estimate_text_size(text, &f).map_err(derr(path))?.0 as i32;
        Ok(x + 36 + tw + 10 <= w as i32)
    };
    for e in entries {
        if rows > 1 && x > 20 && !room(x, &e.text)? {
            (x, y) = (20, y + h as i32 / 2);
        }
        let c = RGBColor(e.colour.0, e.colour.1, e.colour.2).stroke_width(e.width.max(1));
        if e.stroke == Stroke::Dashed {
            for s in [0, 12, 24] {
                area.draw(&PathElement::new(vec![(x + s, y), (x + s + 7, y)], c))
                    .map_err(derr(path))?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x, y), (x + 30, y)], c))
                .map_err(derr(path))?;
        }
        x += 36;
        area.draw(&Text::new(e.text.clone(), (x, y - 8), f.clone()))
            .map_err(derr(path))?;
        x += area.estimate_text_size(&e.text, &f).map_err(derr(path))?.0 as i32 + 22;
    }
    if rows > 1 && x > 20 && !room(x, "surface contact begins")? {
        (x, y) = (20, y + h as i32 / 2);
    }
    area.draw(&(EmptyElement::at((x + 6, y)) + Circle::new((0, 0), 6, BLACK.mix(0.5).filled())))
        .map_err(derr(path))?;
    area.draw(&Text::new("surface contact begins", (x + 18, y - 8), f.clone()))
        .map_err(derr(path))?;
    Ok(())
}
