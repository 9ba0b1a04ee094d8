//! `walk.gif`: the nominal and the optimal walk of the first gain set side by side, in real time at
//! [`FPS`] frames per second, with terrain, DRMEs, the time and each walk's DRMSI at that instant.

use super::draw::{self, derr};
use super::snapshots::interp;
use super::stick::{self, Figure};
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// `walk.gif`: the first gain set's nominal and optimal walks side by side, in real time, with their DRMEs.
pub struct WalkGif;

/// GIF size, px.
pub const GIF_SIZE: (u32, u32) = (960, 420);
/// Frame rate (GIF delays are whole hundredths of a second: 6 cs → 16.7 fps).
pub const FPS: f64 = 1000.0 / 60.0;
/// Frame delay, ms.
pub const DELAY_MS: u32 = 60;
/// Most frames (longer walks are played faster than real time, the title says so).
pub const MAX_FRAMES: usize = 200;

impl Output for WalkGif {
    fn file_name(&self) -> &'static str {
        "walk.gif"
    }
    fn caption(&self) -> &'static str {
        "Animation, nominal (left) and optimal (right) walk of the first gain set side by side at about 17 frames \
         per second: stick figure, terrain, DRMEs, the time and each walk's DRMSI at that sample."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.animated_walk(false).is_some()
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        draw::ensure_fonts()?;
        let Some(plan) = Plan::new(inputs) else { return Ok(()) };
        let mut out = super::gif_encode::GifWriter::create(path, GIF_SIZE, (DELAY_MS / 10) as u16)?;
        let mut buf = vec![0u8; 3 * (GIF_SIZE.0 * GIF_SIZE.1) as usize];
        for k in 0..plan.times.len() {
            {
                let root = BitMapBackend::with_buffer(&mut buf, GIF_SIZE).into_drawing_area();
                plan.frame(&root, k, path)?;
                root.present().map_err(derr(path))?;
            }
            out.frame(&buf)?;
        }
        Ok(())
    }
}

/// Frame `k` of the animation as a PNG (previews and tests). Returns the number of frames.
pub fn frame_png(path: &Path, inputs: &ReportInputs, k: usize) -> Result<usize> {
    draw::ensure_fonts()?;
    let Some(plan) = Plan::new(inputs) else { return Ok(0) };
    let root = BitMapBackend::new(path, GIF_SIZE).into_drawing_area();
    plan.frame(&root, k.min(plan.times.len().saturating_sub(1)), path)?;
    root.present().map_err(derr(path))?;
    Ok(plan.times.len())
}

/// The walks animated: the first gain set's nominal and optimal walks with snapshots (either may be missing).
pub fn animated<'r>(inputs: &'r ReportInputs) -> Vec<&'r WalkSeries> {
    let Some(first) = inputs.animated_walk(false) else {
        return Vec::new();
    };
    let pick = |p: &str| {
        inputs
            .walks
            .iter()
            .find(|w| w.gain == first.gain && w.posture == p && !w.snapshots.is_empty())
    };
    let both: Vec<&WalkSeries> = [pick("nominal"), pick("optimal")].into_iter().flatten().collect();
    if both.is_empty() {
        vec![first]
    } else {
        both
    }
}

/// What the frames of an animation share, from figures built with ellipse scale 1: the σ scale (m per unit σ)
/// that draws the largest σ₁ as a semi-axis of half [`super::postures::BODY_FRACTION`] of the tallest body, that
/// semi-axis (m), and the bodies' bounding box [xmin, xmax, zmin, zmax] (ellipses left out; infinite when no
/// figure has a finite one). walk.gif and the report's walk viewer use it, so they draw at one scale.
pub fn frame_scale<'f>(figs: impl Iterator<Item = &'f Figure> + Clone) -> (f64, f64, [f64; 4]) {
    let height = figs.clone().map(stick::body_height).fold(0.0, f64::max).max(0.1);
    let semi = 0.5 * super::postures::BODY_FRACTION * height;
    let scale = stick::ellipse_scale(figs.clone().map(|f| f.sigma_max), semi);
    let mut bb = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
    for f in figs {
        let mut body = f.clone();
        body.ellipses.clear();
        let b = body.bbox();
        if b.iter().all(|v| v.is_finite()) {
            bb = [bb[0].min(b[0]), bb[1].max(b[1]), bb[2].min(b[2]), bb[3].max(b[3])];
        }
    }
    (scale, semi, bb)
}

