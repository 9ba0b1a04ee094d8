//! Shared drawing pieces: font registration, error mapping, the world→pixel map of a chart panel, the robot's
//! stick figure, terrain and DRME ellipses.

use crate::dynamics::contact::Contact;
use crate::dynamics::kinematics::forward_kinematics;
use crate::dynamics::Data;
use crate::error::{Error, Result};
use crate::manipulability::drm::DrmWorkspace;
use crate::manipulability::ellipse::Ellipse;
use crate::model::{Model, NONE};
use crate::problem::Problem;
use crate::terrain::TerrainSpec;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Figure size of the PNG figures, px.
pub const FIG: (u32, u32) = (1200, 700);
/// Font sizes, px.
pub const TITLE: u32 = 26;
pub const LABEL: u32 = 20;
pub const TICK: u32 = 17;

/// DRME outline colour (also the tip marker).
pub const ELLIPSE: RGBColor = RGBColor(214, 39, 40);
/// Right-side limbs and the trunk.
pub const BODY_RIGHT: RGBColor = RGBColor(20, 20, 20);
/// Left-side limbs.
pub const BODY_LEFT: RGBColor = RGBColor(130, 130, 150);
/// Terrain fill and edge.
pub const GROUND: RGBColor = RGBColor(205, 180, 140);
pub const GROUND_EDGE: RGBColor = RGBColor(120, 90, 50);
/// Series palette (tab10).
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

static FONTS: std::sync::OnceLock<std::result::Result<(), String>> = std::sync::OnceLock::new();

/// Registers DejaVu Sans (regular and bold) as plotters' "sans-serif" once per process.
pub fn ensure_fonts() -> Result<()> {
    FONTS
        .get_or_init(|| {
            plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
                .map_err(|_| "DejaVu Sans regular is not a valid font".to_string())?;
            plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold())
                .map_err(|_| "DejaVu Sans bold is not a valid font".to_string())
        })
        .clone()
        .map_err(Error::Numerical)
}

/// Maps a plotters drawing error to [`Error::Io`] naming the file.
pub fn derr<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Io {
        file: path.display().to_string(),
        err: std::io::Error::other(e.to_string()),
    }
}

pub fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().into()
}

pub fn bold(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().style(FontStyle::Bold).into()
}

/// A chart panel's mapping from data coordinates to pixels, as plotters draws it: data `x` in `[x.0, x.1]` to
/// pixels `px.0..px.1` (left to right), data `y` in `[y.0, y.1]` to pixels `py.1..py.0` (bottom to top).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelMap {
    pub px: (i32, i32),
    pub py: (i32, i32),
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl PanelMap {
    /// The map of a chart: its plotting area's pixels and its data ranges.
    pub fn of<X, Y>(chart: &ChartContext<'_, BitMapBackend<'_>, Cartesian2d<X, Y>>) -> Self
    where
        X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
        Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    {
        let (rx, ry) = chart.plotting_area().get_pixel_range();
        let (x, y) = (chart.x_range(), chart.y_range());
        PanelMap {
            px: (rx.start, rx.end),
            py: (ry.start, ry.end),
            x: (x.start, x.end),
            y: (y.start, y.end),
        }
    }

    /// Pixel (column, row) of a data point (plotters' own rule: floor of the linear map, y flipped).
    pub fn to_pixel(&self, p: [f64; 2]) -> (i32, i32) {
        let map = |v: f64, (a, b): (f64, f64), (l0, l1): (i32, i32)| {
            l0 + ((l1 - l0) as f64 * (v - a) / (b - a) + 1e-3).floor() as i32
        };
        (map(p[0], self.x, self.px), map(p[1], self.y, (self.py.1, self.py.0)))
    }
}

/// Data ranges `(x, y)` that contain `bbox` (xmin, xmax, ymin, ymax) with equal scale in a `w`×`h` px plotting
/// area (1 m in x is as many pixels as 1 m in z), centred.
pub fn equal_axes(bbox: [f64; 4], w: i32, h: i32) -> ((f64, f64), (f64, f64)) {
    let (dx, dz) = ((bbox[1] - bbox[0]).max(1e-3), (bbox[3] - bbox[2]).max(1e-3));
    let s = (w as f64 / dx).min(h as f64 / dz); // px per m
    let (wx, wz) = (w as f64 / s, h as f64 / s);
    let (cx, cz) = (0.5 * (bbox[0] + bbox[1]), 0.5 * (bbox[2] + bbox[3]));
    ((cx - 0.5 * wx, cx + 0.5 * wx), (cz - 0.5 * wz, cz + 0.5 * wz))
}

