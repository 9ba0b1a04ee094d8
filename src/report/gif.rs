//! `walk.gif`: animated stick figure of the optimal walk with terrain, DRMEs and a DRMSI counter.

use super::draw::{self, derr, Figure};
use super::snapshots::interp;
use super::{Output, ReportInputs};
use crate::error::Result;
use plotters::coord::Shift;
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
        let Some(plan) = Plan::new(inputs) else { return Ok(()) };
        let root = BitMapBackend::gif(path, GIF_SIZE, plan.delay)
            .map_err(derr(path))?
            .into_drawing_area();
        for k in 0..plan.figs.len() {
            plan.frame(&root, k, path)?;
            root.present().map_err(derr(path))?;
        }
        Ok(())
    }
}

/// Frame `k` of the animation as a PNG (previews and tests). Returns the number of frames.
pub fn frame_png(path: &Path, inputs: &ReportInputs, k: usize) -> Result<usize> {
    draw::ensure_fonts()?;
    let Some(plan) = Plan::new(inputs) else { return Ok(0) };
    let root = BitMapBackend::new(path, GIF_SIZE).into_drawing_area();
    plan.frame(&root, k.min(plan.figs.len().saturating_sub(1)), path)?;
    root.present().map_err(derr(path))?;
    Ok(plan.figs.len())
}

/// Everything the frames share: the walk, its figures, one world window and one ellipse scale.
struct Plan<'a> {
    inputs: &'a ReportInputs<'a>,
    walk: &'a super::WalkSeries,
    times: Vec<f64>,
    figs: Vec<Figure>,
    bb: [f64; 4],
    scale: f64,
    delay: u32,
}

impl<'a> Plan<'a> {
    fn new(inputs: &'a ReportInputs<'a>) -> Option<Plan<'a>> {
        let w = inputs.animated_walk(true)?;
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
        let times: Vec<f64> = snaps.iter().map(|s| s.0).collect();
        // Frame delay from the snapshot spacing, ms (real time).
        let dt = if times.len() > 1 {
            (times[times.len() - 1] - times[0]) / (times.len() - 1) as f64
        } else {
            0.1
        };
        let delay = ((dt * 1000.0).round() as u32).clamp(40, 1000);
        Some(Plan {
            inputs,
            walk: w,
            times,
            figs,
            bb,
            scale,
            delay,
        })
    }

    fn frame(&self, root: &DrawingArea<BitMapBackend<'_>, Shift>, k: usize, path: &Path) -> Result<()> {
        let pb = self.inputs.problem;
        let (f, t) = (&self.figs[k], self.times[k]);
        let (margin, xl, yl) = (10u32, 45u32, 60u32);
        root.fill(&WHITE).map_err(derr(path))?;
        let d = interp(self.walk, t).filter(|d| d.is_finite()).unwrap_or(f.drmsi);
        let title = format!("{}   t = {t:.2} s   DRMSI = {}", self.walk.posture, draw::full(d));
        let area = root.titled(&title, draw::bold(draw::LABEL)).map_err(derr(path))?;
        let mut chart = draw::equal_axes_chart(&area, self.bb, margin, xl, yl, path)?;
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
        draw::draw_terrain(&mut chart, &pb.spec.terrain, path)?;
        draw::draw_figure(&mut chart, f, None, 2, path)?;
        let note = format!(
            "red: DRME, σ = 1 {} drawn as {:.2} mm",
            draw::sigma_unit(pb),
            self.scale * 1e3
        );
        let (px, py) = chart.backend_coord(&(chart.x_range().start, chart.y_range().end));
        root.draw(&Text::new(note, (px + 8, py + 6), draw::font(draw::TICK - 3)))
            .map_err(derr(path))?;
        Ok(())
    }
}