/// Everything the frames share: the walks, their figures per frame, one world window and one ellipse scale.
struct Plan<'a> {
    inputs: &'a ReportInputs<'a>,
    walks: Vec<&'a WalkSeries>,
    /// Frame times, s.
    times: Vec<f64>,
    /// figs[walk][frame], with the time of the snapshot drawn.
    figs: Vec<Vec<(f64, Figure)>>,
    bb: [f64; 4],
    scale: f64,
    /// Playback speed relative to real time (1 unless the walk needs more than MAX_FRAMES frames).
    speed: f64,
}

impl<'a> Plan<'a> {
    fn new(inputs: &'a ReportInputs<'a>) -> Option<Plan<'a>> {
        let walks = animated(inputs);
        let pb = &inputs.problem;
        let (t0, t1) = walks
            .iter()
            .flat_map(|w| w.snapshots.iter().map(|s| s.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t), b.max(t)));
        if !t0.is_finite() {
            return None;
        }
        let real = ((t1 - t0) * FPS).floor() as usize + 1;
        let n = real.min(MAX_FRAMES);
        let speed = if n < real {
            (real - 1) as f64 / (n - 1).max(1) as f64
        } else {
            1.0
        };
        let times: Vec<f64> = (0..n).map(|k| t0 + k as f64 * speed / FPS).collect();
        // Each frame shows the latest snapshot at or before its time.
        let mut figs: Vec<Vec<(f64, Figure)>> = walks
            .iter()
            .map(|w| {
                times
                    .iter()
                    .map(|&t| {
                        let i = w.snapshots.partition_point(|s| s.0 <= t + 1e-9).max(1) - 1;
                        let (ts, q, c) = &w.snapshots[i];
                        (*ts, stick::posture_figure(pb, q, c, None))
                    })
                    .collect()
            })
            .collect();
        let (scale, semi, mut bb) = frame_scale(figs.iter().flatten().map(|f| &f.1));
        for (_, f) in figs.iter_mut().flatten() {
            stick::rescale(f, scale);
        }
        if !bb.iter().all(|v| v.is_finite()) {
            bb = [-0.5, 0.5, 0.0, 1.6];
        }
        let bb = [bb[0] - semi, bb[1] + semi, bb[2].min(0.0) - 0.05, bb[3] + semi];
        Some(Plan {
            inputs,
            walks,
            times,
            figs,
            bb,
            scale,
            speed,
        })
    }

    fn frame(&self, root: &DrawingArea<BitMapBackend<'_>, Shift>, k: usize, path: &Path) -> Result<()> {
        let pb = &self.inputs.problem;
        let t = self.times[k];
        root.fill(&WHITE).map_err(derr(path))?;
        let speed = if self.speed > 1.0 {
            format!(" (played {:.1}× real time)", self.speed)
        } else {
            String::new()
        };
        let root = root
            .titled(&format!("t = {t:.2} s{speed}"), draw::bold(draw::LABEL))
            .map_err(derr(path))?;
        let (w, h) = root.dim_in_pixel();
        let (panels, note) = root.split_vertically(h - 22);
        let n = self.walks.len() as u32;
        let cols: Vec<u32> = (1..n).map(|c| w * c / n).collect();
        let mut px_per_m = f64::NAN;
        for ((walk, figs), area) in self
            .walks
            .iter()
            .zip(&self.figs)
            .zip(panels.split_by_breakpoints(cols, Vec::<u32>::new()).iter())
        {
            let (ts, f) = &figs[k];
            let d = interp(walk, *ts).filter(|d| d.is_finite()).unwrap_or(f.drmsi);
            let title = format!("{}: DRMSI {}", walk.posture, draw::full(d));
            let area = area.titled(&title, draw::font(draw::TICK)).map_err(derr(path))?;
            let mut chart = draw::equal_axes_chart(&area, self.bb, 6, 36, 46, path)?;
            let map = super::PanelMap::of(&chart);
            px_per_m = (map.px.1 - map.px.0) as f64 / (map.x.1 - map.x.0);
            let mut f = f.clone();
            stick::magnify_small(&mut f, px_per_m);
            chart
                .configure_mesh()
                .label_style(draw::font(draw::TICK - 4))
                .x_labels(5)
                .y_labels(5)
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .draw()
                .map_err(derr(path))?;
            draw::draw_terrain(&mut chart, pb.terrain, path)?;
            stick::draw_figure(&mut chart, &f, None, 2, path)?;
        }
        let bar = stick::scale_bar(self.scale * px_per_m);
        let text = format!(
            "x, z in m; red: DRME, a semi-axis of σ = {} {} is drawn {:.0} px; ×10ᵏ: drawn 10ᵏ× larger",
            draw::short(bar),
            stick::sigma_unit(pb.index),
            bar * self.scale * px_per_m
        );
        note.draw(&Text::new(text, (10, 2), draw::font(draw::TICK - 4)))
            .map_err(derr(path))?;
        Ok(())
    }
}
