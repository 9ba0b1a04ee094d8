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

/// The table (markdown) from the gain study's and the ladder study's CSVs.
pub fn paper_table(gain_csv: &str, ladder_csv: &str) -> String {
    let g = parse_csv(gain_csv);
    let l = parse_csv(ladder_csv);
    let mut s =
        String::from("| the paper's claim | our numbers (value ± dt-vs-dt/2 noise) | verdict |\n|---|---|---|\n");
    let failed = "cannot tell: a run failed".to_string();
    // Claim 1: among the three gains, K = diag[20, 290, 1050] gives the largest DRMSI at surface contact.
    let nominal: Vec<&Row> = g.iter().filter(|r| r.posture == "nominal").collect();
    let all_ok = |rows: &[&Row]| !rows.is_empty() && rows.iter().all(|r| r.ok && !r.fell);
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
            Some(b) if all_ok(&nominal) => largest(b, &others, get, kz).text(),
            _ => failed.clone(),
        };
        let _ = writeln!(
            s,
            "| Fig. 10: with K_p = diag[20, 290, 1050] DRMSI at surface contact is larger than with 1000 or 1100 \
             (even ground, nominal posture; mean over the surface-contact samples of {what}) | {} | {verdict} |",
            cells(&nominal, kz, get, 1.0, 1)
        );
    }
    // Claim 2: different lifting gains give different waist heights.
    let waist = |m: &WalkMetrics| m.waist_height_surface_mean;
    let mut by_kz = nominal.clone();
    by_kz.sort_by(|a, b| a.gain[2].total_cmp(&b.gain[2]));
    let verdict = if all_ok(&by_kz) {
        let distinct = by_kz.windows(2).all(|w| {
            distinguishable(
                waist(&w[0].walk.value),
                waist(&w[0].walk.noise),
                waist(&w[1].walk.value),
                waist(&w[1].walk.noise),
            )
        });
        if distinct {
            "holds".to_string()
        } else {
            Order::NotDistinguishable.text()
        }
    } else {
        failed.clone()
    };
    let _ = writeln!(
        s,
        "| Sec. 5: different visual-lifting gains give different waist heights (even ground, nominal posture; mean \
         waist height above the support sole at surface contact, mm) | {} | {verdict} |",
        cells(&by_kz, kz, waist, 1e3, 2)
    );
    // Claim 3: DRMSI decreases as the ladder rise increases.
    let mean = |m: &WalkMetrics| m.drmsi_mean;
    let lad: Vec<&Row> = l.iter().filter(|r| r.posture == "nominal").collect();
    let verdict = if all_ok(&lad) && lad.len() >= 2 {
        decreasing(&lad, mean, rise).text()
    } else {
        failed.clone()
    };
    let _ = writeln!(
        s,
        "| Fig. 12: the larger the ladder's height difference, the smaller DRMSI (walking up and down, K_p = \
         diag[20, 290, 1050], nominal posture; mean over the walk) | {} | {verdict} |",
        cells(&lad, rise, mean, 1.0, 1)
    );
    // Claim 4: optimal vs nominal posture (the paper's conclusion that an optimal configuration exists).
    let optimal: Vec<&Row> = g.iter().filter(|r| r.posture == "optimal").collect();
    if !optimal.is_empty() {
        let pairs: Vec<String> = optimal
            .iter()
            .filter_map(|o| {
                let n = nominal.iter().find(|n| n.gain == o.gain)?;
                Some(format!(
                    "k_z = {}: {} vs {}",
                    o.gain[2],
                    pm(o.walk.value.drmsi_mean, o.walk.noise.drmsi_mean, 1),
                    pm(n.walk.value.drmsi_mean, n.walk.noise.drmsi_mean, 1)
                ))
            })
            .collect();
        let verdict = if all_ok(&optimal) && all_ok(&nominal) {
            let higher = optimal.iter().all(|o| {
                nominal.iter().any(|n| {
                    n.gain == o.gain
                        && o.walk.value.drmsi_mean > n.walk.value.drmsi_mean
                        && distinguishable(
                            o.walk.value.drmsi_mean,
                            o.walk.noise.drmsi_mean,
                            n.walk.value.drmsi_mean,
                            n.walk.noise.drmsi_mean,
                        )
                })
            });
            if higher {
                "holds".to_string()
            } else {
                "does not hold for every gain set".to_string()
            }
        } else {
            failed
        };
        let _ = writeln!(
            s,
            "| Conclusion: there is an optimal configuration with more walking flexibility (our optimum vs the \
             projected nominal, both at the same head target; mean DRMSI over the walk, even ground) | {} | {verdict} |",
            pairs.join("; ")
        );
    }
    s
}
