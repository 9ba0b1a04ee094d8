//! `walk.gif`: animated stick figure of the optimal walk with terrain, DRMEs and a DRMSI counter.

use super::draw::{self, derr, Figure};
use super::snapshots::interp;
use super::{Output, ReportInputs};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

pub struct WalkGif;

/// GIF size, px.
pub const GIF_SIZE: (u32, u32) = (800, 500);
/// Most frames (snapshots are subsampled beyond).
pub const MAX_FRAMES: usize = 80;

impl Output for WalkGif {
    fn file_name(&self) -> &'static str {
        "walk.gif"
    }
    fn caption(&self) -> &'static str {
        "Animation of the optimal walk: stick figure, terrain, DRMEs and the DRMSI at each frame."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.animated_walk(true).is_some()
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        draw::ensure_fonts()?;
        let Some(w) = inputs.animated_walk(true) else {
            return Ok(());
        };
        let pb = inputs.problem;
        let stride = w.snapshots.len().div_ceil(MAX_FRAMES).max(1);
        let snaps: Vec<_> = w.snapshots.iter().step_by(stride).collect();
        let mut figs: Vec<Figure> = snaps
            .iter()
            .map(|(_, q, c)| draw::posture_figure(pb, q, c, None))
            .collect();
        let scale = draw::ellipse_scale(figs.iter().map(|f| f.sigma_max), super::postures::ELLIPSE_SIZE);
        let mut bb = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        for f in &mut figs {
            draw::rescale(f, scale);
            let b = f.bbox();
            if b.iter().all(|v| v.is_finite()) {
                bb = [bb[0].min(b[0]), bb[1].max(b[1]), bb[2].min(b[2]), bb[3].max(b[3])];
            }
        }
        if !bb.iter().all(|v| v.is_finite()) {
            bb = [-0.5, 0.5, 0.0, 1.6];
        }
        let bb = [bb[0] - 0.1, bb[1] + 0.1, bb[2].min(0.0) - 0.05, bb[3] + 0.12];
        // Frame delay from the snapshot spacing (GIF delays are in 10 ms units; plotters takes ms).
        let dt = if snaps.len() > 1 {
            (snaps[snaps.len() - 1].0 - snaps[0].0) / (snaps.len() - 1) as f64
        } else {
            0.1
        };
        let delay = ((dt * 1000.0).round() as u32).clamp(40, 1000);
        let root = BitMapBackend::gif(path, GIF_SIZE, delay)
            .map_err(derr(path))?
            .into_drawing_area();
        let (margin, xl, yl) = (10u32, 45u32, 60u32);
        let unit = draw::sigma_unit(pb);
        for (k, f) in figs.iter().enumerate() {
            let t = snaps[k].0;
            root.fill(&WHITE).map_err(derr(path))?;
            let d = interp(w, t).unwrap_or(f.drmsi);
            let title = format!("{}   t = {t:.2} s   DRMSI = {}", w.posture, draw::full(d));
            let area = root.titled(&title, draw::bold(draw::LABEL)).map_err(derr(path))?;
            let (pw, ph) = draw::plot_size(&area, margin, xl, yl);
            let (x, y) = draw::equal_axes(bb, pw, ph);
            let mut chart = ChartBuilder::on(&area)
                .margin(margin)
                .x_label_area_size(xl)
                .y_label_area_size(yl)
                .build_cartesian_2d(x.0..x.1, y.0..y.1)
                .map_err(derr(path))?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("z (m)")
                .axis_desc_style(draw::font(draw::TICK))
                .label_style(draw::font(draw::TICK - 2))
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .draw()
                .map_err(derr(path))?;
            draw::draw_terrain(&mut chart, &pb.spec.terrain, x, y, path)?;
            draw::draw_figure(&mut chart, f, None, 2, path)?;
            let note = format!("red: DRME, σ = 1 {unit} drawn as {:.2} mm", scale * 1e3);
            let (px, py) = chart.backend_coord(&(x.0, y.1));
            area.draw(&Text::new(note, (px + 8, py + 6), draw::font(draw::TICK - 3)))
                .map_err(derr(path))?;
            root.present().map_err(derr(path))?;
        }
        Ok(())
    }
}
