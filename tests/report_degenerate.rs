//! Degenerate results are results (issue 14): a walk that falls at t = 0 leaves a one-sample series; with it,
//! and with an all-NaN DRMSI column, the report is still written, never a panic (the reported panic was
//! `min > max` in the snapshot strip's interpolation).

#[path = "report_support.rs"]
mod support;

use posture_opt::report;

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-degenerate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn truncate(w: &mut report::WalkSeries, n: usize) {
    for v in [
        &mut w.t,
        &mut w.drmsi,
        &mut w.head_z,
        &mut w.head_error,
        &mut w.zmp_x,
        &mut w.support_min,
        &mut w.support_max,
    ] {
        v.truncate(n);
    }
    w.surface_contact.truncate(n);
    w.contact_left.truncate(n);
    w.contact_right.truncate(n);
    w.snapshots.truncate(n);
}

#[test]
fn walk_that_falls_at_t0_with_one_sample_is_reported() {
    let pb = support::ladder();
    let opt = support::solve(&pb);
    let mut inputs = support::inputs(&pb, &opt);
    for w in inputs.walks.iter_mut() {
        truncate(w, 1);
        w.snapshots.iter_mut().for_each(|s| s.0 = w.t[0]);
    }
    let files = report::write_report(&tmp("one"), &inputs).unwrap();
    assert!(files.iter().any(|p| p.ends_with("report.html")), "{files:?}");
    // An all-NaN DRMSI column on a one-sample walk.
    let mut inputs = support::inputs(&pb, &opt);
    for w in inputs.walks.iter_mut() {
        truncate(w, 1);
        w.snapshots.iter_mut().for_each(|s| s.0 = w.t[0]);
        w.drmsi.iter_mut().for_each(|d| *d = f64::NAN);
    }
    let files = report::write_report(&tmp("nan"), &inputs).unwrap();
    assert!(files.iter().any(|p| p.ends_with("report.html")), "{files:?}");
}
