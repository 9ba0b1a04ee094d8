//! `posture-opt solve problems/ladder.json`, end to end: every output exists, summary.json matches the printed
//! table, report.html references only files that exist.

use std::process::Command;

/// Runs `posture-opt solve ARGS --quiet --out DIR` into a fresh temporary folder named after `tag`; asserts
/// success and returns the folder, the printed text and summary.json.
fn solve(tag: &str, args: &[&str]) -> (std::path::PathBuf, String, serde_json::Value) {
    let dir = std::env::temp_dir().join(format!("posture-opt-solve-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .arg("solve")
        .args(args)
        .args(["--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    (dir, String::from_utf8_lossy(&out.stdout).into_owned(), summary)
}

#[test]
fn solve_ladder_writes_the_whole_report() {
    let (dir, printed, summary) = solve("e2e", &["problems/ladder.json"]);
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
    lifting_is_stated(&dir, &summary, &printed);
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
    one_nominal_and_round_trip(&dir, &summary, &printed);
    simulate_writes_the_same_files_for_the_same_walk(&dir);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `simulate` of solve's nominal walk at K_p = diag[20, 290, 1050] writes the same file names with the same
/// bytes (columns, precision, rows) and the same `columns.json`: one data format, whatever wrote the walk.
fn simulate_writes_the_same_files_for_the_same_walk(dir: &std::path::Path) {
    let sim = dir.with_extension("simulate");
    let _ = std::fs::remove_dir_all(&sim);
    let out = Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args([
            "simulate",
            "problems/ladder.json",
            "--gain",
            "20,290,1050",
            "--quiet",
            "--out",
        ])
        .arg(&sim)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in [
        "timeseries_nominal_kp_20_290_1050.csv",
        "events_nominal_kp_20_290_1050.csv",
        "columns.json",
    ] {
        let (a, b) = (std::fs::read(dir.join(f)).unwrap(), std::fs::read(sim.join(f)).unwrap());
        assert!(
            a.len() > 1000 && a == b,
            "{f}: solve {} bytes, simulate {} bytes",
            a.len(),
            b.len()
        );
    }
    let header = std::fs::read_to_string(sim.join("timeseries_nominal_kp_20_290_1050.csv")).unwrap();
    let header: Vec<&str> = header.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 106);
    assert_eq!(
        header[101..],
        ["state_right", "state_left", "contacts", "phase", "step"]
    );
    let _ = std::fs::remove_dir_all(&sim);
}

/// Mean of a CSV column.
fn column_mean(path: &std::path::Path, name: &str) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let k = lines.next().unwrap().split(',').position(|c| c == name).unwrap();
    let v: Vec<f64> = lines
        .filter_map(|l| l.split(',').nth(k).and_then(|c| c.parse::<f64>().ok()))
        .filter(|x| x.is_finite())
        .collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// Issue 11, one nominal: the nominal of the table, of summary.json, of `analyze` and of the nominal walk is one
/// posture (the file's, projected onto the constraints); both walks hold the same head target; the posture files
/// `solve` writes read back into `analyze` with the same DRMSI.
fn one_nominal_and_round_trip(dir: &std::path::Path, summary: &serde_json::Value, printed: &str) {
    let nominal = summary["nominal"]["drmsi"].as_f64().unwrap();
    let analyze = |posture: &str| -> f64 {
        let out = Command::new(env!("CARGO_BIN_EXE_posture-opt"))
            .args(["analyze", "problems/ladder.json", "--json", "--posture", posture])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v["drmsi"].as_f64().unwrap()
    };
    for (posture, want) in [
        ("nominal".to_string(), nominal),
        (dir.join("nominal_posture.json").display().to_string(), nominal),
        (
            dir.join("optimal_posture.json").display().to_string(),
            summary["optimal"]["drmsi"].as_f64().unwrap(),
        ),
    ] {
        let got = analyze(&posture);
        assert!(
            (got - want).abs() <= 1e-9 * want,
            "analyze --posture {posture}: {got} vs {want}"
        );
    }
    // The unprojected file posture is a different posture, and labelled so.
    assert!((analyze("file") - nominal).abs() > 1.0);
    // The nominal walk starts from the nominal posture: the gait places the feet (together at the start), and
    // takes the trunk and neck joints, the waist pitch and the head height from the posture.
    let q0 = summary["nominal"]["q"].as_array().unwrap();
    let csv = dir.join("timeseries_nominal_kp_20_290_1050.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let first: Vec<&str> = lines.next().unwrap().split(',').collect();
    let names = summary["q_order"].as_array().unwrap();
    for (k, name) in names.iter().enumerate() {
        let name = name.as_str().unwrap();
        if !(name.starts_with("trunk") || name == "neck") {
            continue;
        }
        let c = header.iter().position(|h| *h == format!("q_{name}")).unwrap();
        let v: f64 = first[c].parse().unwrap();
        assert!(
            (v - q0[k].as_f64().unwrap()).abs() < 0.02,
            "{name}: walk starts at {v}, nominal {}",
            q0[k]
        );
    }
    // Both walks hold the same head target (mean head_ref_z within 1 mm).
    for g in ["kp_20_290_1000", "kp_20_290_1050", "kp_20_290_1100"] {
        let n = column_mean(&dir.join(format!("timeseries_nominal_{g}.csv")), "head_ref_z");
        let o = column_mean(&dir.join(format!("timeseries_optimal_{g}.csv")), "head_ref_z");
        assert!((n - o).abs() < 1e-3, "{g}: mean head_ref_z nominal {n} vs optimal {o}");
    }
    // Every compared walk value carries its noise.
    assert!(
        printed.contains("± noise") && printed.contains("numerical noise"),
        "{printed}"
    );
    for w in summary["walks"].as_array().unwrap() {
        let noise = w["noise_dt_vs_half_dt"]["drmsi_mean"].as_f64().unwrap();
        let value = w["metrics"]["drmsi_mean"].as_f64().unwrap();
        assert!(noise > 0.0 && noise < 1e-3 * value, "{w}");
    }
}

/// The summary, the printed table and the report name the controller mode and the lifting share (issue 21):
/// the default `visual_lifting` mode carries F* = m g k_z*/(k_s + k_z*) (29.3 % of the weight for the bundled
/// humanoid, k_s = m (2π·1 Hz)², k_z* = 1050 N/m), and every walk's surface-contact lifting force is ≥ 10 %.
fn lifting_is_stated(dir: &std::path::Path, summary: &serde_json::Value, printed: &str) {
    let l = &summary["lifting"];
    assert_eq!(l["control_mode"], "visual_lifting");
    assert_eq!(l["gains_can_differ"], true);
    let (m, g) = (64.2, 9.81);
    let ks = m * (2.0 * std::f64::consts::PI).powi(2);
    let share = l["design"]["share"].as_f64().unwrap();
    assert!((share - 1050.0 / (ks + 1050.0)).abs() < 1e-3, "design share {share}");
    assert!((l["design"]["weight"].as_f64().unwrap() - m * g).abs() < 0.5);
    for w in summary["walks"].as_array().unwrap() {
        let f = w["summary"]["surface_contact"]["lifting_force"].as_f64().unwrap();
        assert!(f >= 0.1 * m * g, "{}: lifting {f} N", w["files"]["timeseries"]);
    }
    let statement = l["statement"].as_str().unwrap();
    assert!(statement.contains("visual_lifting") && statement.contains("% of the") && statement.contains("k_s = 2535"));
    assert!(printed.contains(statement), "the printed table states the mode");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("Controller mode visual_lifting"),
        "the report states the mode"
    );
}

/// A tracking-mode solve says that the gain sets cannot differ (lifting below 1 % of the weight), in the
/// summary, the printed table and the report, instead of presenting them as a factor.
#[test]
fn tracking_mode_says_the_gains_cannot_differ() {
    let set = [
        "--set",
        "simulation.control.mode=tracking",
        "--set",
        "optimize.solver.starts=1",
    ];
    let (dir, printed, summary) = solve("tracking", &[&["problems/even.json"][..], &set].concat());
    let l = &summary["lifting"];
    assert_eq!(l["control_mode"], "tracking");
    assert_eq!(l["gains_can_differ"], false);
    assert_eq!(l["design"]["share"].as_f64(), Some(0.0));
    let walked: Vec<_> = summary["walks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| w.get("summary").is_some())
        .collect();
    assert!(walked.len() >= 3, "the nominal walks at least");
    for w in walked {
        let f = w["summary"]["surface_contact"]["lifting_force"].as_f64().unwrap();
        assert!(
            f.abs() < 0.01 * 64.2 * 9.81,
            "{}: lifting {f} N",
            w["files"]["timeseries"]
        );
    }
    assert!(printed.contains("the gain sets cannot differ here"), "{printed}");
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(html.contains("the gain sets cannot differ here"));
    std::fs::remove_dir_all(&dir).ok();
}