/// Pixel size of the plotting area a chart built on `area` with `margin` and label areas would get.
pub fn plot_size(area: &DrawingArea<BitMapBackend<'_>, Shift>, margin: u32, x_label: u32, y_label: u32) -> (i32, i32) {
    let (w, h) = area.dim_in_pixel();
    (
        w as i32 - 2 * margin as i32 - y_label as i32,
        h as i32 - 2 * margin as i32 - x_label as i32,
    )
}

/// The robot's drawable geometry at one configuration.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// Segments (from, to, left side?).
    pub segments: Vec<([f64; 2], [f64; 2], bool)>,
    /// Joint positions.
    pub joints: Vec<[f64; 2]>,
    /// DRMEs at the index-link tips (world m, after the drawing scale), and each link's σ₁ (unscaled).
    pub ellipses: Vec<Ellipse>,
    pub sigma_max: f64,
    /// Index-link tips, world m.
    pub tips: Vec<[f64; 2]>,
    /// DRMSI evaluated for the drawing (NaN if the evaluation failed).
    pub drmsi: f64,
}

impl Figure {
    /// Bounding box [xmin, xmax, zmin, zmax] of segments and ellipses.
    pub fn bbox(&self) -> [f64; 4] {
        let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        let mut add = |p: [f64; 2]| {
            b[0] = b[0].min(p[0]);
            b[1] = b[1].max(p[0]);
            b[2] = b[2].min(p[1]);
            b[3] = b[3].max(p[1]);
        };
        for (a, c, _) in &self.segments {
            add(*a);
            add(*c);
        }
        for e in &self.ellipses {
            for p in e.outline(24) {
                add(p);
            }
        }
        b
    }
}

/// A left limb: a body between the base and the left foot (any naming), or one named like a left limb
/// (`l_…`, `left…`, `…_left…`, or `L` + a capital as in `LShoulder`).
fn is_left(model: &Model, b: usize) -> bool {
    if let Some(f) = model.feet {
        let left = f[1];
        if model.is_ancestor(b, left.toe) && model.actuated[b] {
            return true;
        }
    }
    let n = &model.body_name[b];
    let lower = n.to_lowercase();
    let mut c = n.chars();
    lower.starts_with("l_")
        || lower.starts_with("left")
        || lower.contains("_left")
        || (c.next() == Some('L') && c.next().is_some_and(|x| x.is_ascii_uppercase()))
}

/// Stick figure at `q`: for every real body a segment from its origin (joint) to its tip, from its parent's origin
/// to its origin when the joint is not at the parent's tip, and through its other named points (heel, …).
pub fn stick(model: &Model, q: &[f64]) -> Figure {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q);
    let mut f = Figure::default();
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-9;
    for i in 0..model.nv {
        if !model.real_body[i] {
            continue;
        }
        let left = is_left(model, i);
        let o = data.origin[i];
        let tip = data.body_point(i, model.tip[i]);
        if !close(o, tip) {
            f.segments.push((o, tip, left));
        }
        let p = model.parent[i];
        if p != NONE && model.real_body[p] {
            let ptip = model.tip[p];
            let jo = model.joint_origin[i];
            if (ptip[0] - jo[0]).hypot(ptip[1] - jo[1]) > 1e-9 && !close(data.origin[p], o) {
                f.segments.push((data.origin[p], o, left));
            }
        }
        for pt in model.points.iter().filter(|pt| pt.body == i) {
            let w = data.body_point(i, pt.local);
            if !close(w, tip) && !close(w, o) {
                f.segments.push((o, w, left));
                f.segments.push((w, tip, left));
            }
        }
        f.joints.push(o);
    }
    f
}

