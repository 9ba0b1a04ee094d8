//! `walk_detail.png`: for the first gain set's nominal and optimal walks, three stacked panels on one time axis:
//! head height (left axis, m) and its error (right axis, mm); the ZMP's margin inside the support polygon (mm,
//! the distance to the nearer polygon edge, negative outside); a gait diagram of each foot's contact state.

use super::draw::{self, derr, Area, Drawing};
use super::truth;
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// `walk_detail.png`: head height and error, the ZMP margin and a gait diagram of the first gain set's walks.
pub struct WalkDetail;

/// Contact-state names and colours, indexed by the state code (0 none … 4 slip).
pub const STATES: [(&str, RGBColor); 5] = [
    ("none (swing)", WHITE),
    ("heel", RGBColor(255, 160, 60)),
    ("toe", RGBColor(150, 110, 200)),
    ("surface", RGBColor(60, 170, 80)),
    ("slip", RGBColor(220, 30, 30)),
];

impl Output for WalkDetail {
    fn file_name(&self) -> &'static str {
        "walk_detail.png"
    }
    fn caption(&self) -> &'static str {
        "Walk detail for the first gain set, nominal (dashed) and optimal (solid): head height and its error; the \
         ZMP margin, i.e. the distance from the ZMP to the nearer edge of the support polygon in mm (positive \
         inside, 0 = on the edge; values beyond the axis are clipped to it); and each foot's contact state."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.walks.iter().any(|w| !w.t.is_empty())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        draw::png_and_svg(path, draw::FIG, &Plot(inputs))
    }
}

/// ZMP margin inside the support polygon at each sample, mm: distance to the nearer edge, negative outside.
pub fn zmp_margin_mm(w: &WalkSeries) -> Vec<f64> {
    let n = w.zmp_x.len().min(w.support_min.len()).min(w.support_max.len());
    (0..n)
        .map(|i| 1e3 * (w.zmp_x[i] - w.support_min[i]).min(w.support_max[i] - w.zmp_x[i]))
        .collect()
}

struct Plot<'r, 'a>(&'r ReportInputs<'a>);

/// When the nominal walk's curve (`walks[0]`, drawn first) is hidden under the optimal one on an axis spanning
/// `span`: the legend note that says so, with their typical gap × `scale` in `unit`.
fn hidden(walks: &[&WalkSeries], series: &[&[f64]], span: f64, scale: f64, unit: &str) -> Option<String> {
    match (walks, series) {
        ([n, o], [a, b]) if n.posture == "nominal" && o.posture == "optimal" => {
            truth::hidden_note("optimal", truth::typical_gap(a, b) * scale, span * scale, unit)
        }
        _ => None,
    }
}

/// Width and legend note of a curve: the nominal one, when `hidden`, drawn 4 px wider than `width` beneath the
/// optimal so that it shows as a border, with the note.
fn stacked(w: &WalkSeries, hidden: &Option<String>, width: u32) -> (u32, String) {
    match hidden {
        Some(note) if w.posture == "nominal" => (width + 4, note.clone()),
        _ => (width, String::new()),
    }
}

