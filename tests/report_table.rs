//! `WalkSeries::from_table`: a simulator-style sample table becomes the report's walk series.

#[path = "report_support.rs"]
mod support;

use posture_opt::dynamics::contact::{Contact, ContactKind, Side};
use posture_opt::report::{SampleTable, WalkSeries};

#[test]
fn a_sample_table_maps_column_by_column() {
    let pb = support::ladder();
    let model = &pb.model;
    let mut columns = vec!["t".to_string()];
    columns.extend(model.joint_name.iter().map(|j| format!("q_{j}")));
    columns.extend(
        [
            "zmp_x",
            "extra",
            "support_min_x",
            "support_max_x",
            "head_z",
            "head_err_z",
            "drmsi",
        ]
        .map(String::from),
    );
    let nc = columns.len();
    let n = 11;
    let mut rows = Vec::new();
    for i in 0..n {
        let t = 0.01 * i as f64;
        rows.push(t);
        rows.extend((0..model.nv).map(|k| 0.001 * (k * 100 + i) as f64));
        rows.extend([
            0.1 + t,
            -1.0,
            0.0 + t,
            0.3 + t,
            1.5 + t,
            0.002 * i as f64,
            1000.0 + i as f64,
        ]);
    }
    assert_eq!(rows.len(), n * nc);
    // Right support until sample 8, then the left foot (surface) takes over.
    let feet: Vec<[u8; 2]> = (0..n)
        .map(|i| if i < 8 { [3, (i % 5) as u8] } else { [0, 3] })
        .collect();
    let surface = Contact {
        side: Side::Right,
        kind: ContactKind::Surface,
    };
    let heel = Contact {
        side: Side::Right,
        kind: ContactKind::Heel,
    };
    let left = Contact {
        side: Side::Left,
        kind: ContactKind::Surface,
    };
    let contacts: Vec<Vec<Contact>> = (0..n)
        .map(|i| match i {
            0 => vec![],
            1..=3 => vec![heel],
            4..=7 => vec![surface],
            _ => vec![left],
        })
        .collect();
    let table = SampleTable {
        columns: &columns,
        rows: &rows,
        feet: &feet,
        contacts: &contacts,
        snapshot_dt: 0.045,
    };
    let w = WalkSeries::from_table(
        "optimal, Kp = diag[1, 2, 3]",
        "optimal",
        [1.0, 2.0, 3.0],
        0.04,
        model,
        &table,
    )
    .unwrap();
    assert_eq!(w.t.len(), n);
    assert_eq!(w.drmsi[7], 1007.0);
    assert!((w.zmp_x[3] - 0.13).abs() < 1e-12);
    assert!((w.support_max[10] - 0.4).abs() < 1e-12);
    assert!((w.head_z[2] - 1.52).abs() < 1e-12);
    assert!((w.head_error[5] - 0.010).abs() < 1e-12);
    assert_eq!(w.contact_left[7], 2);
    assert_eq!(w.contact_right[0], 3);
    // Surface runs start at the first surface sample and again one sample after the support passes to the left.
    assert_eq!(
        w.surface_contact,
        [false, false, false, false, true, true, true, true, false, true, true]
    );
    // Snapshots every 0.045 s from the first sample with a contact state: t = 0.01, then 0.06 (first at or past
    // 0.055); sample 0 has no contact state and is skipped.
    let ts: Vec<f64> = w.snapshots.iter().map(|s| s.0).collect();
    assert_eq!(ts.len(), 2, "{ts:?}");
    assert!((ts[0] - 0.01).abs() < 1e-12 && (ts[1] - 0.06).abs() < 1e-12, "{ts:?}");
    let (_, q, c) = &w.snapshots[1];
    assert_eq!(q.len(), model.nv);
    assert!(
        (q[2] - 0.001 * 206.0).abs() < 1e-12,
        "q in model order from the q_ columns"
    );
    assert_eq!(c, &vec![surface]);
    // Contact snapshots at the first sample of each surface run (samples 4 and 9), with that sample's q.
    let ts: Vec<f64> = w.contact_snapshots.iter().map(|s| s.0).collect();
    assert_eq!(ts.len(), 2, "{ts:?}");
    assert!((ts[0] - 0.04).abs() < 1e-12 && (ts[1] - 0.09).abs() < 1e-12, "{ts:?}");
    assert!((w.contact_snapshots[1].1[2] - 0.001 * 209.0).abs() < 1e-12);
    assert_eq!(w.contact_snapshots[1].2, vec![left]);
    // No summary mean given: the mean is that of the samples (1000 … 1010).
    assert_eq!(w.drmsi_mean, None);
    assert!((w.mean_drmsi().unwrap() - 1005.0).abs() < 1e-12);

    // A missing drmsi column, and rows that do not fill the columns, are typed errors.
    let cut: Vec<String> = columns[..nc - 1].to_vec();
    let rows_cut: Vec<f64> = rows.chunks(nc).flat_map(|r| r[..nc - 1].to_vec()).collect();
    let t2 = SampleTable {
        columns: &cut,
        rows: &rows_cut,
        feet: &[],
        contacts: &[],
        snapshot_dt: 0.0,
    };
    let e = WalkSeries::from_table("x", "nominal", [0.0; 3], 0.0, model, &t2).unwrap_err();
    assert!(e.to_string().contains("drmsi"), "{e}");
    let t3 = SampleTable {
        columns: &columns,
        rows: &rows[1..],
        feet: &[],
        contacts: &[],
        snapshot_dt: 0.0,
    };
    assert!(WalkSeries::from_table("x", "nominal", [0.0; 3], 0.0, model, &t3).is_err());
}

/// Regression: a walk that could not be simulated put its long reason in the first metric column, so that column
/// (and the whole printed comparison) became as wide as the reason. The reason spans the rest of its row now.
#[test]
fn a_not_simulated_reason_does_not_widen_the_metric_column() {
    let t = posture_opt::report::Table {
        header: vec!["gain".into(), "posture".into(), "DRMSI".into(), "steps".into()],
        rows: vec![
            vec!["kp_1".into(), "nominal".into(), "1937.3".into(), "8/8".into()],
            vec![
                "kp_1".into(),
                "optimal".into(),
                format!("not simulated: {}", "x".repeat(200)),
            ],
        ],
        ..Default::default()
    };
    let text = t.text();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "gain  posture   DRMSI  steps");
    assert_eq!(lines[1], "kp_1  nominal  1937.3    8/8");
    assert!(
        lines[2].starts_with("kp_1  optimal  not simulated: xxx"),
        "{}",
        lines[2]
    );
    assert_eq!(
        lines[2].chars().count(),
        "kp_1  optimal  ".len() + "not simulated: ".len() + 200
    );
}
