//! What `drmsi_time.png` (Fig. 10) and `drmsi_rises.png` (Fig. 12) draw, decided from the walks before any
//! pixel: the panels, their titles and time spans, every curve's colour, stroke and width (coinciding curves
//! stacked and annotated), the legend built from the curves actually plotted, the bars and their axis from zero,
//! and the degraded walks' marks. The drawing code only executes a plan; the tests read it.

use super::draw;
use super::truth::{self, LegendEntry, Stroke};
use super::WalkSeries;

/// The paper's Fig. 10 window, s.
pub const WINDOW: (f64, f64) = (2.5, 3.5);
/// Most window panels (gain sets) and rise panels drawn.
pub const MAX_PANELS: usize = 4;

/// One curve as it is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawn {
    /// Index of the walk in the figure's input.
    pub walk: usize,
    /// Line colour, RGB.
    pub colour: (u8, u8, u8),
    /// Dashed (a nominal walk) or solid.
    pub dashed: bool,
    /// Line width, px.
    pub width: u32,
}

/// One DRMSI-vs-time panel as it is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct PanelPlan {
    /// The panel title (annotations of coinciding curves included).
    pub title: String,
    /// Time span, s.
    pub span: (f64, f64),
    /// Curves in drawing order.
    pub curves: Vec<Drawn>,
    /// Annotations of coinciding curves (also in the title).
    pub notes: Vec<String>,
}

/// One bar of Fig. 12's mean panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Bar {
    /// Axis label under the bar (`δh 0.04 m`).
    pub label: String,
    /// Bar height: the walk's mean DRMSI over all its samples.
    pub value: f64,
    /// The mean over its samples in surface contact (the contact state the paper compares), drawn beside it.
    pub surface: f64,
    /// Its numerical noise (0 if unknown).
    pub noise: f64,
    /// Why the walk is degraded, if it is (`DEGRADED (6/8 steps)`); the bar is drawn hatched-pale and labelled.
    pub degraded: Option<String>,
}

/// Everything a DRMSI figure draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Figure title.
    pub title: String,
    /// Panels in drawing order.
    pub panels: Vec<PanelPlan>,
    /// Legend entries, from the curves plotted.
    pub legend: Vec<LegendEntry>,
    /// Lines under the legend: degraded walks.
    pub warnings: Vec<String>,
    /// One y range for every window panel (Fig. 10) or rise panel (Fig. 12): they compare.
    pub shared_y: bool,
    /// Bars (Fig. 12 only).
    pub bars: Vec<Bar>,
    /// The bars' y axis, from zero.
    pub bar_axis: (f64, f64),
}

fn rgb(c: plotters::style::RGBColor) -> (u8, u8, u8) {
    (c.0, c.1, c.2)
}

/// Gain sets in first-seen order.
pub fn gains(walks: &[WalkSeries]) -> Vec<[f64; 3]> {
    let mut g: Vec<[f64; 3]> = Vec::new();
    for w in walks {
        if !g.contains(&w.gain) {
            g.push(w.gain);
        }
    }
    g
}

