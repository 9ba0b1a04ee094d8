//! What a figure may claim, decided before anything is drawn (and tested without looking at pixels): which
//! plotted series coincide and in which styles they are drawn so that each stays visible, the annotation that says
//! so, legends and titles built from the series actually plotted, bar axes from zero, which walks are degraded and
//! why, and the names and numbers a reader sees (`K_p = diag[20, 290, 1050] N/m`, never `kp_20_290_1050` or
//! `-0.000`).

/// Relative difference below which two plotted series are said to coincide (0.01 %).
pub const COINCIDE: f64 = 1e-4;

/// Line widths, px, of the members of a group of coinciding curves, in drawing order: the first is drawn widest,
/// each later one narrower on top of it, so that every colour shows as a band of the stack.
pub const STACK_WIDTHS: [u32; 4] = [9, 6, 3, 1];

/// Line width, px, of a curve that coincides with no other.
pub const WIDTH: u32 = 2;

/// The human-readable name of a visual-lifting gain set: `K_p = diag[20, 290, 1050] N/m`.
pub fn gain_name(g: [f64; 3]) -> String {
    format!("K_p = diag[{}, {}, {}] N/m", num(g[0]), num(g[1]), num(g[2]))
}

/// The same gain without the `K_p =` and the unit, for a crowded legend: `diag[20, 290, 1050]`.
pub fn gain_short(g: [f64; 3]) -> String {
    format!("diag[{}, {}, {}]", num(g[0]), num(g[1]), num(g[2]))
}

/// A number as a reader wants it: at most 6 significant digits, trailing zeros dropped, no negative zero
/// (`-0.000000000` and `-1e-20` are `0`), scientific only outside [1e-4, 1e6).
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    if a < 1e-12 {
        return "0".into();
    }
    let s = if (1e-4..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).clamp(0, 12) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.5e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{e}")
    };
    if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        "0".into()
    } else {
        s
    }
}

/// `v` with `prec` decimals (and a sign when `sign`), never a signed zero: `-0.0000` and `+0.0000` are `0.0000`.
pub fn fixed(v: f64, prec: usize, sign: bool) -> String {
    let s = if sign {
        format!("{v:+.prec$}")
    } else {
        format!("{v:.prec$}")
    };
    let digits = s.trim_start_matches(['-', '+']);
    if digits.chars().all(|c| c == '0' || c == '.') {
        digits.to_string()
    } else {
        s
    }
}

/// Largest relative difference of two series over their common samples: max |a − b| / max(|a|, |b|) over the
/// samples where both are finite (∞ if they share no finite sample or differ in length).
pub fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let (mut diff, mut scale, mut any) = (0.0f64, 0.0f64, false);
    for (x, y) in a.iter().zip(b) {
        if x.is_finite() && y.is_finite() {
            diff = diff.max((x - y).abs());
            scale = scale.max(x.abs()).max(y.abs());
            any = true;
        } else if x.is_finite() != y.is_finite() {
            return f64::INFINITY;
        }
    }
    match (any, scale > 0.0) {
        (false, _) => f64::INFINITY,
        (true, false) => 0.0,
        (true, true) => diff / scale,
    }
}

/// Relative difference a reader cannot see on a panel (3 %: about 2 px of the log axes these figures use,
/// one line width), at [`SHARE`] of the samples: curves this close hide each other.
pub const VISUAL: f64 = 0.03;
/// Share of the samples at which curves must be within [`VISUAL`] to hide each other.
pub const SHARE: f64 = 0.9;

/// The [`SHARE`]-quantile of the pointwise relative difference |a − b| / max(|a|, |b|) of two series (a sample
/// where one is finite and the other not counts as ∞; ∞ if they differ in length or share no finite sample).
pub fn typical_diff(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() || y.is_finite())
        .map(|(x, y)| match (x.is_finite() && y.is_finite(), x.abs().max(y.abs())) {
            (false, _) => f64::INFINITY,
            (true, s) if s > 0.0 => (x - y).abs() / s,
            _ => 0.0,
        })
        .collect();
    quantile(d)
}

/// The [`SHARE`]-quantile of `d` (∞ when empty).
fn quantile(mut d: Vec<f64>) -> f64 {
    if d.is_empty() {
        return f64::INFINITY;
    }
    d.sort_by(f64::total_cmp);
    d[((SHARE * d.len() as f64).ceil() as usize).clamp(1, d.len()) - 1]
}

/// Share of a linear axis's span below which two curves hide each other (1 %: 2 px of a 200 px panel).
pub const AXIS_HIDE: f64 = 0.01;