/// Stick figure plus the DRMEs of the problem's index links for `contacts`, each ellipse's σ scaled by
/// `scale` (m per unit σ; pass `None` to leave ellipses unscaled, σ in `sigma_max`).
pub fn posture_figure(problem: &Problem, q: &[f64], contacts: &[Contact], scale: Option<f64>) -> Figure {
    let model = &problem.model;
    let mut f = stick(model, q);
    f.drmsi = f64::NAN;
    // A contact state the index cannot use (no support foot, …) draws the figure without ellipses.
    if contacts.is_empty() || model.feet.is_none() {
        return f;
    }
    if let Ok(mut ws) = DrmWorkspace::new(model, &problem.spec.index, contacts, &problem.file) {
        ws.geometry = true;
        if let Ok(d) = ws.evaluate(model, q) {
            f.drmsi = d;
            for l in &ws.links {
                f.sigma_max = f.sigma_max.max(l.sigma[0]);
                f.tips.push(l.tip);
                f.ellipses.push(Ellipse::drme(l, scale.unwrap_or(1.0)));
            }
        }
    }
    f
}

/// Rescales a figure's ellipses (built with scale 1) by `scale`.
pub fn rescale(f: &mut Figure, scale: f64) {
    for e in &mut f.ellipses {
        e.semi_axes = [e.semi_axes[0] * scale, e.semi_axes[1] * scale];
    }
}

/// Drawing scale (m per unit σ) so that the largest semi-axis over `sigma_max` values is `target` m.
pub fn ellipse_scale(sigma_max: impl IntoIterator<Item = f64>, target: f64) -> f64 {
    let m = sigma_max.into_iter().filter(|s| s.is_finite()).fold(0.0, f64::max);
    if m > 0.0 {
        target / m
    } else {
        1.0
    }
}

/// Unit of σ for the legend.
pub fn sigma_unit(problem: &Problem) -> &'static str {
    if problem.spec.index.normalize_torques {
        "m/s² per unit torque"
    } else {
        "m/s² per N·m"
    }
}

/// Points (x, z) in metres.
pub type Polyline = Vec<(f64, f64)>;

/// Terrain outline over [x0, x1] (vertical risers), as a closed polygon down to `z_floor`.
pub fn terrain_polygon(t: &TerrainSpec, x0: f64, x1: f64, z_floor: f64) -> (Polyline, Polyline) {
    let mut surf = vec![(x0, t.height(x0))];
    for e in t.edges() {
        if e > x0 && e < x1 {
            surf.push((e, t.height(e - 1e-9)));
            surf.push((e, t.height(e + 1e-9)));
        }
    }
    surf.push((x1, t.height(x1)));
    let mut poly = surf.clone();
    poly.push((x1, z_floor));
    poly.push((x0, z_floor));
    (surf, poly)
}

/// The x–z charts of the report (f64 axes on a bitmap).
pub type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A chart on `area` whose data ranges contain `bbox` (xmin, xmax, zmin, zmax) at equal scale in x and z
/// ([`equal_axes`] on the plotting area the margin and label areas leave).
pub fn equal_axes_chart<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    bbox: [f64; 4],
    margin: u32,
    x_label: u32,
    y_label: u32,
    path: &Path,
) -> Result<Chart<'a, 'b>> {
    let (pw, ph) = plot_size(area, margin, x_label, y_label);
    let (x, y) = equal_axes(bbox, pw, ph);
    ChartBuilder::on(area)
        .margin(margin)
        .x_label_area_size(x_label)
        .y_label_area_size(y_label)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(derr(path))
}

/// Draws terrain over the chart's x range, filled down to its lower z bound.
pub fn draw_terrain<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, t: &TerrainSpec, path: &Path) -> Result<()> {
    let (x, y) = (chart.x_range(), chart.y_range());
    let (surf, poly) = terrain_polygon(t, x.start, x.end, y.start);
    chart
        .draw_series(std::iter::once(Polygon::new(poly, GROUND.mix(0.6).filled())))
        .map_err(derr(path))?;
    chart
        .draw_series(std::iter::once(PathElement::new(surf, GROUND_EDGE.stroke_width(2))))
        .map_err(derr(path))?
        .label("terrain")
        .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], GROUND.mix(0.6).filled()));
    Ok(())
}

