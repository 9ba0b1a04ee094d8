//! The study report's tables as a reader reads them: the paper's claims this study decides with their verdicts
//! ([`crate::study::study_claims`], as the README table), and one row per run with readable names
//! (`diag[20, 290, 1050]`), units in the headers, each value ± its dt-vs-dt/2 noise at the noise's precision,
//! and degraded walks named. study.csv keeps every digit and the machine names.

use crate::report::{truth, Table};
use crate::study::shard::RunRecord;
use crate::study::{parse_csv, study_claims, Run};

/// The claims table, `None` when the study decides no claim.
pub fn claims_table(csv: &str) -> Option<Table> {
    let claims = study_claims(csv);
    (!claims.is_empty()).then(|| Table {
        title: "The paper's claims this study decides".into(),
        header: ["the paper's claim", "our numbers (value ± dt-vs-dt/2 noise)", "verdict"]
            .map(String::from)
            .to_vec(),
        rows: claims.into_iter().map(|(c, n, v)| vec![c, n, v]).collect(),
        ..Default::default()
    })
}

/// `value ± noise` × `scale`: the value with `prec` decimals, the noise rounded up to two digits.
pub fn pm(v: f64, n: f64, scale: f64, prec: usize) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let value = truth::fixed(v * scale, prec, false);
    if n.is_finite() && n > 0.0 {
        format!("{value} ± {}", truth::num(truth::up2(n.abs() * scale)))
    } else {
        value
    }
}

/// How the walk went: `8/8 steps`, `DEGRADED (6/8 steps, 79 slips)` or `failed`.
fn walk_cell(r: &RunRecord) -> String {
    let health = serde_json::from_str::<serde_json::Value>(&r.run_json)
        .ok()
        .and_then(|v| v.get("summary").and_then(truth::Health::from_summary));
    match (&r.walk, health) {
        (None, _) => "failed".into(),
        (Some(_), Some(h)) => {
            let p = h.problems();
            if p.is_empty() {
                format!("{}/{} steps", h.steps_completed, h.steps_planned)
            } else {
                format!("DEGRADED ({})", p.join(", "))
            }
        }
        (Some(_), None) => "walked".into(),
    }
}

/// The runs table: posture, gain, rise (when the study varies it), how the walk went, and the walk metrics with
/// their noise (DRMSI means in the index's unit, lengths in mm).
pub fn runs_table(runs: &[Run], records: &[RunRecord]) -> Table {
    let with_rise = runs.iter().any(|r| r.rise.is_some());
    let mut header: Vec<String> = vec!["posture".into(), "K_p (N/m)".into()];
    if with_rise {
        header.push("rise (m)".into());
    }
    header.extend(
        [
            "walk",
            "DRMSI, all samples",
            "DRMSI, surface contact",
            "DRMSI, surface contact 2.5–3.5 s",
            "head sag, surface contact (mm)",
            "waist height, surface contact (mm)",
            "head error RMS (mm)",
            "ZMP margin min (mm)",
        ]
        .map(String::from),
    );
    let body = records
        .iter()
        .map(|rec| {
            let run = &runs[rec.index];
            let row = parse_csv(&format!("{}{}", rec.csv_header, rec.csv_row))
                .into_iter()
                .next();
            let walked = rec.walk.is_some() && row.is_some();
            let mut cells = vec![run.posture.clone(), truth::gain_short(run.gain)];
            if with_rise {
                cells.push(run.rise.map_or("-".into(), truth::num));
            }
            cells.push(walk_cell(rec));
            let (v, n) = row.map_or(([f64::NAN; 7], [f64::NAN; 7]), |r| {
                (r.walk.value.values(), r.walk.noise.values())
            });
            for k in 0..v.len() {
                let (scale, prec) = if k < 3 { (1.0, 0) } else { (1e3, 2) };
                cells.push(if walked {
                    pm(v[k], n[k], scale, prec)
                } else {
                    "-".into()
                });
            }
            cells
        })
        .collect();
    Table {
        title: "One row per run (value ± dt-vs-dt/2 noise; study.csv has every digit)".into(),
        header,
        rows: body,
        notes: vec![format!(
            "DEGRADED: a fall, missing steps, more than {} slips per step or a head error above {} m.",
            truth::num(truth::SLIPS_PER_STEP),
            truth::num(truth::HEAD_ERROR_LIMIT)
        )],
        ..Default::default()
    }
}
