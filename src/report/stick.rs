//! The robot's stick figure with its DRMEs: geometry from forward kinematics and the DRM evaluation, the
//! drawing on a chart, and the legend strip with the DRME scale bar.

use super::draw::{derr, font, short, Area, Chart, BODY_LEFT, BODY_RIGHT, ELLIPSE, FROZEN, GROUND, TICK};
use super::ReportProblem;
use crate::dynamics::contact::Contact;
use crate::dynamics::kinematics::forward_kinematics;
use crate::dynamics::Data;
use crate::error::Result;
use crate::manipulability::ellipse::Ellipse;
use crate::manipulability::IndexSettings;
use crate::model::{Model, NONE};
use plotters::prelude::*;
use std::path::Path;

/// The robot's drawable geometry at one configuration.
#[derive(Clone, Debug, Default)]
pub struct Figure {
    /// Segments (from, to, left side?).
    pub segments: Vec<([f64; 2], [f64; 2], bool)>,
    /// Body of each segment (model index).
    pub segment_body: Vec<usize>,
    /// Segments of bodies whose joint the problem freezes (arms by default), drawn pale and behind the rest.
    pub frozen: Vec<([f64; 2], [f64; 2])>,
    /// Joint positions.
    pub joints: Vec<[f64; 2]>,
    /// DRMEs at the index-link tips (world m, after the drawing scale).
    pub ellipses: Vec<Ellipse>,
    /// Largest unscaled σ₁ over the links (σ's unit, see [`sigma_unit`]).
    pub sigma_max: f64,
    /// Unscaled σ₁ of each ellipse.
    pub sigma1: Vec<f64>,
    /// The power-of-ten magnification each ellipse is drawn with (1 unless the linear scale would draw it too
    /// small to see; the figure labels every magnified ellipse "×10ᵏ").
    pub magnify: Vec<f64>,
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
        for (a, c) in &self.frozen {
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
        f.segment_body.resize(f.segments.len(), i);
    }
    f
}

/// Moves the segments of the problem's frozen joints' bodies into [`Figure::frozen`].
fn split_frozen(problem: &ReportProblem, f: &mut Figure) {
    let model = problem.model;
    let frozen = &problem.frozen_joints;
    let is_frozen = |b: usize| frozen.iter().any(|n| *n == model.joint_name[b]);
    let (mut keep, mut body) = (Vec::new(), Vec::new());
    for (s, &b) in f.segments.iter().zip(&f.segment_body) {
        if is_frozen(b) {
            f.frozen.push((s.0, s.1));
        } else {
            keep.push(*s);
            body.push(b);
        }
    }
    (f.segments, f.segment_body) = (keep, body);
}