/// The [`SHARE`]-quantile of |a − b| over the samples where both are finite, in their unit (∞ if they differ
/// in length or share no finite sample).
pub fn typical_gap(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    let d = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(|(x, y)| (x - y).abs());
    quantile(d.collect())
}

/// Whether a curve `under` drawn beneath `over` on a linear axis spanning `span` is hidden by it, and if so the
/// legend note that says so: ` (coincides with the optimal: within 1.2 mm at 90 % of the samples)`, `gap` from
/// [`typical_gap`] in `unit`.
pub fn hidden_note(over: &str, gap: f64, span: f64, unit: &str) -> Option<String> {
    (gap <= AXIS_HIDE * span.abs()).then(|| {
        format!(
            " (coincides with the {over}: within {} {unit} at {} % of the samples)",
            num(up2(gap)),
            num(SHARE * 100.0)
        )
    })
}

/// Groups of series that hide each other where drawn: within [`COINCIDE`] everywhere, or within [`VISUAL`] at
/// [`SHARE`] of the samples.
pub fn visually_coinciding(series: &[&[f64]]) -> Vec<Vec<usize>> {
    coinciding_by(series, |a, b| {
        rel_diff(a, b) <= COINCIDE || typical_diff(a, b) <= VISUAL
    })
}

/// Groups of coinciding series (each group ≥ 2 members, indices in input order): series `k` joins the group of
/// the first earlier series it coincides with (relative difference ≤ `tol`).
pub fn coinciding(series: &[&[f64]], tol: f64) -> Vec<Vec<usize>> {
    coinciding_by(series, |a, b| rel_diff(a, b) <= tol)
}

/// Groups of series by `close` (each group ≥ 2 members, indices in input order): series `k` joins the group of
/// the first earlier series it is close to.
pub fn coinciding_by(series: &[&[f64]], close: impl Fn(&[f64], &[f64]) -> bool) -> Vec<Vec<usize>> {
    let mut group_of: Vec<Option<usize>> = vec![None; series.len()];
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for k in 0..series.len() {
        for j in 0..k {
            if close(series[j], series[k]) {
                let g = *group_of[j].get_or_insert_with(|| {
                    groups.push(vec![j]);
                    groups.len() - 1
                });
                groups[g].push(k);
                group_of[k] = Some(g);
                break;
            }
        }
    }
    groups
}

/// Line width of every series: [`WIDTH`], or for the members of a coinciding group their place in
/// [`STACK_WIDTHS`] (widest first).
pub fn widths(n: usize, groups: &[Vec<usize>]) -> Vec<u32> {
    let mut w = vec![WIDTH; n];
    for g in groups {
        for (place, &k) in g.iter().enumerate() {
            w[k] = STACK_WIDTHS[place.min(STACK_WIDTHS.len() - 1)];
        }
    }
    w
}

/// The bound a coincidence is stated with: 0.01 % when within [`COINCIDE`], else the difference rounded up to
/// two significant digits.
pub fn percent_bound(rel: f64) -> String {
    if rel <= COINCIDE {
        return "0.01 %".into();
    }
    format!("{} %", num(up2(rel * 100.0)))
}

/// `v` rounded up to two significant digits (a bound stated as a reader reads it: 0.842381 → 0.85).
pub fn up2(v: f64) -> f64 {
    if !(v.is_finite() && v > 0.0) {
        return v;
    }
    let mag = 10f64.powi(v.log10().floor() as i32 - 1);
    (v / mag).ceil() * mag
}

fn count_word(members: usize) -> String {
    match members {
        2 => "both".to_string(),
        3 => "the three".into(),
        4 => "the four".into(),
        n => format!("all {n}"),
    }
}

/// The annotation of a coinciding group: `the three gain sets coincide within 0.01 %` (`what`: "gain sets",
/// "walks"), with the stacking that keeps them visible.
pub fn coincidence_note(members: usize, what: &str, rel: f64) -> String {
    let count = count_word(members);
    format!(
        "{count} {what} coincide within {} (drawn stacked, widest first)",
        percent_bound(rel)
    )
}

/// The annotation of a group of [`visually_coinciding`] series, from their largest pairwise difference `max`
/// ([`rel_diff`]) and their [`typical_diff`] `typical`: [`coincidence_note`] when `max` ≤ [`COINCIDE`], else
/// `the three walks lie within 1.3 % of each other at 90 % of the samples (at most 54 %; drawn stacked, …)`.
pub fn closeness_note(members: usize, what: &str, max: f64, typical: f64) -> String {
    if max <= COINCIDE {
        return coincidence_note(members, what, max);
    }
    let (t, m) = (percent_bound(typical), percent_bound(max));
    let most = if m == t {
        String::new()
    } else {
        format!("at most {m}; ")
    };
    format!(
        "{} {what} lie within {t} of each other at {} % of the samples ({most}drawn stacked, widest first)",
        count_word(members),
        num(SHARE * 100.0)
    )
}

