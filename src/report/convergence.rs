//! `convergence.png` / `.svg`: optimiser progress at every iteration: the iterate's static DRMSI and the
//! constraint violation on a log scale. The history records accepted steps only; an iteration without a record
//! rejected its trial step, so the iterate (and both values) carried over from the one before: drawn hollow.

use super::draw::{self, derr, Area, Drawing};
use super::{Output, ReportInputs};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

/// `convergence.png`: the iterate's static DRMSI and the constraint violation at every optimiser iteration.
pub struct Convergence;

impl Output for Convergence {
    fn file_name(&self) -> &'static str {
        "convergence.png"
    }
    fn caption(&self) -> &'static str {
        "Optimiser convergence of the best start, every iteration: the static DRMSI of the iterate and the largest \
         constraint violation. Hollow markers: iterations whose trial step was rejected (the iterate stays)."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.history.iter().any(|h| h.objective.is_finite())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        draw::png_and_svg(path, draw::FIG, &Plot(inputs))
    }
}

/// Every iteration 0..=last with its (objective, violation) and whether it has its own record (an accepted
/// step); iterations without one repeat the previous record.
pub fn every_iteration(h: &[crate::optimize::IterRecord], last: usize) -> Vec<(usize, f64, f64, bool)> {
    let last = last.max(h.iter().map(|r| r.iteration).max().unwrap_or(0));
    let mut out = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    for i in 0..=last {
        match h.iter().find(|r| r.iteration == i) {
            Some(r) => {
                prev = Some((r.objective, r.violation));
                out.push((i, r.objective, r.violation, true));
            }
            None => {
                if let Some((o, v)) = prev {
                    out.push((i, o, v, false));
                }
            }
        }
    }
    out
}

/// The figure's title, naming the start whose history it plots: `Optimiser convergence from start "random 4",
/// the best of 8`.
pub fn title(start: &str) -> String {
    if start.is_empty() {
        "Optimiser convergence of the best start".into()
    } else {
        format!("Optimiser convergence from {start}")
    }
}

struct Plot<'r, 'a>(&'r ReportInputs<'a>);

impl Drawing for Plot<'_, '_> {
    type Layout = ();
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<()> {
        let inputs = self.0;
        let h = every_iteration(&inputs.history, inputs.iterations);
        let nom = inputs.nominal_drmsi();
        let (scale, ydesc) = match nom {
            Some(d) => (d, "static DRMSI of the iterate"),
            None => (1.0, "DRMSI relative to the start"),
        };
        let obj: Vec<(f64, f64, bool)> = h
            .iter()
            .filter(|r| r.1.is_finite())
            .map(|r| (r.0 as f64, -r.1 * scale, r.3))
            .collect();
        let floor = 1e-16;
        let vio: Vec<(f64, f64, bool)> = h
            .iter()
            .filter(|r| r.2.is_finite())
            .map(|r| (r.0 as f64, r.2.max(floor).log10(), r.3))
            .collect();
        let imax = h.last().map(|r| r.0).unwrap_or(1).max(1) as f64 + 0.5;
        let (omin, omax) = obj
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let o0 = omin.min(0.0);
        let o1 = omax + 0.12 * (omax - o0).max(1e-9);
        let (vmin, vmax) = vio
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let (v0, v1) = if vio.is_empty() {
            (-16.0, 0.0)
        } else {
            (vmin.floor() - 0.5, vmax.ceil() + 1.8)
        };

        let root = root
            .titled(&title(&inputs.history_start), draw::bold(draw::TITLE))
            .map_err(derr(path))?;
        let (top, bottom) = root.split_vertically(330);
        let c0 = draw::PALETTE[0];
        let c1 = draw::PALETTE[1];
        let mut chart = ChartBuilder::on(&top)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(95)
            .build_cartesian_2d(-0.5..imax, o0..o1)
            .map_err(derr(path))?;
        let ylab = |v: &f64| draw::short(*v);
        let ilab = |v: &f64| format!("{}", v.round().max(0.0));
        let nx = (imax.ceil() as usize + 1).min(21);
        chart
            .configure_mesh()
            .x_desc("iteration")
            .x_label_formatter(&ilab)
            .x_labels(nx)
            .y_desc(ydesc)
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_label_formatter(&ylab)
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        markers(&mut chart, &obj, c0, "iterate's static DRMSI", path)?;
        if let Some(d) = nom {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(-0.5, d), (imax, d)],
                    10,
                    6,
                    BLACK.mix(0.6).stroke_width(2),
                ))
                .map_err(derr(path))?
                .label("nominal posture's static DRMSI")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK.mix(0.6).stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font(draw::font(draw::TICK))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(derr(path))?;

        let mut chart = ChartBuilder::on(&bottom)
            .margin(12)
            .x_label_area_size(55)
            .y_label_area_size(95)
            .build_cartesian_2d(-0.5..imax, v0..v1)
            .map_err(derr(path))?;
        let vlab = |v: &f64| format!("1e{}", v.round() as i32);
        chart
            .configure_mesh()
            .x_desc("iteration")
            .x_label_formatter(&ilab)
            .x_labels(nx)
            .y_desc("max violation (m or rad, log)")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_label_formatter(&vlab)
            .y_labels(((v1 - v0) as usize).clamp(2, 10))
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        markers(
            &mut chart,
            &vio,
            c1,
            &format!("constraint violation (floored at {floor:.0e})"),
            path,
        )?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(draw::font(draw::TICK))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(derr(path))?;
        Ok(())
    }
}

/// A line through every point, filled markers where the step was accepted, hollow where it was rejected.
fn markers<'a, DB: DrawingBackend + 'a>(
    chart: &mut draw::Chart<'a, DB>,
    pts: &[(f64, f64, bool)],
    c: RGBColor,
    label: &str,
    path: &Path,
) -> Result<()> {
    chart
        .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), c.stroke_width(3)))
        .map_err(derr(path))?
        .label(label.to_string())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3)));
    chart
        .draw_series(
            pts.iter()
                .filter(|p| p.2)
                .map(|p| Circle::new((p.0, p.1), 5, c.filled())),
        )
        .map_err(derr(path))?;
    chart
        .draw_series(pts.iter().filter(|p| !p.2).map(|p| {
            EmptyElement::at((p.0, p.1))
                + Circle::new((0, 0), 6, WHITE.filled())
                + Circle::new((0, 0), 6, c.stroke_width(2))
        }))
        .map_err(derr(path))?
        .label("rejected step (iterate unchanged)")
        .legend(move |(x, y)| EmptyElement::at((x + 11, y)) + Circle::new((0, 0), 6, c.stroke_width(2)));
    Ok(())
}