impl Drawing for Plot<'_, '_> {
    type Layout = ();
    fn draw<DB: DrawingBackend>(&self, base: &Area<DB>, path: &Path) -> Result<()> {
        let inputs = self.0;
        let Some(first) = inputs.walks.iter().find(|w| !w.t.is_empty()) else {
            return Ok(());
        };
        let mut walks: Vec<&WalkSeries> = inputs
            .walks
            .iter()
            .filter(|w| w.gain == first.gain && !w.t.is_empty())
            .collect();
        walks.sort_by_key(|w| w.posture != "nominal");
        walks.truncate(2);
        let colour = |w: &WalkSeries| {
            if w.posture == "optimal" {
                draw::PALETTE[0]
            } else {
                draw::PALETTE[1]
            }
        };
        let range = |it: &mut dyn Iterator<Item = f64>| {
            let (a, b) = it
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
            if a.is_finite() && b > a {
                (a, b)
            } else if a.is_finite() {
                (a - 0.5, a + 0.5)
            } else {
                (0.0, 1.0)
            }
        };
        let (t0, t1) = range(&mut walks.iter().flat_map(|w| w.t.iter().copied()));
        let pad = |(a, b): (f64, f64), top: f64| (a - 0.08 * (b - a), b + top * (b - a));

        let title = format!("Walk detail, {}", truth::gain_name(first.gain));
        let root = base.titled(&title, draw::bold(draw::TITLE)).map_err(derr(path))?;
        let (top, rest) = root.split_vertically(245);
        let (mid, bottom) = rest.split_vertically(215);
        let (yl, yr) = (95u32, 90u32);
        let ilab = |v: &f64| draw::short(*v);

        // Head height and error.
        let hz = pad(range(&mut walks.iter().flat_map(|w| w.head_z.iter().copied())), 1.2);
        let he = pad(
            range(&mut walks.iter().flat_map(|w| w.head_error.iter().map(|e| e * 1e3))),
            1.7,
        );
        let mut chart = ChartBuilder::on(&top)
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(yl)
            .right_y_label_area_size(yr)
            .build_cartesian_2d(t0..t1, hz.0..hz.1)
            .map_err(derr(path))?
            .set_secondary_coord(t0..t1, he.0..he.1);
        chart
            .configure_mesh()
            .y_desc("head z (m)")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_label_formatter(&ilab)
            .y_labels(5)
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        chart
            .configure_secondary_axes()
            .y_desc("head error (mm)")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_labels(5)
            .draw()
            .map_err(derr(path))?;
        let head: Vec<&[f64]> = walks.iter().map(|w| w.head_z.as_slice()).collect();
        let head_hidden = hidden(&walks, &head, hz.1 - hz.0, 1e3, "mm");
        for w in &walks {
            let c = colour(w);
            let pts: Vec<(f64, f64)> = w.t.iter().copied().zip(w.head_z.iter().copied()).collect();
            let (width, note) = stacked(w, &head_hidden, 3);
            let line = draw::polyline(&chart, &pts, c.stroke_width(width));
            chart
                .draw_series(line)
                .map_err(derr(path))?
                .label(format!("head z, {}{note}", w.posture))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(width)));
            let pts: Vec<(f64, f64)> = w.t.iter().copied().zip(w.head_error.iter().map(|e| e * 1e3)).collect();
            chart
                .draw_secondary_series(DashedLineSeries::new(pts, 8, 5, c.mix(0.8).stroke_width(2)))
                .map_err(derr(path))?
                .label(format!("head error, {} (right axis)", w.posture))
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(13, 0), (22, 0)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(draw::font(draw::TICK - 2))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(derr(path))?;