/// Time span of the finite sample times of `walks`.
pub fn t_range<'a>(walks: impl IntoIterator<Item = &'a WalkSeries>) -> (f64, f64) {
    let (a, b) = walks
        .into_iter()
        .flat_map(|w| w.t.iter().copied().filter(|t| t.is_finite()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| (a.min(t), b.max(t)));
    if a.is_finite() && b > a {
        (a, b)
    } else {
        (0.0, 1.0)
    }
}

/// The DRMSI samples of `w` in `[t0, t1]` (non-finite kept, so series of one time grid stay aligned).
fn in_window(w: &WalkSeries, (t0, t1): (f64, f64)) -> Vec<f64> {
    w.t.iter()
        .zip(&w.drmsi)
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .map(|(_, d)| *d)
        .collect()
}

/// Mean of the finite DRMSI samples of `w` in `[t0, t1]`; with `surface`, only those in surface contact.
pub fn window_mean(w: &WalkSeries, (t0, t1): (f64, f64), surface: bool) -> Option<f64> {
    let v: Vec<f64> = (0..w.t.len().min(w.drmsi.len()))
        .filter(|&i| w.t[i] >= t0 && w.t[i] <= t1 && w.drmsi[i].is_finite())
        .filter(|&i| !surface || w.surface_contact.get(i).copied().unwrap_or(false))
        .map(|i| w.drmsi[i])
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Styles the curves `ks` of `walks` over `span`: widths from the coinciding groups, and their annotations.
fn styled(
    walks: &[WalkSeries],
    ks: &[usize],
    span: (f64, f64),
    colour: &dyn Fn(usize) -> (u8, u8, u8),
) -> (Vec<Drawn>, Vec<String>) {
    let series: Vec<Vec<f64>> = ks.iter().map(|&k| in_window(&walks[k], span)).collect();
    let refs: Vec<&[f64]> = series.iter().map(|s| s.as_slice()).collect();
    let groups = truth::visually_coinciding(&refs);
    let widths = truth::widths(ks.len(), &groups);
    let notes = groups
        .iter()
        .map(|g| {
            let members: Vec<&WalkSeries> = g.iter().map(|&i| &walks[ks[i]]).collect();
            let same_posture = members.iter().all(|w| w.posture == members[0].posture);
            let what = if same_posture {
                format!("{} walks of different gain sets", members[0].posture)
            } else {
                "walks".into()
            };
            let max = truth::group_spread(&refs, g, truth::rel_diff);
            truth::closeness_note(g.len(), &what, max, truth::group_spread(&refs, g, truth::typical_diff))
        })
        .collect();
    let drawn = ks
        .iter()
        .zip(widths)
        .map(|(&k, width)| Drawn {
            walk: k,
            colour: colour(k),
            dashed: walks[k].posture != "optimal",
            width,
        })
        .collect();
    (drawn, notes)
}

fn with_notes(title: String, notes: &[String]) -> String {
    if notes.is_empty() {
        title
    } else {
        format!("{title}\n{}", notes.join("\n"))
    }
}

/// The legend of a figure from the curves its panels draw: one entry per gain set plotted (its colour, at the
/// widest width it is drawn with), then one per posture plotted (nominal dashed, optimal solid).
fn legend(walks: &[WalkSeries], panels: &[PanelPlan]) -> Vec<LegendEntry> {
    let drawn: Vec<&Drawn> = panels.iter().flat_map(|p| &p.curves).collect();
    let mut out: Vec<LegendEntry> = Vec::new();
    for g in gains(walks) {
        let of: Vec<&&Drawn> = drawn.iter().filter(|d| walks[d.walk].gain == g).collect();
        if let Some(first) = of.first() {
            out.push(LegendEntry {
                colour: first.colour,
                stroke: Stroke::Solid,
                width: of.iter().map(|d| d.width).max().unwrap_or(truth::WIDTH),
                text: truth::gain_name(g),
            });
        }
    }
    for (posture, stroke) in [("nominal", Stroke::Dashed), ("optimal", Stroke::Solid)] {
        let plotted = drawn
            .iter()
            .any(|d| (walks[d.walk].posture == "optimal") == (posture == "optimal"));
        if plotted {
            out.push(LegendEntry {
                colour: (110, 110, 110),
                stroke,
                width: truth::WIDTH,
                text: format!("{posture} posture"),
            });
        }
    }
    out
}

/// The degraded walks' warning lines.
fn warnings(walks: &[WalkSeries], ks: impl Iterator<Item = usize>) -> Vec<String> {
    ks.filter_map(|k| truth::degraded_mark(walks[k].health.as_ref()).map(|m| format!("{}: {m}", walks[k].label)))
        .collect()
}

/// The window Fig. 10 zooms into: the paper's where the walks cover it, else the walks' middle second.
pub fn window_of(span: (f64, f64)) -> (f64, f64) {
    if span.0 <= WINDOW.0 && span.1 >= WINDOW.1 {
        WINDOW
    } else {
        let m = 0.5 * (span.0 + span.1);
        ((m - 0.5).max(span.0), (m + 0.5).min(span.1))
    }
}

/// The plan of `drmsi_time.png`: the whole walk with every walk, then one window panel per gain set (nominal
/// and optimal, the surface-contact means in the title), all window panels on one y range.
pub fn time_plan(walks: &[WalkSeries]) -> Plan {
    let plotted: Vec<usize> = (0..walks.len()).filter(|&k| !walks[k].drmsi.is_empty()).collect();
    let gs = gains(walks);
    let colour = |k: usize| {
        let idx = gs.iter().position(|g| *g == walks[k].gain).unwrap_or(0);
        rgb(draw::PALETTE[idx % draw::PALETTE.len()])
    };
    let span = t_range(plotted.iter().map(|&k| &walks[k]));
    let window = window_of(span);
    let (curves, notes) = styled(walks, &plotted, span, &colour);
    let whole = format!(
        "whole walk; below, the {}–{} s window per gain set",
        truth::num(window.0),
        truth::num(window.1)
    );
    let mut panels = vec![PanelPlan {
        title: with_notes(whole, &notes),
        span,
        curves,
        notes,
    }];
    for g in gs.iter().take(MAX_PANELS) {
        let ks: Vec<usize> = plotted.iter().copied().filter(|&k| walks[k].gain == *g).collect();
        let means: Vec<String> = ks
            .iter()
            .map(|&k| {
                let known = walks[k].window_surface_mean.filter(|_| window == WINDOW);
                let m = known
                    .or_else(|| window_mean(&walks[k], window, true))
                    .map(draw::full)
                    .unwrap_or("n/a".into());
                format!("{} {m}", walks[k].posture)
            })
            .collect();
        let (curves, notes) = styled(walks, &ks, window, &colour);
        let title = format!("{}\nsurface-contact mean: {}", truth::gain_name(*g), means.join(", "));
        panels.push(PanelPlan {
            title: with_notes(title, &notes),
            span: window,
            curves,
            notes,
        });
    }
    let legend = legend(walks, &panels);
    Plan {
        title: format!(
            "DRMSI during walking: {}",
            truth::postures_title(&plotted.iter().map(|&k| walks[k].posture.as_str()).collect::<Vec<_>>())
                .to_lowercase()
        ),
        warnings: warnings(walks, plotted.iter().copied()),
        panels,
        legend,
        shared_y: true,
        bars: Vec::new(),
        bar_axis: (0.0, 1.0),
    }
}

/// The plan of `drmsi_rises.png`: one panel per walk on a shared axis (degraded walks marked in their title),
/// and the bars of the walks' mean DRMSI on an axis from zero.
pub fn rises_plan(rises: &[WalkSeries]) -> Plan {
    let plotted: Vec<usize> = (0..rises.len())
        .filter(|&k| !rises[k].drmsi.is_empty())
        .take(MAX_PANELS + 2)
        .collect();
    let colour = |k: usize| rgb(draw::PALETTE[k % draw::PALETTE.len()]);
    let span = t_range(plotted.iter().map(|&k| &rises[k]));
    let panels: Vec<PanelPlan> = plotted
        .iter()
        .map(|&k| {
            let w = &rises[k];
            let title = match truth::degraded_mark(w.health.as_ref()) {
                Some(m) => format!("{} — {m}", w.label),
                None => w.label.clone(),
            };
            PanelPlan {
                title,
                span,
                curves: vec![Drawn {
                    walk: k,
                    colour: colour(k),
                    dashed: w.posture != "optimal",
                    width: truth::WIDTH,
                }],
                notes: Vec::new(),
            }
        })
        .collect();
    let bars: Vec<Bar> = plotted
        .iter()
        .map(|&k| {
            let w = &rises[k];
            Bar {
                label: format!("δh {} m", truth::num(w.rise)),
                value: w.mean_drmsi().unwrap_or(f64::NAN),
                surface: window_mean(w, (f64::NEG_INFINITY, f64::INFINITY), true).unwrap_or(f64::NAN),
                noise: w.drmsi_noise.unwrap_or(0.0).abs(),
                degraded: truth::degraded_mark(w.health.as_ref()),
            }
        })
        .collect();
    let tops: Vec<f64> = bars.iter().flat_map(|b| [b.value + b.noise, b.surface]).collect();
    Plan {
        title: format!(
            "DRMSI during walking over ladders of different rise: {}",
            truth::postures_title(&plotted.iter().map(|&k| rises[k].posture.as_str()).collect::<Vec<_>>())
                .to_lowercase()
        ),
        legend: vec![
            LegendEntry {
                colour: (110, 110, 110),
                stroke: Stroke::Solid,
                width: 10,
                text: "bar: mean in surface contact".into(),
            },
            LegendEntry {
                colour: (200, 200, 200),
                stroke: Stroke::Solid,
                width: 10,
                text: "pale bar: whole-walk mean".into(),
            },
        ],
        warnings: warnings(rises, plotted.iter().copied()),
        panels,
        shared_y: true,
        bar_axis: truth::bar_axis(&tops),
        bars,
    }
}
