//! `sweep.png`: DRMSI against one fixed variable, the free optimum marked.

use super::draw::{self, derr, Area, Drawing};
use super::{Output, ReportInputs};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

/// `sweep.png`: the optimum DRMSI against a fixed variable, the free optimum marked.
pub struct Sweep;

impl Output for Sweep {
    fn file_name(&self) -> &'static str {
        "sweep.png"
    }
    fn caption(&self) -> &'static str {
        "Sweep: optimum DRMSI with one variable fixed at each value; the red triangle marks the free optimum (the static DRMSI of the optimal posture)."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.sweep.as_ref().is_some_and(|s| {
            s.values
                .iter()
                .zip(&s.drmsi)
                .any(|(v, d)| v.is_finite() && d.is_finite())
        })
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        draw::png_and_svg(path, draw::FIG, &Plot(inputs))
    }
}

struct Plot<'r, 'a>(&'r ReportInputs<'a>);

impl Drawing for Plot<'_, '_> {
    type Layout = ();
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<()> {
        let inputs = self.0;
        let Some(s) = &inputs.sweep else { return Ok(()) };
        let pts: Vec<(f64, f64)> = s
            .values
            .iter()
            .zip(&s.drmsi)
            .filter(|(v, d)| v.is_finite() && d.is_finite())
            .map(|(v, d)| (*v, *d))
            .collect();
        let mut xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let mut ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
        if let Some((v, d)) = s.optimum.filter(|(v, d)| v.is_finite() && d.is_finite()) {
            xs.push(v);
            ys.push(d);
        }
        let (x0, x1) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let (y0, y1) = ys
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        // Zoom on the data (the axis need not start at 0; the labels say where it is).
        let span = (y1 - y0).max(1e-6 * y1.abs()).max(1e-12);
        let y0 = y0 - 0.35 * span;
        let pad = 0.04 * (x1 - x0).max(1e-6);
        let (x0, x1) = (x0 - pad, x1 + pad);
        let y1 = y1 + 0.25 * span;
        let unit = if inputs.problem.model.joint_index(&s.var).is_some() {
            "rad"
        } else {
            "m"
        };
        let mut chart = ChartBuilder::on(root)
            .caption(format!("DRMSI sweep over {}", s.var), draw::bold(draw::TITLE))
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(95)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(derr(path))?;
        let ylab = |v: &f64| draw::short(*v);
        chart
            .configure_mesh()
            .x_desc(format!("{} ({unit})", s.var))
            .y_desc("DRMSI")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .y_label_formatter(&ylab)
            .light_line_style(BLACK.mix(0.03))
            .bold_line_style(BLACK.mix(0.1))
            .draw()
            .map_err(derr(path))?;
        let c = draw::PALETTE[0];
        chart
            .draw_series(LineSeries::new(pts.clone(), c.stroke_width(3)))
            .map_err(derr(path))?
            .label("optimum DRMSI with the variable fixed")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3)));
        chart
            .draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))
            .map_err(derr(path))?;
        if let Some((v, d)) = s.optimum.filter(|(v, d)| v.is_finite() && d.is_finite()) {
            let o = draw::ELLIPSE;
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((v, d))
                        + TriangleMarker::new((0, 0), 11, o.filled())
                        + Text::new(
                            format!(
                                "free optimum {} = {} {unit}, DRMSI = {}",
                                s.var,
                                draw::short(v),
                                draw::short(d)
                            ),
                            (12, -22),
                            draw::font(draw::TICK),
                        ),
                ))
                .map_err(derr(path))?
                .label("free optimum")
                .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 9, o.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(draw::font(draw::TICK))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(derr(path))?;
        Ok(())
    }
}
