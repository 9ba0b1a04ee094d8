//! `drmsi_time.png` (DRMSI vs time, nominal vs optimal, one line per gain set, surface-contact instants marked:
//! the paper's Fig. 10) and `drmsi_rises.png` (DRMSI vs time for several ladder rises: Fig. 12).

use super::draw::{self, derr, PanelMap};
use super::{Output, ReportInputs, WalkSeries};
use crate::error::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

pub struct DrmsiTime;
pub struct DrmsiRises;

impl Output for DrmsiTime {
    fn file_name(&self) -> &'static str {
        "drmsi_time.png"
    }
    fn caption(&self) -> &'static str {
        "DRMSI along the walk, nominal (dashed) vs optimal (solid) posture, one colour per visual-lifting gain set; \
         dots mark the instants the support foot comes into surface contact (cf. Fig. 10)."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.walks.iter().any(|w| !w.drmsi.is_empty())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render(
            path,
            &inputs.walks,
            Grouping::Gain,
            "DRMSI during walking: nominal vs optimal posture",
        )
        .map(|_| ())
    }
}

impl Output for DrmsiRises {
    fn file_name(&self) -> &'static str {
        "drmsi_rises.png"
    }
    fn caption(&self) -> &'static str {
        "DRMSI along the walk over ladders of different rise (cf. Fig. 12); dots mark surface-contact instants."
    }
    fn applies(&self, inputs: &ReportInputs) -> bool {
        inputs.rises.iter().any(|w| !w.drmsi.is_empty())
    }
    fn render(&self, path: &Path, inputs: &ReportInputs) -> Result<()> {
        render(
            path,
            &inputs.rises,
            Grouping::Rise,
            "DRMSI during walking over ladders of different rise",
        )
        .map(|_| ())
    }
}

/// How series get their colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grouping {
    /// One colour per gain set; nominal dashed, optimal solid.
    Gain,
    /// One colour per series (rise).
    Rise,
}

/// What [`render`] drew: the panel map; `log` true if y is log10(DRMSI) (labels show DRMSI).
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    pub panel: PanelMap,
    pub log: bool,
}

impl Layout {
    /// Pixel of a (t, DRMSI) sample.
    pub fn to_pixel(&self, t: f64, d: f64) -> (i32, i32) {
        self.panel
            .to_pixel([t, if self.log { d.max(1e-300).log10() } else { d }])
    }
}

/// Colour of series `k` of `walks` under `g`.
pub fn series_color(walks: &[WalkSeries], k: usize, g: Grouping) -> RGBColor {
    let idx = match g {
        Grouping::Rise => k,
        Grouping::Gain => {
            let mut gains: Vec<[f64; 3]> = Vec::new();
            for w in walks {
                if !gains.contains(&w.gain) {
                    gains.push(w.gain);
                }
            }
            gains.iter().position(|x| *x == walks[k].gain).unwrap_or(0)
        }
    };
    draw::PALETTE[idx % draw::PALETTE.len()]
}

