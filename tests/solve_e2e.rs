//! `posture-opt solve problems/ladder.json`, end to end: every output exists, summary.json matches the printed
//! table, report.html references only files that exist.

use std::process::Command;

#[test]
fn solve_ladder_writes_the_whole_report() {
    let dir = std::env::temp_dir().join(format!("posture-opt-solve-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(["solve", "problems/ladder.json", "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let printed = String::from_utf8_lossy(&out.stdout);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    // The DRMSI row of the table equals the summary's nominal and optimal DRMSI.
    let row = printed
        .lines()
        .find_map(|l| l.strip_prefix("DRMSI (static posture) "))
        .unwrap();
    let cells: Vec<f64> = row.split_whitespace().take(2).map(|c| c.parse().unwrap()).collect();
    for (k, key) in ["nominal", "optimal"].iter().enumerate() {
        let v = summary[key]["drmsi"].as_f64().unwrap();
        assert!(
            (cells[k] - v).abs() <= 5e-4 + 1e-9 * v,
            "{key}: printed {} vs summary {v}",
            cells[k]
        );
    }
    assert!(summary["optimal"]["drmsi"].as_f64().unwrap() >= summary["nominal"]["drmsi"].as_f64().unwrap());
    assert!(summary["optimal"]["max_violation"].as_f64().unwrap() < 1e-6);
    // Walks: every gain set appears for both postures, with a summary or a stated reason.
    let walks = summary["walks"].as_array().unwrap();
    assert_eq!(walks.len(), 6);
    for w in walks {
        assert!(w.get("summary").is_some() || w["error"].as_str().is_some_and(|e| !e.is_empty()));
    }
    assert!(summary["verdict"].as_str().unwrap().contains("kp_20_290_1050"));
    // Figures and the HTML.
    for f in ["postures.png", "convergence.png", "report.html"] {
        assert!(dir.join(f).metadata().unwrap().len() > 1000, "{f}");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(!html.contains("http://") && !html.contains("https://"));
    let mut refs = 0;
    for attr in ["src=\"", "href=\""] {
        for part in html.split(attr).skip(1) {
            let target = &part[..part.find('"').unwrap()];
            if target.starts_with('#') {
                continue;
            }
            refs += 1;
            assert!(dir.join(target).exists(), "report.html references missing {target}");
        }
    }
    assert!(refs >= 3, "the report links its figures and data");
    let _ = std::fs::remove_dir_all(&dir);
}