/// Largest pairwise difference inside a group by `metric` ([`rel_diff`], [`typical_diff`]).
pub fn group_spread(series: &[&[f64]], group: &[usize], metric: impl Fn(&[f64], &[f64]) -> f64) -> f64 {
    let mut m = 0.0f64;
    for (i, &a) in group.iter().enumerate() {
        for &b in &group[i + 1..] {
            m = m.max(metric(series[a], series[b]));
        }
    }
    m
}

/// Line pattern of a legend entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    Solid,
    /// A dashed line.
    Dashed,
}

/// One legend entry: colour (RGB), stroke, width in px and text.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// Line colour, RGB.
    pub colour: (u8, u8, u8),
    /// Line pattern.
    pub stroke: Stroke,
    /// Line width, px.
    pub width: u32,
    /// Legend text.
    pub text: String,
}

/// The posture word of a set of walks as a title says it: "Optimal walks", "Nominal walks", "Nominal and
/// optimal walks" (from the postures actually drawn, in first-seen order).
pub fn postures_title(postures: &[&str]) -> String {
    let mut seen: Vec<&str> = Vec::new();
    for p in postures {
        if !seen.contains(p) {
            seen.push(p);
        }
    }
    let mut s = match seen.as_slice() {
        [] => "Walks".to_string(),
        [one] => format!("{one} walks"),
        many => format!("{} walks", many.join(" and ")),
    };
    if let Some(c) = s.get(..1) {
        s = c.to_uppercase() + &s[1..];
    }
    s
}

/// Bar-chart y range: from zero to 10 % above the highest bar top (value + error), so bar lengths compare.
pub fn bar_axis(tops: &[f64]) -> (f64, f64) {
    let hi = tops.iter().copied().filter(|v| v.is_finite()).fold(0.0f64, f64::max);
    (0.0, if hi > 0.0 { 1.1 * hi } else { 1.0 })
}

/// How a walk went, from its summary: what the figures need to mark a failed or degraded walk.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Health {
    /// Steps completed.
    pub steps_completed: usize,
    /// Steps planned.
    pub steps_planned: usize,
    /// Whether the walk ended in a fall.
    pub fell: bool,
    /// Slip events.
    pub slips: usize,
    /// Largest head height error, m.
    pub head_error_max: f64,
}

/// Largest head error, m, above which a walk is degraded (its head task was not held).
pub const HEAD_ERROR_LIMIT: f64 = 0.05;
/// Slip events per planned step above which a walk is degraded.
pub const SLIPS_PER_STEP: f64 = 2.0;

impl Health {
    /// Reads a walk summary as serialised (`summary.json`'s runs, `run_NNN.json`'s `summary`): the fields
    /// `steps_completed`, `steps_planned`, `fall_time`, `slip_events`, `head_error_max`.
    pub fn from_summary(v: &serde_json::Value) -> Option<Health> {
        let u = |k: &str| v.get(k).and_then(|x| x.as_u64()).map(|x| x as usize);
        Some(Health {
            steps_completed: u("steps_completed")?,
            steps_planned: u("steps_planned")?,
            fell: v.get("fall_time").is_some_and(|x| !x.is_null()),
            slips: u("slip_events").unwrap_or(0),
            head_error_max: v.get("head_error_max").and_then(|x| x.as_f64()).unwrap_or(0.0),
        })
    }

    /// Why the walk is degraded (empty: it walked as planned): fall, missing steps, slips, head error.
    pub fn problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if self.fell {
            p.push("fell".to_string());
        }
        if self.steps_completed < self.steps_planned {
            p.push(format!("{}/{} steps", self.steps_completed, self.steps_planned));
        }
        if self.slips as f64 > SLIPS_PER_STEP * self.steps_planned.max(1) as f64 {
            p.push(format!("{} slips", self.slips));
        }
        if self.head_error_max > HEAD_ERROR_LIMIT {
            p.push(format!("head error {} m", num(self.head_error_max)));
        }
        p
    }
}

/// The degraded mark of a walk of health `h` (a [`super::WalkSeries`]'s): `DEGRADED (6/8 steps, 79 slips)`, or
/// `None` for a walk as planned or one whose health is unknown.
pub fn degraded_mark(h: Option<&Health>) -> Option<String> {
    let p = h?.problems();
    (!p.is_empty()).then(|| format!("DEGRADED ({})", p.join(", ")))
}