/// Draws the DRMSI series of `walks` into `path`.
pub fn render(path: &Path, walks: &[WalkSeries], g: Grouping, title: &str) -> Result<Layout> {
    draw::ensure_fonts()?;
    let finite = |d: &f64| d.is_finite();
    let all: Vec<f64> = walks
        .iter()
        .flat_map(|w| w.drmsi.iter().copied())
        .filter(finite)
        .collect();
    let (tmin, tmax) = walks
        .iter()
        .flat_map(|w| w.t.iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t), b.max(t)));
    let (tmin, tmax) = if tmin.is_finite() && tmax > tmin {
        (tmin, tmax)
    } else {
        (0.0, 1.0)
    };
    let pos: Vec<f64> = all.iter().copied().filter(|d| *d > 0.0).collect();
    let (dmin, dmax) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &d| (a.min(d), b.max(d)));
    let pmin = pos.iter().copied().fold(f64::INFINITY, f64::min);
    // Log scale when the series span more than a factor 20 and are all positive.
    let log = pos.len() == all.len() && !pos.is_empty() && dmax / pmin > 20.0;
    let tr = |d: f64| if log { d.log10() } else { d };
    let (y0, y1) = if all.is_empty() {
        (0.0, 1.0)
    } else if log {
        // The data fill the lower ~70 %: room above for the legend.
        let (lo, hi) = (pmin.log10() - 0.05, dmax.log10());
        (lo, lo + (hi - lo) / 0.7)
    } else {
        let lo = dmin.min(0.0);
        (lo, lo + (dmax - lo).max(1e-9) / 0.7)
    };
    let root = BitMapBackend::new(path, draw::FIG).into_drawing_area();
    root.fill(&WHITE).map_err(derr(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, draw::bold(draw::TITLE))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(95)
        .build_cartesian_2d(tmin..tmax, y0..y1)
        .map_err(derr(path))?;
    let ylab = |v: &f64| draw::short(*v);
    let mut mesh = chart.configure_mesh();
    if log {
        // Decade ticks (1, 2, 5 × 10^k) are drawn below; plotters' ticks would sit at odd values of log10.
        mesh.y_labels(0).disable_y_mesh();
    }
    mesh.x_desc("time t (s)")
        .y_desc(if log { "DRMSI (log scale)" } else { "DRMSI" })
        .axis_desc_style(draw::font(draw::LABEL))
        .label_style(draw::font(draw::TICK))
        .y_label_formatter(&ylab)
        .light_line_style(BLACK.mix(0.03))
        .bold_line_style(BLACK.mix(0.1))
        .draw()
        .map_err(derr(path))?;
    if log {
        let mut ticks = Vec::new();
        for e in (y0.floor() as i32)..=(y1.ceil() as i32) {
            for m in [1.0, 2.0, 5.0] {
                let v = m * 10f64.powi(e);
                if v.log10() >= y0 && v.log10() <= y1 {
                    ticks.push(v);
                }
            }
        }
        chart
            .draw_series(ticks.iter().map(|v| {
                PathElement::new(
                    vec![(tmin, v.log10()), (tmax, v.log10())],
                    BLACK.mix(0.1).stroke_width(1),
                )
            }))
            .map_err(derr(path))?;
        let tick_font = draw::font(draw::TICK).pos(Pos::new(HPos::Right, VPos::Center));
        for v in &ticks {
            let (px, py) = chart.backend_coord(&(tmin, v.log10()));
            root.draw(&Text::new(draw::short(*v), (px - 10, py), tick_font.clone()))
                .map_err(derr(path))?;
            root.draw(&PathElement::new(vec![(px - 6, py), (px, py)], BLACK.stroke_width(1)))
                .map_err(derr(path))?;
        }
    }
    for (k, w) in walks.iter().enumerate() {
        let c = series_color(walks, k, g);
        let pts: Vec<(f64, f64)> =
            w.t.iter()
                .zip(&w.drmsi)
                .filter(|(_, d)| d.is_finite() && (!log || **d > 0.0))
                .map(|(t, d)| (*t, tr(*d)))
                .collect();
        let dashed = g == Grouping::Gain && w.posture != "optimal";
        let style = c.stroke_width(3);
        let ann = if dashed {
            chart
                .draw_series(DashedLineSeries::new(pts.clone(), 12, 7, style))
                .map_err(derr(path))?
        } else {
            chart
                .draw_series(LineSeries::new(pts.clone(), style))
                .map_err(derr(path))?
        };
        let label = if g == Grouping::Rise && w.label.is_empty() {
            format!("rise {:.3} m", w.rise)
        } else {
            w.label.clone()
        };
        ann.label(label).legend(move |(x, y)| {
            let gap = if dashed { (8, 14) } else { (11, 11) };
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (gap.0, 0)], c.stroke_width(3))
                + PathElement::new(vec![(gap.1, 0), (22, 0)], c.stroke_width(3))
        });
        // Surface-contact instants: samples where the support foot comes into surface contact.
        let marks: Vec<(f64, f64)> = (0..w.surface_contact.len().min(w.t.len()).min(w.drmsi.len()))
            .filter(|&i| w.surface_contact[i] && (i == 0 || !w.surface_contact[i - 1]))
            .filter(|&i| w.drmsi[i].is_finite() && (!log || w.drmsi[i] > 0.0))
            .map(|i| (w.t[i], tr(w.drmsi[i])))
            .collect();
        chart
            .draw_series(
                marks
                    .iter()
                    .map(|p| EmptyElement::at(*p) + Circle::new((0, 0), 7, c.filled()) + Circle::new((0, 0), 7, BLACK)),
            )
            .map_err(derr(path))?;
    }
    // One legend entry for the markers.
    chart
        .draw_series(std::iter::empty::<Circle<(f64, f64), u32>>())
        .map_err(derr(path))?
        .label("surface contact begins")
        .legend(|(x, y)| EmptyElement::at((x + 11, y)) + Circle::new((0, 0), 7, BLACK.mix(0.5).filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(draw::font(draw::TICK))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(derr(path))?;
    let panel = PanelMap::of(&chart);
    root.present().map_err(derr(path))?;
    Ok(Layout { panel, log })
}
