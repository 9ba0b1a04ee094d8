//! `drmsi_time.png` (the paper's Fig. 10: DRMSI vs time over the 2.5–3.5 s window, one panel per gain set so
//! coinciding curves stay apart, surface-contact instants marked, plus a whole-walk panel) and `drmsi_rises.png`
//! (Fig. 12: DRMSI vs time per ladder rise, and a bar chart of the walks' mean DRMSI with their numerical noise).

use super::draw::{self, derr, Area, Drawing};
use super::series_panel::{self, Curve, Panel};
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::prelude::*;
use std::path::Path;

/// `drmsi_time.png`: DRMSI over time of every walk, then one panel per gain set (the paper's Fig. 10).
pub struct DrmsiTime;
/// `drmsi_rises.png`: DRMSI over time of the walks over several ladder rises (the paper's Fig. 12).
pub struct DrmsiRises;

/// The paper's Fig. 10 window, s.
pub const WINDOW: (f64, f64) = (2.5, 3.5);
/// Size of the two multi-panel figures, px.
pub const TALL: (u32, u32) = (1200, 1000);
/// Most window panels (gain sets) and rise panels drawn.
pub const MAX_PANELS: usize = 4;

impl Output for DrmsiTime {
    fn file_name(&self) -> &'static str {
        "drmsi_time.png"
    }
    fn caption(&self) -> &'static str {
        "DRMSI at every simulation sample (not a mean) along the walk (cf. Fig. 10): top, the whole walk; below, \
         the paper's 2.5–3.5 s window, one panel per visual-lifting gain set. Nominal dashed, optimal solid; \
         filled circles mark the samples where the support foot comes into surface contact. Panel titles give \
         the mean over the window's samples. Log axis only where the data span more than a factor 20."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.walks.iter().any(|w| !w.drmsi.is_empty())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render_time(path, &inputs.walks).map(|_| ())
    }
}

impl Output for DrmsiRises {
    fn file_name(&self) -> &'static str {
        "drmsi_rises.png"
    }
    fn caption(&self) -> &'static str {
        "DRMSI at every sample of the walk over ladders of different rise (cf. Fig. 12), one panel per walk on a \
         shared axis, surface-contact instants marked; right, each walk's mean DRMSI over all its samples, with \
         an error bar for its numerical noise (|mean at dt − mean at dt/2|) where that was computed."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.rises.iter().any(|w| !w.drmsi.is_empty())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render_rises(path, &inputs.rises).map(|_| ())
    }
}

/// What a figure drew: its DRMSI panels (for `drmsi_time`: the whole walk first, then one per gain set).
#[derive(Clone, Debug)]
pub struct Layout {
    /// The panels drawn, in drawing order.
    pub panels: Vec<Panel>,
}

/// Gain sets in first-seen order.
fn gains(walks: &[WalkSeries]) -> Vec<[f64; 3]> {
    let mut g: Vec<[f64; 3]> = Vec::new();
    for w in walks {
        if !g.contains(&w.gain) {
            g.push(w.gain);
        }
    }
    g
}

/// Colour of a walk in `drmsi_time`: one per gain set.
pub fn series_color(walks: &[WalkSeries], k: usize) -> RGBColor {
    let idx = gains(walks).iter().position(|g| *g == walks[k].gain).unwrap_or(0);
    draw::PALETTE[idx % draw::PALETTE.len()]
}

fn gain_text(g: [f64; 3]) -> String {
    format!(
        "Kp = diag[{}, {}, {}]",
        draw::short(g[0]),
        draw::short(g[1]),
        draw::short(g[2])
    )
}

fn t_range(walks: &[&WalkSeries]) -> (f64, f64) {
    let (a, b) = walks
        .iter()
        .flat_map(|w| w.t.iter().copied().filter(|t| t.is_finite()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t), b.max(t)));
    if a.is_finite() && b > a {
        (a, b)
    } else {
        (0.0, 1.0)
    }
}

/// Mean of the finite samples of `w` in `[t0, t1]`.
pub fn window_mean(w: &WalkSeries, (t0, t1): (f64, f64)) -> Option<f64> {
    let v: Vec<f64> =
        w.t.iter()
            .zip(&w.drmsi)
            .filter(|(t, d)| **t >= t0 && **t <= t1 && d.is_finite())
            .map(|(_, d)| *d)
            .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Draws `drmsi_time.png` (and its SVG).
pub fn render_time(path: &Path, walks: &[WalkSeries]) -> Result<Layout> {
    draw::png_and_svg(path, TALL, &TimePlot(walks))
}

/// Draws `drmsi_rises.png` (and its SVG).
pub fn render_rises(path: &Path, rises: &[WalkSeries]) -> Result<Layout> {
    draw::png_and_svg(path, TALL, &RisePlot(rises))
}

struct TimePlot<'w>(&'w [WalkSeries]);