        // ZMP margin inside the support polygon, mm; the axis fitted to the bulk of the data (0.5–99.5 %).
        let margins: Vec<Vec<f64>> = walks.iter().map(|w| zmp_margin_mm(w)).collect();
        let mut all: Vec<f64> = margins.iter().flatten().copied().filter(|v| v.is_finite()).collect();
        all.sort_by(f64::total_cmp);
        let q = |f: f64| all.get(((all.len().max(1) - 1) as f64 * f).round() as usize).copied();
        let (lo, hi) = match (q(0.005), q(0.995)) {
            (Some(a), Some(b)) => (a.min(0.0), b.max(0.0)),
            _ => (0.0, 1.0),
        };
        let span = (hi - lo).max(1.0);
        let zr = (lo - 0.08 * span, hi + 0.45 * span);
        let mut chart = ChartBuilder::on(&mid)
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(yl)
            .margin_right(8 + yr)
            .build_cartesian_2d(t0..t1, zr.0..zr.1)
            .map_err(derr(path))?;
        chart
            .configure_mesh()
            .y_desc("ZMP margin (mm)")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_label_formatter(&ilab)
            .y_labels(5)
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(t0, 0.0), (t1, 0.0)],
                BLACK.mix(0.7).stroke_width(1),
            )))
            .map_err(derr(path))?
            .label("support-polygon edge (margin 0)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.mix(0.7).stroke_width(1)));
        // Optimal first, so that the dashed nominal stays visible where the two coincide.
        let refs: Vec<&[f64]> = margins.iter().map(|m| m.as_slice()).collect();
        let zmp_hidden = hidden(&walks, &refs, zr.1 - zr.0, 1.0, "mm");
        for (w, m) in walks.iter().zip(&margins).rev() {
            let c = colour(w);
            let (_, note) = stacked(w, &zmp_hidden, 2);
            let pts: Vec<(f64, f64)> =
                w.t.iter()
                    .zip(m)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(t, v)| (*t, v.clamp(zr.0, zr.1)))
                    .collect();
            let dashed = w.posture != "optimal";
            let ann = if dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, c.stroke_width(2)))
                    .map_err(derr(path))?
            } else {
                let line = draw::polyline(&chart, &pts, c.stroke_width(2));
                chart.draw_series(line).map_err(derr(path))?
            };
            let gap = if dashed { (8, 13) } else { (11, 11) };
            ann.label(format!("ZMP margin, {}{note}", w.posture))
                .legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (gap.0, 0)], c.stroke_width(2))
                        + PathElement::new(vec![(gap.1, 0), (22, 0)], c.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(draw::font(draw::TICK - 2))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(derr(path))?;

        // Gait diagram: one lane per (walk, foot), top to bottom.
        let lanes: Vec<(String, &[u8], &[f64])> = walks
            .iter()
            .flat_map(|w| {
                [
                    (format!("{} R", w.posture), &w.contact_right[..], &w.t[..]),
                    (format!("{} L", w.posture), &w.contact_left[..], &w.t[..]),
                ]
            })
            .collect();
        let nl = lanes.len() as f64;
        let mut chart = ChartBuilder::on(&bottom)
            .margin(8)
            .x_label_area_size(50)
            .y_label_area_size(yl)
            .margin_right(8 + yr)
            .build_cartesian_2d(t0..t1, 0.0..nl + 0.9)
            .map_err(derr(path))?;
        chart
            .configure_mesh()
            .x_desc("time t (s)")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_labels(0)
            .disable_y_mesh()
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        for (k, (_, states, t)) in lanes.iter().enumerate() {
            let y0 = nl - 1.0 - k as f64 + 0.1;
            let n = states.len().min(t.len());
            let mut i = 0;
            let mut rects = Vec::new();
            while i < n {
                let s = states[i];
                let mut j = i + 1;
                while j < n && states[j] == s {
                    j += 1;
                }
                let te = if j < n { t[j] } else { t[n - 1] };
                if s != 0 {
                    let c = STATES.get(s as usize).map(|x| x.1).unwrap_or(BLACK);
                    rects.push(Rectangle::new([(t[i], y0), (te, y0 + 0.8)], c.filled()));
                }
                i = j;
            }
            chart.draw_series(rects).map_err(derr(path))?;
        }
        let lane_font = draw::font(draw::TICK).pos(Pos::new(HPos::Right, VPos::Center));
        for (k, (name, _, _)) in lanes.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(t0, nl - 1.0 - k as f64 + 0.5));
            base.draw(&Text::new(name.clone(), (x - 8, y), lane_font.clone()))
                .map_err(derr(path))?;
        }
        // State legend: one row across the top of the panel (the lanes fill the rest).
        let (lx, ly) = chart.backend_coord(&(t0, nl + 0.45));
        let (mut x, f) = (lx + 10, draw::font(draw::TICK - 2));
        for (name, c) in STATES.iter().skip(1) {
            base.draw(&Rectangle::new([(x, ly - 6), (x + 22, ly + 6)], c.filled()))
                .map_err(derr(path))?;
            base.draw(&Text::new(*name, (x + 28, ly - 8), f.clone()))
                .map_err(derr(path))?;
            let (w, _) = base.estimate_text_size(name, &f).map_err(derr(path))?;
            x += 28 + w as i32 + 24;
        }
        base.draw(&Text::new("(blank: swing)", (x, ly - 8), f.clone()))
            .map_err(derr(path))?;
        Ok(())
    }
}
