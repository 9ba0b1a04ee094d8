//! `postures.png` / `.svg`: the postures side by side with their DRMEs at the index-link tips (the paper's Fig. 7),
//! equal axes, one ellipse scale for all panels: the largest DRME's major axis is [`BODY_FRACTION`] of the body
//! height; an ellipse that scale would draw under [`stick::MIN_MAJOR_PX`] is magnified by a labelled power of ten.

use super::draw::{self, derr, Area, Drawing, PanelMap};
use super::stick::{self, Figure};
use super::{Output, ReportInputs};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

/// `postures.png`: the nominal and optimal postures side by side with their DRMEs (the paper's Fig. 7).
pub struct Postures;

/// Largest DRME major axis as a fraction of the drawn body height.
pub const BODY_FRACTION: f64 = 0.3;

/// What [`render`] drew, for tests and captions.
#[derive(Clone, Debug)]
pub struct Layout {
    /// One panel per posture, in input order.
    pub panels: Vec<PanelMap>,
    /// The figures drawn (ellipses scaled and, where [`Figure::magnify`] says so, magnified).
    pub figures: Vec<Figure>,
    /// Drawing scale, m per unit σ (before magnification).
    pub scale: f64,
    /// Body height the scale is fitted to, m.
    pub body_height: f64,
}

impl Output for Postures {
    fn file_name(&self) -> &'static str {
        "postures.png"
    }
    fn caption(&self) -> &'static str {
        "Static postures, nominal and optimal, with the DRMEs at the index-link tips (cf. the paper's Fig. 7); \
         the DRMSI in each title is that static posture's index. Equal axes; one ellipse scale for both panels \
         (the legend's bar is a semi-axis of the stated σ); an ellipse too small to see at that scale is drawn \
         magnified by the power of ten written next to it. A DRME of rank 1 is a segment; of rank 0 (the head, \
         fully taken by the prior task) only its tip marker. Frozen joints' links are drawn pale, behind."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        !inputs.postures.is_empty()
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render(path, inputs).map(|_| ())
    }
}

/// Draws the figure into `path` (and its SVG twin) and returns the PNG's layout.
pub fn render(path: &Path, inputs: &ReportInputs) -> Result<Layout> {
    draw::png_and_svg(path, draw::FIG, &Plot(inputs))
}

struct Plot<'r, 'a>(&'r ReportInputs<'a>);

impl Drawing for Plot<'_, '_> {
    type Layout = Layout;
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<Layout> {
        let inputs = self.0;
        let pb = &inputs.problem;
        let mut figures: Vec<Figure> = inputs
            .postures
            .iter()
            .map(|p| stick::posture_figure(pb, &p.q, &p.contacts, None))
            .collect();
        let height = figures.iter().map(stick::body_height).fold(0.0, f64::max).max(0.1);
        let semi = 0.5 * BODY_FRACTION * height;
        let scale = stick::ellipse_scale(figures.iter().map(|f| f.sigma_max), semi);
        // One world box for all panels: the bodies padded by the largest semi-axis (ellipses sit at the tips).
        let mut bb = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        for f in &mut figures {
            let mut body = f.clone();
            body.ellipses.clear();
            let b = body.bbox();
            bb = [bb[0].min(b[0]), bb[1].max(b[1]), bb[2].min(b[2]), bb[3].max(b[3])];
            stick::rescale(f, scale);
        }
        if !bb.iter().all(|v| v.is_finite()) {
            bb = [-0.5, 0.5, 0.0, 1.6];
        }
        let pad = semi + 0.03;
        let bb = [bb[0] - pad, bb[1] + pad, bb[2].min(0.0) - 0.08, bb[3] + pad];

        let root = root
            .titled("Static postures and their DRMEs", draw::bold(draw::TITLE))
            .map_err(derr(path))?;
        let (w, h) = root.dim_in_pixel();
        let (root, legend_row) = root.split_vertically(h - 44);
        let n = figures.len().max(1);
        let cols: Vec<u32> = (1..n).map(|k| (w as usize * k / n) as u32).collect();
        let panels_area = root.split_by_breakpoints(cols, Vec::<u32>::new());
        let (margin, xl, yl) = (12u32, 50u32, 64u32);
        let mut maps = Vec::new();
        let mut px_per_m = f64::NAN;
        for (k, (area, f)) in panels_area.iter().zip(&mut figures).enumerate() {
            let p = &inputs.postures[k];
            let title = format!("{}: static DRMSI = {}", p.label, draw::full(p.drmsi));
            let area = area.titled(&title, draw::font(draw::LABEL + 2)).map_err(derr(path))?;
            let mut chart = draw::equal_axes_chart(&area, bb, margin, xl, yl, path)?;
            let map = PanelMap::of(&chart);
            px_per_m = (map.px.1 - map.px.0) as f64 / (map.x.1 - map.x.0);
            stick::magnify_small(f, px_per_m);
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
            draw::draw_terrain(&mut chart, pb.terrain, path)?;
            stick::draw_figure(&mut chart, f, None, 3, path)?;
            maps.push(map);
        }
        stick::legend_row(&legend_row, scale * px_per_m, stick::sigma_unit(pb.index), path)?;
        Ok(Layout {
            panels: maps,
            figures,
            scale,
            body_height: height,
        })
    }
}