impl Drawing for TimePlot<'_> {
    type Layout = Layout;
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<Layout> {
        let walks = self.0;
        let curve = |k: usize| Curve {
            walk: &walks[k],
            colour: series_color(walks, k),
            dashed: walks[k].posture != "optimal",
        };
        let root = root
            .titled(
                "DRMSI during walking, nominal vs optimal posture",
                draw::bold(draw::TITLE),
            )
            .map_err(derr(path))?;
        let (legend, rest) = root.split_vertically(40);
        let mut entries: Vec<(RGBColor, bool, String)> = gains(walks)
            .iter()
            .enumerate()
            .map(|(i, g)| (draw::PALETTE[i % draw::PALETTE.len()], false, gain_text(*g)))
            .collect();
        let grey = RGBColor(110, 110, 110);
        entries.push((grey, true, "nominal".into()));
        entries.push((grey, false, "optimal".into()));
        series_panel::legend(&legend, &entries, path)?;
        let (_, h) = rest.dim_in_pixel();
        let (top, bottom) = rest.split_vertically(h * 45 / 100);
        let all: Vec<Curve> = (0..walks.len()).map(curve).collect();
        let span = t_range(&walks.iter().collect::<Vec<_>>());
        // The paper's window where the walks cover it, else the walk's middle second.
        let window = if span.0 <= WINDOW.0 && span.1 >= WINDOW.1 {
            WINDOW
        } else {
            let m = 0.5 * (span.0 + span.1);
            ((m - 0.5).max(span.0), (m + 0.5).min(span.1))
        };
        let mut panels = vec![series_panel::draw_panel(
            &top,
            &all,
            span,
            None,
            &format!(
                "whole walk, every gain set; below: the {:.1}–{:.1} s window per gain set, with its mean",
                window.0, window.1
            ),
            true,
            path,
        )?];
        let gs: Vec<[f64; 3]> = gains(walks).into_iter().take(MAX_PANELS).collect();
        let (w, _) = bottom.dim_in_pixel();
        let cols: Vec<u32> = (1..gs.len()).map(|k| w * k as u32 / gs.len() as u32).collect();
        for (g, area) in gs
            .iter()
            .zip(bottom.split_by_breakpoints(cols, Vec::<u32>::new()).iter())
        {
            let ks: Vec<usize> = (0..walks.len()).filter(|&k| walks[k].gain == *g).collect();
            let curves: Vec<Curve> = ks.iter().map(|&k| curve(k)).collect();
            let means: Vec<String> = ks
                .iter()
                .map(|&k| {
                    let m = window_mean(&walks[k], window).map(draw::full).unwrap_or("n/a".into());
                    format!("{}. {m}", &walks[k].posture[..3.min(walks[k].posture.len())])
                })
                .collect();
            let title = format!(
                "Kp [{}, {}, {}]: mean {}",
                draw::short(g[0]),
                draw::short(g[1]),
                draw::short(g[2]),
                means.join(", ")
            );
            panels.push(series_panel::draw_panel(
                area, &curves, window, None, &title, true, path,
            )?);
        }
        Ok(Layout { panels })
    }
}

struct RisePlot<'w>(&'w [WalkSeries]);

impl Drawing for RisePlot<'_> {
    type Layout = Layout;
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, path: &Path) -> Result<Layout> {
        let rises: Vec<&WalkSeries> = self
            .0
            .iter()
            .filter(|w| !w.drmsi.is_empty())
            .take(MAX_PANELS + 2)
            .collect();
        let root = root
            .titled(
                "DRMSI during walking over ladders of different rise",
                draw::bold(draw::TITLE),
            )
            .map_err(derr(path))?;
        let (w, h) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally(w * 62 / 100);
        let colour = |k: usize| draw::PALETTE[k % draw::PALETTE.len()];
        let curves: Vec<Curve> = rises
            .iter()
            .enumerate()
            .map(|(k, w)| Curve {
                walk: w,
                colour: colour(k),
                dashed: false,
            })
            .collect();
        let span = t_range(&rises);
        // One y range for all rise panels, so that they compare.
        let shared = series_panel::y_range(&curves, span);
        let n = curves.len().max(1) as u32;
        let rows: Vec<u32> = (1..n).map(|k| h * k / n).collect();
        let mut panels = Vec::new();
        for (k, area) in left.split_by_breakpoints(Vec::<u32>::new(), rows).iter().enumerate() {
            let last = k + 1 == curves.len();
            panels.push(series_panel::draw_panel(
                area,
                &curves[k..=k],
                span,
                Some(shared),
                &rises[k].label,
                last,
                path,
            )?);
        }
        draw_means(&right, &rises, colour, path)?;
        Ok(Layout { panels })
    }
}