/// Stick figure plus the DRMEs of the problem's index links for `contacts`, each ellipse's σ scaled by
/// `scale` (m per unit σ; pass `None` to leave ellipses unscaled, σ in `sigma_max`).
pub fn posture_figure(problem: &ReportProblem, q: &[f64], contacts: &[Contact], scale: Option<f64>) -> Figure {
    let model = problem.model;
    let mut f = stick(model, q);
    split_frozen(problem, &mut f);
    f.drmsi = f64::NAN;
    // A contact state the index cannot use (no support foot, …) draws the figure without ellipses.
    if contacts.is_empty() || model.feet.is_none() {
        return f;
    }
    let mut cache = problem.drm.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(ws) = cache.get_mut(model, contacts, problem.file) {
        ws.geometry = true;
        if let Ok(d) = ws.evaluate(model, q) {
            f.drmsi = d;
            for l in &ws.links {
                let s1 = if l.rank == 0 { 0.0 } else { l.sigma[0] };
                f.sigma_max = f.sigma_max.max(s1);
                f.sigma1.push(s1);
                f.magnify.push(1.0);
                f.tips.push(l.tip);
                let mut e = Ellipse::drme(l, scale.unwrap_or(1.0));
                // Rank 0 (the head, fully taken by the prior task): σ is round-off, drawn as the tip marker only.
                if l.rank == 0 {
                    e.semi_axes = [0.0, 0.0];
                }
                f.ellipses.push(e);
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

/// Smallest drawn major axis, px: an ellipse the linear scale would draw smaller is magnified by a power of ten.
pub const MIN_MAJOR_PX: f64 = 24.0;

/// Magnifies (by 10ᵏ, k ≥ 1) every ellipse of `f` (already scaled) whose major axis would be drawn under
/// [`MIN_MAJOR_PX`] at `px_per_m`; rank-0 ellipses (σ₁ = 0) stay a tip marker.
pub fn magnify_small(f: &mut Figure, px_per_m: f64) {
    for (e, m) in f.ellipses.iter_mut().zip(&mut f.magnify) {
        let major = 2.0 * e.semi_axes[0] * px_per_m;
        if major > 0.0 && major.is_finite() && major < MIN_MAJOR_PX {
            let k = (MIN_MAJOR_PX / major).log10().ceil().max(1.0);
            *m = 10f64.powf(k);
            e.semi_axes = [e.semi_axes[0] * *m, e.semi_axes[1] * *m];
        }
    }
}

/// Height of the body drawn (segments only, frozen included), m.
pub fn body_height(f: &Figure) -> f64 {
    let ends = f.segments.iter().map(|s| (s.0, s.1)).chain(f.frozen.iter().copied());
    let (lo, hi) = ends
        .flat_map(|(a, b)| [a[1], b[1]])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if hi > lo {
        hi - lo
    } else {
        1.0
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

/// Unit of σ for the legend: m/s² per N·m, or per unit torque when the index normalises the torques.
pub fn sigma_unit(index: &IndexSettings) -> &'static str {
    if index.normalize_torques {
        "m/s² per unit torque"
    } else {
        "m/s² per N·m"
    }
}

/// Draws the stick figure and its ellipses; `legend` adds legend entries (first panel only).
pub fn draw_figure<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    f: &Figure,
    legend: Option<&str>,
    width: u32,
    path: &Path,
) -> Result<()> {
    chart
        .draw_series(
            f.frozen
                .iter()
                .map(|(a, b)| PathElement::new(vec![(a[0], a[1]), (b[0], b[1])], FROZEN.stroke_width(width))),
        )
        .map_err(derr(path))?;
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
    // Outlines clipped to the chart's ranges: a magnified ellipse near the edge must not draw over the axes.
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let inside = |p: &[f64; 2]| xr.contains(&p[0]) && yr.contains(&p[1]);
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    for e in &f.ellipses {
        let mut run = Vec::new();
        for p in e.outline(144) {
            if inside(&p) {
                run.push((p[0], p[1]));
            } else if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
        }
        runs.push(run);
    }
    let ann = chart
        .draw_series(
            runs.into_iter()
                .filter(|r| r.len() > 1)
                .map(|r| PathElement::new(r, ELLIPSE.stroke_width(2))),
        )
        .map_err(derr(path))?;
    if let Some(l) = legend {
        ann.label(l.to_string())
            .legend(|(x, y)| EmptyElement::at((x + 10, y)) + Circle::new((0, 0), 6, ELLIPSE.stroke_width(2)));
    }
    chart
        .draw_series(
            f.tips
                .iter()
                .map(|p| Circle::new((p[0], p[1]), width + 1, ELLIPSE.filled())),
        )
        .map_err(derr(path))?;
    // Magnified ellipses say so next to their outline.
    let tag = font(TICK - 3).color(&ELLIPSE);
    chart
        .draw_series(
            f.ellipses
                .iter()
                .zip(&f.magnify)
                .filter(|(_, m)| **m > 1.0)
                .map(|(e, m)| {
                    EmptyElement::at((e.centre[0], e.centre[1]))
                        + Text::new(format!("×{}", short(*m)), (8, -6 - TICK as i32), tag.clone())
                }),
        )
        .map_err(derr(path))?;
    Ok(())
}

/// A round σ (1, 2 or 5 × 10ᵏ) whose scale bar is 50–125 px long at `px_per_sigma`.
pub fn scale_bar(px_per_sigma: f64) -> f64 {
    let raw = 100.0 / px_per_sigma;
    let e = raw.log10().floor();
    let m = raw / 10f64.powf(e);
    let m = if m < 1.6 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    m * 10f64.powf(e)
}

/// A legend strip for stick-figure drawings: terrain, limbs, frozen links, and the DRME scale bar (σ of a bar
/// `px_per_sigma` px per unit σ long, in `unit`).
pub fn legend_row<DB: DrawingBackend>(area: &Area<DB>, px_per_sigma: f64, unit: &str, path: &Path) -> Result<()> {
    let (_, h) = area.dim_in_pixel();
    let y = h as i32 / 2;
    let f = font(TICK);
    let mut x = 16;
    let text = |x: &mut i32, s: &str| -> Result<()> {
        area.draw(&Text::new(s.to_string(), (*x, y - 9), f.clone()))
            .map_err(derr(path))?;
        let (w, _) = area.estimate_text_size(s, &f).map_err(derr(path))?;
        *x += w as i32 + 22;
        Ok(())
    };
    area.draw(&Rectangle::new([(x, y - 7), (x + 24, y + 7)], GROUND.mix(0.6).filled()))
        .map_err(derr(path))?;
    x += 30;
    text(&mut x, "terrain")?;
    for (c, name) in [
        (BODY_LEFT, "left limbs"),
        (BODY_RIGHT, "trunk, right limbs"),
        (FROZEN, "frozen joints"),
    ] {
        area.draw(&PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(4)))
            .map_err(derr(path))?;
        x += 30;
        text(&mut x, name)?;
    }
    area.draw(&Circle::new((x + 12, y), 10, ELLIPSE.stroke_width(2)))
        .map_err(derr(path))?;
    area.draw(&Circle::new((x + 12, y), 4, ELLIPSE.filled()))
        .map_err(derr(path))?;
    x += 30;
    text(&mut x, "DRME")?;
    if px_per_sigma.is_finite() && px_per_sigma > 0.0 {
        let sigma = scale_bar(px_per_sigma);
        let len = (sigma * px_per_sigma).round() as i32;
        x -= 10;
        area.draw(&PathElement::new(vec![(x, y), (x + len, y)], ELLIPSE.stroke_width(3)))
            .map_err(derr(path))?;
        for end in [x, x + len] {
            area.draw(&PathElement::new(
                vec![(end, y - 6), (end, y + 6)],
                ELLIPSE.stroke_width(2),
            ))
            .map_err(derr(path))?;
        }
        x += len + 8;
        text(
            &mut x,
            &format!("= semi-axis σ {} {unit}; ×10ᵏ: magnified", short(sigma)),
        )?;
    }
    Ok(())
}
