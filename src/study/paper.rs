//! The README's "What the paper found and what we find" table, generated from the two studies' CSVs. Every
//! number carries its numerical noise (the same walk at dt and dt/2), and a verdict is "holds", "does not hold"
//! or "not distinguishable" (a difference within the noises of the two values).

use super::{parse_csv, Row};
use crate::simulate::metrics::{distinguishable, WalkMetrics};
use std::fmt::Write as _;

/// `value ± noise` with the noise in two significant digits.
fn pm(v: f64, n: f64, prec: usize) -> String {
    format!("{v:.prec$} ± {n:.1e}")
}

/// How a sequence compares with what a claim expects of it.
enum Order {
    Holds,
    Fails(String),
    NotDistinguishable,
}

impl Order {
    fn text(&self) -> String {
        match self {
            Order::Holds => "holds".into(),
            Order::Fails(why) => format!("does not hold: {why}"),
            Order::NotDistinguishable => "not distinguishable (the differences are within the numerical noise)".into(),
        }
    }
}

/// Whether `best` is larger than each of `others` beyond the noise (`get` reads the metric).
fn largest(best: &Row, others: &[&Row], get: fn(&WalkMetrics) -> f64, label: fn(&Row) -> String) -> Order {
    let (b, bn) = (get(&best.walk.value), get(&best.walk.noise));
    let mut all_above = true;
    for o in others {
        let (v, n) = (get(&o.walk.value), get(&o.walk.noise));
        if distinguishable(v, n, b, bn) && v > b {
            return Order::Fails(format!("{} is larger", label(o)));
        }
        all_above &= distinguishable(v, n, b, bn);
    }
    if all_above {
        Order::Holds
    } else {
        Order::NotDistinguishable
    }
}

/// Whether `rows` decrease beyond the noise, step by step.
fn decreasing(rows: &[&Row], get: fn(&WalkMetrics) -> f64, label: fn(&Row) -> String) -> Order {
    let mut all = true;
    for w in rows.windows(2) {
        let (a, an) = (get(&w[0].walk.value), get(&w[0].walk.noise));
        let (b, bn) = (get(&w[1].walk.value), get(&w[1].walk.noise));
        if distinguishable(a, an, b, bn) && b > a {
            return Order::Fails(format!("{} is larger than {}", label(w[1]), label(w[0])));
        }
        all &= distinguishable(a, an, b, bn);
    }
    if all {
        Order::Holds
    } else {
        Order::NotDistinguishable
    }
}

fn kz(r: &Row) -> String {
    format!("k_z = {}", r.gain[2])
}

fn rise(r: &Row) -> String {
    format!("δh = {} m", r.rise.unwrap_or(f64::NAN))
}