/// Bar chart of each walk's mean DRMSI, ± its numerical noise where known, on an axis fitted to the bars.
fn draw_means<DB: DrawingBackend>(
    area: &Area<DB>,
    walks: &[&WalkSeries],
    colour: impl Fn(usize) -> RGBColor,
    path: &Path,
) -> Result<()> {
    let bars: Vec<(f64, f64)> = walks
        .iter()
        .map(|w| (w.mean_drmsi().unwrap_or(f64::NAN), w.drmsi_noise.unwrap_or(0.0).abs()))
        .collect();
    let (lo, hi) = bars
        .iter()
        .filter(|b| b.0.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), b| {
            (a.min(b.0 - b.1), c.max(b.0 + b.1))
        });
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    let pad = 0.25 * (hi - lo).max(0.01 * hi.abs()).max(1e-9);
    let (y0, y1) = ((lo - pad).max(0.0), hi + pad);
    let title = if bars.iter().any(|b| b.1 > 0.0) {
        "mean DRMSI over all samples of each walk, ± noise"
    } else {
        "mean DRMSI over all samples (no noise estimate)"
    };
    let area = area.titled(title, draw::font(draw::TICK)).map_err(derr(path))?;
    let n = bars.len().max(1) as f64;
    let mut chart = ChartBuilder::on(&area)
        .margin(10)
        .margin_right(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..n, y0..y1)
        .map_err(derr(path))?;
    let ylab = |v: &f64| draw::short(*v);
    let xlab = |v: &f64| {
        let k = v.floor() as usize;
        if (v - k as f64 - 0.5).abs() < 1e-6 {
            walks
                .get(k)
                .map(|w| format!("δh {} m", draw::short(w.rise)))
                .unwrap_or_default()
        } else {
            String::new()
        }
    };
    let axis = if y0 > 0.0 {
        format!("mean DRMSI (axis from {})", draw::short(y0))
    } else {
        "mean DRMSI".to_string()
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * bars.len() + 1)
        .x_label_formatter(&xlab)
        .y_label_formatter(&ylab)
        .y_desc(axis)
        .axis_desc_style(draw::font(draw::TICK))
        .label_style(draw::font(draw::TICK - 2))
        .bold_line_style(BLACK.mix(0.1))
        .light_line_style(BLACK.mix(0.03))
        .draw()
        .map_err(derr(path))?;
    for (k, (m, e)) in bars.iter().enumerate().filter(|(_, b)| b.0.is_finite()) {
        let x = k as f64;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x + 0.2, y0), (x + 0.8, *m)],
                colour(k).mix(0.75).filled(),
            )))
            .map_err(derr(path))?;
        if *e > 0.0 {
            let (a, b) = ((m - e).max(y0), (m + e).min(y1));
            let s = BLACK.stroke_width(2);
            chart
                .draw_series([
                    PathElement::new(vec![(x + 0.5, a), (x + 0.5, b)], s),
                    PathElement::new(vec![(x + 0.4, a), (x + 0.6, a)], s),
                    PathElement::new(vec![(x + 0.4, b), (x + 0.6, b)], s),
                ])
                .map_err(derr(path))?;
        }
        let label = if *e > 0.0 {
            format!("{} ± {}", draw::full(*m), draw::short(*e))
        } else {
            draw::full(*m)
        };
        let (px, py) = chart.backend_coord(&(x + 0.5, (m + e).min(y1)));
        let (bx, by) = area.get_base_pixel();
        let (px, py) = (px - bx, py - by);
        let f = draw::font(draw::TICK - 3).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Bottom,
        ));
        area.draw(&Text::new(label, (px, py - 4), f)).map_err(derr(path))?;
    }
    Ok(())
}
