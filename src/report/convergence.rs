//! `convergence.png`: optimiser progress per iteration: DRMSI of the iterate (−objective × nominal DRMSI; the
//! scaled objective if no nominal DRMSI is known) and the constraint violation on a log scale.

use super::draw::{self, derr};
use super::{Output, ReportInputs};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

pub struct Convergence;

impl Output for Convergence {
    fn file_name(&self) -> &'static str {
        "convergence.png"
    }
    fn caption(&self) -> &'static str {
        "Optimiser convergence of the best start: DRMSI of the iterate and the largest constraint violation."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.history.iter().any(|h| h.objective.is_finite())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        draw::ensure_fonts()?;
        let h = &inputs.history;
        let nom = inputs.nominal_drmsi();
        let (scale, ydesc) = match nom {
            Some(d) => (d, "DRMSI of the iterate"),
            None => (1.0, "DRMSI / nominal DRMSI (−objective)"),
        };
        let obj: Vec<(f64, f64)> = h
            .iter()
            .filter(|r| r.objective.is_finite())
            .map(|r| (r.iteration as f64, -r.objective * scale))
            .collect();
        let floor = 1e-16;
        let vio: Vec<(f64, f64)> = h
            .iter()
            .filter(|r| r.violation.is_finite())
            .map(|r| (r.iteration as f64, r.violation.max(floor).log10()))
            .collect();
        let imax = h.iter().map(|r| r.iteration).max().unwrap_or(1).max(1) as f64;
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
            (vmin.floor() - 0.5, vmax.ceil() + 0.5)
        };

        let root = BitMapBackend::new(path, draw::FIG).into_drawing_area();
        root.fill(&WHITE).map_err(derr(path))?;
        let root = root
            .titled("Optimiser convergence", draw::bold(draw::TITLE))
            .map_err(derr(path))?;
        let (top, bottom) = root.split_vertically(330);
        let c0 = draw::PALETTE[0];
        let c1 = draw::PALETTE[1];
        let mut chart = ChartBuilder::on(&top)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(95)
            .build_cartesian_2d(0.0..imax, o0..o1)
            .map_err(derr(path))?;
        let ylab = |v: &f64| draw::short(*v);
        let ilab = |v: &f64| format!("{v:.0}");
        chart
            .configure_mesh()
            .x_desc("iteration")
            .x_label_formatter(&ilab)
            .y_desc(ydesc)
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_label_formatter(&ylab)
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        let label = match nom {
            Some(d) => format!("DRMSI = −objective × nominal DRMSI ({})", draw::short(d)),
            None => "−objective".to_string(),
        };
        chart
            .draw_series(LineSeries::new(obj.clone(), c0.stroke_width(3)))
            .map_err(derr(path))?
            .label(label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c0.stroke_width(3)));
        chart
            .draw_series(obj.iter().map(|p| Circle::new(*p, 4, c0.filled())))
            .map_err(derr(path))?;
        if let Some(d) = nom {
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.0, d), (imax, d)],
                    10,
                    6,
                    BLACK.mix(0.6).stroke_width(2),
                ))
                .map_err(derr(path))?
                .label("nominal DRMSI")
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
            .build_cartesian_2d(0.0..imax, v0..v1)
            .map_err(derr(path))?;
        let vlab = |v: &f64| format!("1e{}", v.round() as i32);
        chart
            .configure_mesh()
            .x_desc("iteration")
            .x_label_formatter(&ilab)
            .y_desc("max violation (m or rad, log)")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_label_formatter(&vlab)
            .y_labels(((v1 - v0) as usize).clamp(2, 10))
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        chart
            .draw_series(LineSeries::new(vio.clone(), c1.stroke_width(3)))
            .map_err(derr(path))?
            .label(format!("constraint violation (floored at {floor:.0e})"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c1.stroke_width(3)));
        chart
            .draw_series(vio.iter().map(|p| Circle::new(*p, 4, c1.filled())))
            .map_err(derr(path))?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(draw::font(draw::TICK))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(derr(path))?;
        root.present().map_err(derr(path))
    }
}
