//! `postures.png`: the postures side by side with their DRMEs at the index-link tips (the paper's Fig. 7),
//! equal axes, one drawing scale for all panels.

use super::draw::{self, derr, Figure, PanelMap};
use super::{Output, ReportInputs};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

pub struct Postures;

/// Largest DRME semi-axis on the drawing, m.
pub const ELLIPSE_SIZE: f64 = 0.12;

/// What [`render`] drew, for tests and captions.
#[derive(Clone, Debug)]
pub struct Layout {
    /// One panel per posture, in input order.
    pub panels: Vec<PanelMap>,
    /// The figures drawn (ellipses already scaled).
    pub figures: Vec<Figure>,
    /// Drawing scale, m per unit σ.
    pub scale: f64,
}

impl Output for Postures {
    fn file_name(&self) -> &'static str {
        "postures.png"
    }
    fn caption(&self) -> &'static str {
        "Nominal and optimal postures with the DRMEs at the index-link tips (cf. the paper's Fig. 7); equal axes, \
         one ellipse scale for both panels (stated in the legend). A DRME of rank 1 is drawn as a segment, of rank 0 \
         (the head, fully taken by the prior task) as its tip marker only."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        !inputs.postures.is_empty()
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render(path, inputs).map(|_| ())
    }
}

/// Draws the figure into `path` and returns its layout.
pub fn render(path: &Path, inputs: &ReportInputs) -> Result<Layout> {
    draw::ensure_fonts()?;
    let pb = inputs.problem;
    let mut figures: Vec<Figure> = inputs
        .postures
        .iter()
        .map(|p| draw::posture_figure(pb, &p.q, &p.contacts, None))
        .collect();
    let scale = draw::ellipse_scale(figures.iter().map(|f| f.sigma_max), ELLIPSE_SIZE);
    for f in &mut figures {
        draw::rescale(f, scale);
    }
    // One world box for all panels, padded; room at the top for the legend.
    let mut bb = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for f in &figures {
        let b = f.bbox();
        bb = [bb[0].min(b[0]), bb[1].max(b[1]), bb[2].min(b[2]), bb[3].max(b[3])];
    }
    if !bb.iter().all(|v| v.is_finite()) {
        bb = [-0.5, 0.5, 0.0, 1.6];
    }
    let bb = [bb[0] - 0.15, bb[1] + 0.15, bb[2].min(0.0) - 0.08, bb[3] + 0.1];

    let root = BitMapBackend::new(path, draw::FIG).into_drawing_area();
    root.fill(&WHITE).map_err(derr(path))?;
    let root = root
        .titled("Walking postures and their DRMEs", draw::bold(draw::TITLE))
        .map_err(derr(path))?;
    let (w, h) = root.dim_in_pixel();
    let (root, legend_row) = root.split_vertically(h - 44);
    let n = figures.len().max(1);
    let cols: Vec<u32> = (1..n).map(|k| (w as usize * k / n) as u32).collect();
    let panels_area = root.split_by_breakpoints(cols, Vec::<u32>::new());
    let (margin, xl, yl) = (12u32, 50u32, 64u32);
    let unit = draw::sigma_unit(pb);
    let legend = format!(
        "DRME at the index-link tips: σ = 1 {unit} drawn as {:.2} mm",
        scale * 1e3
    );
    let mut maps = Vec::new();
    for (k, (area, f)) in panels_area.iter().zip(&figures).enumerate() {
        let p = &inputs.postures[k];
        let title = format!("{}: DRMSI = {}", p.label, draw::full(p.drmsi));
        let area = area.titled(&title, draw::font(draw::LABEL + 2)).map_err(derr(path))?;
        let mut chart = draw::equal_axes_chart(&area, bb, margin, xl, yl, path)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("z (m)")
            .axis_desc_style(draw::font(draw::LABEL))
            .label_style(draw::font(draw::TICK))
            .x_labels(6)
            .y_labels(8)
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .draw()
            .map_err(derr(path))?;
        draw::draw_terrain(&mut chart, &pb.spec.terrain, path)?;
        draw::draw_figure(&mut chart, f, None, 3, path)?;
        maps.push(PanelMap::of(&chart));
    }
    draw::legend_row(&legend_row, &legend, path)?;
    legend_row.present().map_err(derr(path))?;
    Ok(Layout {
        panels: maps,
        figures,
        scale,
    })
}