/// Draws the stick figure and its ellipses; `legend` adds legend entries (first panel only).
pub fn draw_figure<'a, 'b: 'a>(
    chart: &mut Chart<'a, 'b>,
    f: &Figure,
    legend: Option<&str>,
    width: u32,
    path: &Path,
) -> Result<()> {
    for left in [true, false] {
        let color = if left { BODY_LEFT } else { BODY_RIGHT };
        let segs: Vec<_> = f.segments.iter().filter(|s| s.2 == left).collect();
        let ann = chart
            .draw_series(
                segs.iter()
                    .map(|(a, b, _)| PathElement::new(vec![(a[0], a[1]), (b[0], b[1])], color.stroke_width(width))),
            )
            .map_err(derr(path))?;
        if legend.is_some() {
            ann.label(if left { "left limbs" } else { "trunk, head, right limbs" })
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(4)));
        }
    }
    chart
        .draw_series(
            f.joints
                .iter()
                .map(|j| Circle::new((j[0], j[1]), width + 1, BODY_RIGHT.filled())),
        )
        .map_err(derr(path))?;
    let ann = chart
        .draw_series(f.ellipses.iter().map(|e| {
            let pts: Vec<(f64, f64)> = e.outline(72).into_iter().map(|p| (p[0], p[1])).collect();
            PathElement::new(pts, ELLIPSE.stroke_width(width.max(2)))
        }))
        .map_err(derr(path))?;
    if let Some(l) = legend {
        ann.label(l.to_string())
            .legend(|(x, y)| EmptyElement::at((x + 10, y)) + Circle::new((0, 0), 6, ELLIPSE.stroke_width(2)));
    }
    chart
        .draw_series(
            f.tips
                .iter()
                .map(|p| Circle::new((p[0], p[1]), width + 2, ELLIPSE.filled())),
        )
        .map_err(derr(path))?;
    Ok(())
}

/// A legend strip for stick-figure drawings: terrain, left limbs, trunk and right limbs, tip marker + DRME.
pub fn legend_row(area: &DrawingArea<BitMapBackend<'_>, Shift>, drme: &str, path: &Path) -> Result<()> {
    let (_, h) = area.dim_in_pixel();
    let y = h as i32 / 2;
    let f = font(TICK);
    let mut x = 20;
    let text = |x: &mut i32, s: &str| -> Result<()> {
        area.draw(&Text::new(s.to_string(), (*x, y - 9), f.clone()))
            .map_err(derr(path))?;
        let (w, _) = area.estimate_text_size(s, &f).map_err(derr(path))?;
        *x += w as i32 + 28;
        Ok(())
    };
    area.draw(&Rectangle::new([(x, y - 7), (x + 24, y + 7)], GROUND.mix(0.6).filled()))
        .map_err(derr(path))?;
    x += 30;
    text(&mut x, "terrain")?;
    area.draw(&PathElement::new(vec![(x, y), (x + 24, y)], BODY_LEFT.stroke_width(4)))
        .map_err(derr(path))?;
    x += 30;
    text(&mut x, "left limbs")?;
    area.draw(&PathElement::new(vec![(x, y), (x + 24, y)], BODY_RIGHT.stroke_width(4)))
        .map_err(derr(path))?;
    x += 30;
    text(&mut x, "trunk, head, right limbs")?;
    area.draw(&Circle::new((x + 12, y), 10, ELLIPSE.stroke_width(2)))
        .map_err(derr(path))?;
    area.draw(&Circle::new((x + 12, y), 4, ELLIPSE.filled()))
        .map_err(derr(path))?;
    x += 30;
    text(&mut x, drme)?;
    Ok(())
}

/// Formats a value for titles and tables: integers up to 1e7, else 4 significant digits.
pub fn full(v: f64) -> String {
    if !v.is_finite() {
        "n/a".into()
    } else if v.is_finite() && v.abs() >= 100.0 && v.abs() < 1e7 {
        format!("{v:.0}")
    } else if v.is_finite() && v.abs() >= 1e-3 && v.abs() < 100.0 {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}

/// Formats a number compactly for axis labels (1.2e5, 340, 0.05).
pub fn short(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        // Up to four significant digits, trailing zeros dropped: 3.4e5, 3.35e5 (ticks on a narrow range differ).
        let s = format!("{v:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        if e == "0" {
            m.to_string()
        } else {
            format!("{m}e{e}")
        }
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}
