//! `snapshots.png`: a strip of walking snapshots with their DRMEs (the paper's Fig. 8): one panel per snapshot,
//! each centred on the robot, all with the same equal-axes scale and the same ellipse scale.

use super::draw::{self, derr, Area, Drawing, PanelMap};
use super::stick::{self, Figure};
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

/// `snapshots.png`: a strip of walking snapshots with their DRMEs (the paper's Fig. 8).
pub struct Snapshots;

/// Most panels in the strip.
pub const MAX_PANELS: usize = 5;

impl Output for Snapshots {
    fn file_name(&self) -> &'static str {
        "snapshots.png"
    }
    fn caption(&self) -> &'static str {
        "Snapshots of the walk with the DRMEs at the index-link tips (cf. Fig. 8); equal axes, one ellipse scale."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.animated_walk(false).is_some()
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
        let Some(w) = inputs.animated_walk(false) else {
            return Ok(());
        };
        let pb = &inputs.problem;
        let (margin, xl, yl) = (6u32, 48u32, 58u32);
        let (mut n, mut strip) = (w.snapshots.len().min(MAX_PANELS), None);
        // Fewer, wider panels when the figures need them: each panel's plotting area should be about as wide
        // (at the common scale) as the widest figure.
        for _ in 0..MAX_PANELS {
            let st = Strip::build(pb, w, n);
            let (_, h) = draw::FIG;
            let ph = h as f64 - 36.0 - 44.0 - 26.0 - (2 * margin + xl) as f64; // title, legend, panel title, labels
            let need = st.wx * ph / (st.z.1 - st.z.0) + (2 * margin + yl) as f64;
            let fit = ((draw::FIG.0 as f64 / need).floor() as usize).max(1);
            let done = fit >= n || n == 1;
            strip = Some(st);
            if done {
                break;
            }
            n = fit.min(n - 1);
        }
        let Some(Strip {
            picks,
            mut figs,
            scale,
            wx,
            z: (z0, z1),
        }) = strip
        else {
            return Ok(());
        };
        let root = root
            .titled(&format!("Walking snapshots: {}", w.label), draw::bold(draw::TITLE - 2))
            .map_err(derr(path))?;
        let (ww, hh) = root.dim_in_pixel();
        let (root, legend_row) = root.split_vertically(hh - 44);
        let cols: Vec<u32> = (1..n).map(|k| (ww as usize * k / n) as u32).collect();
        let mut px_per_m = f64::NAN;
        for (k, area) in root.split_by_breakpoints(cols, Vec::<u32>::new()).iter().enumerate() {
            let f = &mut figs[k];
            let t = w.snapshots[picks[k]].0;
            let d = interp(w, t).filter(|d| d.is_finite()).unwrap_or(f.drmsi);
            let area = area
                .titled(
                    &format!("t = {t:.2} s, DRMSI {}", draw::full(d)),
                    draw::font(draw::TICK),
                )
                .map_err(derr(path))?;
            let b = f.bbox();
            let cx = if b[0].is_finite() { 0.5 * (b[0] + b[1]) } else { 0.0 };
            let mut chart =
                draw::equal_axes_chart(&area, [cx - 0.5 * wx, cx + 0.5 * wx, z0, z1], margin, xl, yl, path)?;
            let map = PanelMap::of(&chart);
            px_per_m = (map.px.1 - map.px.0) as f64 / (map.x.1 - map.x.0);
            stick::magnify_small(f, px_per_m);
            let lab = |v: &f64| format!("{v:.1}");
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc(if k == 0 { "z (m)" } else { "" })
                .axis_desc_style(draw::font(draw::LABEL - 2))
                .label_style(draw::font(draw::TICK - 1))
                .x_label_formatter(&lab)
                .y_label_formatter(&lab)
                .x_labels(4)
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(BLACK.mix(0.08))
                .draw()
                .map_err(derr(path))?;
            draw::draw_terrain(&mut chart, pb.terrain, path)?;
            stick::draw_figure(&mut chart, f, None, 2, path)?;
        }
        stick::legend_row(&legend_row, scale * px_per_m, stick::sigma_unit(pb.index), path)
    }
}

/// The snapshots picked for a strip of `n` panels, their figures at one ellipse scale, the widest figure's width
/// and the common z range (m).
struct Strip {
    picks: Vec<usize>,
    figs: Vec<Figure>,
    scale: f64,
    wx: f64,
    z: (f64, f64),
}

impl Strip {
    fn build(pb: &super::ReportProblem, w: &WalkSeries, n: usize) -> Strip {
        let m = w.snapshots.len();
        let picks: Vec<usize> = (0..n).map(|k| if n <= 1 { 0 } else { k * (m - 1) / (n - 1) }).collect();
        let mut figs: Vec<Figure> = picks
            .iter()
            .map(|&i| stick::posture_figure(pb, &w.snapshots[i].1, &w.snapshots[i].2, None))
            .collect();
        let scale = stick::ellipse_scale(
            figs.iter().map(|f| f.sigma_max),
            0.4 * super::postures::BODY_FRACTION * figs.first().map(stick::body_height).unwrap_or(1.0),
        );
        for f in &mut figs {
            stick::rescale(f, scale);
        }
        // Common window size: the widest figure; each panel is centred on its own figure.
        let (mut wx, mut z0, mut z1) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
        for f in &figs {
            let b = f.bbox();
            if b.iter().all(|v| v.is_finite()) {
                wx = wx.max(b[1] - b[0]);
                z0 = z0.min(b[2]);
                z1 = z1.max(b[3]);
            }
        }
        if !z0.is_finite() {
            (wx, z0, z1) = (1.0, 0.0, 1.6);
        }
        Strip {
            picks,
            figs,
            scale,
            wx: wx + 0.1,
            z: (z0.min(0.0) - 0.05, z1 + 0.05),
        }
    }
}

/// The walk's DRMSI at time `t` (linear interpolation between samples), if the series covers `t`.
pub fn interp(w: &WalkSeries, t: f64) -> Option<f64> {
    let n = w.t.len().min(w.drmsi.len());
    if n == 0 || t < w.t[0] || t > w.t[n - 1] {
        return None;
    }
    if n == 1 {
        return Some(w.drmsi[0]); // a one-sample series (a walk that fell at t = 0)
    }
    let i = w.t[..n].partition_point(|&s| s <= t).clamp(1, n - 1);
    let (t0, t1) = (w.t[i - 1], w.t[i]);
    let a = if t1 > t0 {
        ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    Some(w.drmsi[i - 1] * (1.0 - a) + w.drmsi[i] * a)
}
