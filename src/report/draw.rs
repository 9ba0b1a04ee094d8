//! Shared drawing pieces: font registration, error mapping, the world→pixel map of a chart panel, terrain and
//! DRME ellipses (the robot's stick figure is [`super::stick`]).

use crate::error::{Error, Result};
use crate::terrain::TerrainSpec;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Figure size of the PNG figures, px.
pub const FIG: (u32, u32) = (1200, 700);
/// Title font size, px.
pub const TITLE: u32 = 26;
/// Axis-label font size, px.
pub const LABEL: u32 = 20;
/// Tick-label font size, px.
pub const TICK: u32 = 17;

/// DRME outline colour (also the tip marker).
pub const ELLIPSE: RGBColor = RGBColor(214, 39, 40);
/// Right-side limbs and the trunk.
pub const BODY_RIGHT: RGBColor = RGBColor(20, 20, 20);
/// Left-side limbs.
pub const BODY_LEFT: RGBColor = RGBColor(130, 130, 150);
/// Segments of frozen joints' bodies (drawn behind).
pub const FROZEN: RGBColor = RGBColor(200, 200, 210);
/// Terrain fill.
pub const GROUND: RGBColor = RGBColor(205, 180, 140);
/// Terrain edge.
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

/// A drawing area on any backend.
pub type Area<DB> = DrawingArea<DB, Shift>;

/// One figure's drawing code, run once on the PNG backend and once on the SVG backend by [`png_and_svg`].
pub trait Drawing {
    /// What the drawing reports back (pixel maps for tests and captions).
    type Layout;
    /// Draws the figure on `root`; `file` names the output in errors.
    fn draw<DB: DrawingBackend>(&self, root: &Area<DB>, file: &Path) -> Result<Self::Layout>;
}

/// The SVG twin of a PNG figure: same name, `.svg`.
pub fn svg_path(png: &Path) -> std::path::PathBuf {
    png.with_extension("svg")
}

/// Draws `d` into `png` and into its SVG twin ([`svg_path`]) at `size` px; returns the PNG's layout.
pub fn png_and_svg<D: Drawing>(png: &Path, size: (u32, u32), d: &D) -> Result<D::Layout> {
    ensure_fonts()?;
    let layout = {
        let root = BitMapBackend::new(png, size).into_drawing_area();
        root.fill(&WHITE).map_err(derr(png))?;
        let l = d.draw(&root, png)?;
        root.present().map_err(derr(png))?;
        l
    };
    let svg = svg_path(png);
    let root = SVGBackend::new(&svg, size).into_drawing_area();
    root.fill(&WHITE).map_err(derr(&svg))?;
    d.draw(&root, &svg)?;
    root.present().map_err(derr(&svg))?;
    Ok(layout)
}

/// A polyline as plotters elements for backend `DB`, with consecutive points on the same pixel of `chart`
/// dropped. The bitmap backend joins a thick polyline with unbounded miters, so a sharp spike would shoot far
/// past its data (over the axes and titles); there each segment is its own element (no joins). SVG viewers
/// limit miters themselves, so the SVG keeps one element.
pub fn polyline<'a, DB: DrawingBackend + 'a>(
    chart: &Chart<'a, DB>,
    pts: &[(f64, f64)],
    style: ShapeStyle,
) -> Vec<PathElement<(f64, f64)>> {
    let mut kept: Vec<(f64, f64)> = Vec::with_capacity(pts.len());
    let mut last = None;
    for p in pts {
        let px = chart.backend_coord(p);
        if last != Some(px) {
            kept.push(*p);
            last = Some(px);
        }
    }
    if std::any::type_name::<DB>().contains("BitMapBackend") {
        kept.windows(2)
            .map(|w| PathElement::new(vec![w[0], w[1]], style))
            .collect()
    } else {
        vec![PathElement::new(kept, style)]
    }
}

/// Maps a plotters drawing error to [`Error::Io`] naming the file, with the operating system's message when the
/// error wraps one (plotters prints its backend errors as `ImageError(IoError(Custom { … }))`).
pub fn derr<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> Error + '_ {
    move |e| Error::Io {
        file: path.display().to_string(),
        err: std::io::Error::other(os_message(&e.to_string())),
    }
}

/// The innermost `message: "…"` or `error: "…"` of a debug-printed I/O error (e.g. "No space left on device"),
/// else the text itself.
pub fn os_message(text: &str) -> String {
    for key in ["message: \"", "error: \""] {
        if let Some(i) = text.rfind(key) {
            let rest = &text[i + key.len()..];
            if let Some(j) = rest.find('"') {
                return rest[..j].to_string();
            }
        }
    }
    text.to_string()
}

/// DejaVu Sans at `size` px.
pub fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().into()
}

/// DejaVu Sans Bold at `size` px.
pub fn bold(size: u32) -> TextStyle<'static> {
    ("sans-serif", size).into_font().style(FontStyle::Bold).into()
}

/// A chart panel's mapping from data coordinates to pixels, as plotters draws it: data `x` in `[x.0, x.1]` to
/// pixels `px.0..px.1` (left to right), data `y` in `[y.0, y.1]` to pixels `py.1..py.0` (bottom to top).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelMap {
    /// Pixel columns of the plotting area, left and right.
    pub px: (i32, i32),
    /// Pixel rows of the plotting area, top and bottom.
    pub py: (i32, i32),
    /// Data range along x, in the panel's unit (s or m).
    pub x: (f64, f64),
    /// Data range along y, in the panel's unit.
    pub y: (f64, f64),
}

impl PanelMap {
    /// The map of a chart: its plotting area's pixels and its data ranges.
    pub fn of<DB: DrawingBackend, X, Y>(chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>) -> Self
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
pub fn plot_size<DB: DrawingBackend>(area: &Area<DB>, margin: u32, x_label: u32, y_label: u32) -> (i32, i32) {
    let (w, h) = area.dim_in_pixel();
    (
        w as i32 - 2 * margin as i32 - y_label as i32,
        h as i32 - 2 * margin as i32 - x_label as i32,
    )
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

/// The f64 × f64 charts of the report, on any backend (PNG or SVG).
pub type Chart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

/// A chart on `area` whose data ranges contain `bbox` (xmin, xmax, zmin, zmax) at equal scale in x and z
/// ([`equal_axes`] on the plotting area the margin and label areas leave).
pub fn equal_axes_chart<'a, DB: DrawingBackend>(
    area: &'a Area<DB>,
    bbox: [f64; 4],
    margin: u32,
    x_label: u32,
    y_label: u32,
    path: &Path,
) -> Result<Chart<'a, DB>> {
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
pub fn draw_terrain<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    t: &TerrainSpec,
    path: &Path,
) -> Result<()> {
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