fn cells(rows: &[&Row], label: fn(&Row) -> String, get: fn(&WalkMetrics) -> f64, scale: f64, prec: usize) -> String {
    rows.iter()
        .map(|r| {
            if r.ok {
                let fell = if r.fell { " (fell)" } else { "" };
                format!(
                    "{}: {}{fell}",
                    label(r),
                    pm(scale * get(&r.walk.value), scale * get(&r.walk.noise), prec)
                )
            } else {
                format!("{}: failed", label(r))
            }
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// One claim's row: the claim, our numbers, the verdict.
struct Claim {
    claim: String,
    numbers: String,
    verdict: String,
}

fn all_ok(rows: &[&Row]) -> bool {
    !rows.is_empty() && rows.iter().all(|r| r.ok && !r.fell)
}

const FAILED: &str = "cannot tell: a run failed";

/// Fig. 10: among the three gains, K = diag[20, 290, 1050] gives the largest DRMSI at surface contact (the
/// paper's window, then the whole walk), the all-sample mean shown beside.
fn gain_claims(nominal: &[&Row], out: &mut Vec<Claim>) {
    let b = nominal.iter().find(|r| r.gain[2] == 1050.0);
    let others: Vec<&Row> = nominal.iter().filter(|r| r.gain[2] != 1050.0).copied().collect();
    for (what, get) in [
        (
            "the paper's 2.5–3.5 s window",
            (|m: &WalkMetrics| m.drmsi_window_surface_mean) as fn(&WalkMetrics) -> f64,
        ),
        ("the whole walk", |m: &WalkMetrics| m.drmsi_surface_mean),
    ] {
        let verdict = match b {
            Some(b) if all_ok(nominal) => largest(b, &others, get, kz).text(),
            _ => FAILED.into(),
        };
        out.push(Claim {
            claim: format!(
                "Fig. 10: with K_p = diag[20, 290, 1050] DRMSI at surface contact is larger than with 1000 or 1100 \
                 (even ground, nominal posture; mean over the surface-contact samples of {what})"
            ),
            numbers: format!(
                "{} (all samples: {})",
                cells(nominal, kz, get, 1.0, 1),
                cells(nominal, kz, |m| m.drmsi_mean, 1.0, 1)
            ),
            verdict,
        });
    }
}

/// Sec. 5: different lifting gains give different waist heights.
fn waist_claim(nominal: &[&Row], out: &mut Vec<Claim>) {
    let waist = |m: &WalkMetrics| m.waist_height_surface_mean;
    let mut by_kz = nominal.to_vec();
    by_kz.sort_by(|a, b| a.gain[2].total_cmp(&b.gain[2]));
    let verdict = if all_ok(&by_kz) {
        let distinct = by_kz.windows(2).all(|w| {
            let (a, b) = (&w[0].walk, &w[1].walk);
            distinguishable(waist(&a.value), waist(&a.noise), waist(&b.value), waist(&b.noise))
        });
        if distinct {
            "holds".to_string()
        } else {
            Order::NotDistinguishable.text()
        }
    } else {
        FAILED.into()
    };
    out.push(Claim {
        claim: "Sec. 5: different visual-lifting gains give different waist heights (even ground, nominal posture; \
                mean waist height above the support sole at surface contact, mm)"
            .into(),
        numbers: cells(&by_kz, kz, waist, 1e3, 2),
        verdict,
    });
}

/// Fig. 12: DRMSI decreases as the ladder rise increases, at surface contact (as the paper compares) and over
/// the whole walk.
fn ladder_claims(lad: &[&Row], out: &mut Vec<Claim>) {
    for (what, get) in [
        (
            "mean over the surface-contact samples",
            (|m: &WalkMetrics| m.drmsi_surface_mean) as fn(&WalkMetrics) -> f64,
        ),
        ("mean over every sample of the walk", |m: &WalkMetrics| m.drmsi_mean),
    ] {
        let verdict = if all_ok(lad) && lad.len() >= 2 {
            decreasing(lad, get, rise).text()
        } else {
            FAILED.into()
        };
        out.push(Claim {
            claim: format!(
                "Fig. 12: the larger the ladder's height difference, the smaller DRMSI (walking up and down, K_p = \
                 diag[20, 290, 1050], nominal posture; {what})"
            ),
            numbers: cells(lad, rise, get, 1.0, 1),
            verdict,
        });
    }
}

/// The conclusion: the optimum walks with a higher mean DRMSI than the nominal, per gain set.
fn optimum_claim(nominal: &[&Row], optimal: &[&Row], out: &mut Vec<Claim>) {
    if optimal.is_empty() {
        return;
    }
    let d = |r: &Row| (r.walk.value.drmsi_mean, r.walk.noise.drmsi_mean);
    let pairs: Vec<(&Row, &Row)> = optimal
        .iter()
        .filter_map(|o| Some((*o, *nominal.iter().find(|n| n.gain == o.gain)?)))
        .collect();
    let numbers: Vec<String> = pairs
        .iter()
        .map(|(o, n)| {
            format!(
                "k_z = {}: {} vs {}",
                o.gain[2],
                pm(d(o).0, d(o).1, 1),
                pm(d(n).0, d(n).1, 1)
            )
        })
        .collect();
    let verdict = if all_ok(optimal) && all_ok(nominal) {
        let higher = pairs
            .iter()
            .all(|(o, n)| d(o).0 > d(n).0 && distinguishable(d(o).0, d(o).1, d(n).0, d(n).1));
        if higher {
            "holds".to_string()
        } else {
            "does not hold for every gain set".to_string()
        }
    } else {
        FAILED.into()
    };
    out.push(Claim {
        claim: "Conclusion: there is an optimal configuration with more walking flexibility (our optimum vs the \
                projected nominal, both at the same head target; mean DRMSI over the walk, even ground)"
            .into(),
        numbers: numbers.join("; "),
        verdict,
    });
}

/// Every claim's row from the gain study's and the ladder study's CSVs.
fn claims(gain_csv: &str, ladder_csv: &str) -> Vec<Claim> {
    let (g, l) = (parse_csv(gain_csv), parse_csv(ladder_csv));
    let nominal: Vec<&Row> = g.iter().filter(|r| r.posture == "nominal").collect();
    let optimal: Vec<&Row> = g.iter().filter(|r| r.posture == "optimal").collect();
    let lad: Vec<&Row> = l.iter().filter(|r| r.posture == "nominal").collect();
    let mut out = Vec::new();
    gain_claims(&nominal, &mut out);
    waist_claim(&nominal, &mut out);
    ladder_claims(&lad, &mut out);
    optimum_claim(&nominal, &optimal, &mut out);
    out
}

/// The free parameter the README's verdicts are given over: the leg servo's vertical stiffness k_s (the
/// paper does not model the servo), as `--set` overrides of `simulation.control.servo_frequency` giving
/// k_s × 0.5, × 1 (the default, 1 Hz) and × 2 (k_s ∝ f_s²).
pub const SERVO_SWEEP: [(&str, &str); 3] = [
    ("k_s ×0.5", "simulation.control.servo_frequency=0.7071067811865476"),
    ("k_s ×1", "simulation.control.servo_frequency=1"),
    ("k_s ×2", "simulation.control.servo_frequency=1.4142135623730951"),
];

/// The two studies' CSVs at one value of a free parameter (`label`, e.g. `k_s × 0.5`).
pub struct StudyCsvs<'a> {
    /// What was varied, as the table names it.
    pub label: &'a str,
    /// The gain study's CSV.
    pub gain: &'a str,
    /// The ladder study's CSV.
    pub ladder: &'a str,
}

/// Each claim's verdicts over the variants, in one cell: "holds for every …", "does not hold anywhere in …",
/// or the verdict per variant.
fn over_cell(verdicts: &[(&str, String)]) -> String {
    let labels: Vec<&str> = verdicts.iter().map(|v| v.0).collect();
    let range = labels.join(", ");
    if verdicts.iter().all(|v| v.1 == "holds") {
        format!("holds for every one of {range}")
    } else if verdicts.iter().all(|v| v.1.starts_with("does not hold")) {
        format!("does not hold anywhere in {range}")
    } else {
        verdicts
            .iter()
            .map(|(l, v)| format!("{l}: {v}"))
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// The table (markdown) from the studies' CSVs at the defaults (`default`), with a last column giving each
/// claim's verdict over the free parameter's values in `over` (none: no such column).
pub fn paper_table(default: &StudyCsvs, over: &[StudyCsvs]) -> String {
    let base = claims(default.gain, default.ladder);
    let variants: Vec<Vec<Claim>> = over.iter().map(|v| claims(v.gain, v.ladder)).collect();
    let mut s = String::from("| the paper's claim | our numbers (value ± dt-vs-dt/2 noise) | verdict |");
    if over.is_empty() {
        s += "\n|---|---|---|\n";
    } else {
        s += " verdict over the free parameters |\n|---|---|---|---|\n";
    }
    for (i, c) in base.iter().enumerate() {
        let _ = write!(s, "| {} | {} | {} |", c.claim, c.numbers, c.verdict);
        if !over.is_empty() {
            let verdicts: Vec<(&str, String)> = over
                .iter()
                .zip(&variants)
                .map(|(v, cl)| (v.label, cl.get(i).map_or(FAILED.into(), |c| c.verdict.clone())))
                .collect();
            let _ = write!(s, " {} |", over_cell(&verdicts));
        }
        s.push('\n');
    }
    s
}

/// The README table from a study runner `run(problem file, extra --set overrides) → study CSV`: the gain study
/// (`problems/gain-study.json`) and the ladder study (`problems/ladder-study.json`) at the defaults, and again at
/// each value of [`SERVO_SWEEP`] for the last column.
pub fn paper_table_from(run: &dyn Fn(&str, &[String]) -> String) -> String {
    let (gain_file, ladder_file) = ("problems/gain-study.json", "problems/ladder-study.json");
    let (gain, ladder) = (run(gain_file, &[]), run(ladder_file, &[]));
    let sweep: Vec<(String, String)> = SERVO_SWEEP
        .iter()
        .map(|(_, set)| {
            let set = [set.to_string()];
            (run(gain_file, &set), run(ladder_file, &set))
        })
        .collect();
    let over: Vec<StudyCsvs> = SERVO_SWEEP
        .iter()
        .zip(&sweep)
        .map(|((label, _), (g, l))| StudyCsvs {
            label,
            gain: g,
            ladder: l,
        })
        .collect();
    let default = StudyCsvs {
        label: "defaults",
        gain: &gain,
        ladder: &ladder,
    };
    paper_table(&default, &over)
}

/// The claims one study's CSV can decide, as (claim, our numbers, verdict): the ladder claims (Fig. 12) when
/// its nominal runs cover two rises or more, else the gain claims (Fig. 10, Sec. 5) and, with optimal runs,
/// the conclusion. The study report shows them as the README table does.
pub fn study_claims(csv: &str) -> Vec<(String, String, String)> {
    let rows = parse_csv(csv);
    let nominal: Vec<&Row> = rows.iter().filter(|r| r.posture == "nominal").collect();
    let optimal: Vec<&Row> = rows.iter().filter(|r| r.posture == "optimal").collect();
    let mut rises: Vec<f64> = nominal.iter().filter_map(|r| r.rise).collect();
    rises.sort_by(f64::total_cmp);
    rises.dedup();
    let mut out = Vec::new();
    if rises.len() >= 2 {
        ladder_claims(&nominal, &mut out);
    } else if !nominal.is_empty() {
        gain_claims(&nominal, &mut out);
        waist_claim(&nominal, &mut out);
        optimum_claim(&nominal, &optimal, &mut out);
    }
    out.into_iter().map(|c| (c.claim, c.numbers, c.verdict)).collect()
}
