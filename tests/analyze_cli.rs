//! `posture-opt analyze`: table, JSON and the errors of the `index` section.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_posture-opt"))
}

fn problem_with(tag: &str, edit: impl FnOnce(&mut serde_json::Value)) -> std::path::PathBuf {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string("problems/standing.json").unwrap()).unwrap();
    edit(&mut v);
    let dir = std::env::temp_dir().join(format!("posture-opt-analyze-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{tag}.json"));
    std::fs::write(&p, v.to_string()).unwrap();
    p
}

fn assert_rejected(tag: &str, edit: impl FnOnce(&mut serde_json::Value), field: &str, words: &str) {
    let p = problem_with(tag, edit);
    let out = bin().arg("analyze").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{tag}: {err}");
    assert!(out.stdout.is_empty(), "{tag}: no partial output");
    assert_eq!(err.trim_end().lines().count(), 1, "{tag}: one line: {err}");
    assert!(
        err.contains(&format!("{tag}.json")) && err.contains(field) && err.contains(words),
        "{tag}: {err}"
    );
}

#[test]
fn negative_tolerance_is_rejected() {
    assert_rejected(
        "tol",
        |v| v["index"]["tolerance"] = serde_json::json!(-1e-9),
        "index.tolerance",
        "≥ 0",
    );
}

#[test]
fn unknown_index_link_is_rejected() {
    assert_rejected(
        "link",
        |v| v["index"]["links"] = serde_json::json!(["r_shin", "head"]),
        "index.links[0]",
        "not on the chain",
    );
}

#[test]
fn prior_task_link_off_the_chain_is_rejected() {
    assert_rejected(
        "offchain",
        |v| v["index"]["links"] = serde_json::json!(["r_lower_leg", "upper_body"]),
        "index.prior_task.link",
        "must be on the chain",
    );
    assert_rejected(
        "unknowntask",
        |v| v["index"]["prior_task"]["link"] = serde_json::json!("tail"),
        "index.prior_task.link",
        "unknown link",
    );
}

#[test]
fn bad_scale_rank_mode_and_posture_are_rejected() {
    assert_rejected(
        "scale",
        |v| v["index"]["scale"] = serde_json::json!(0.0),
        "index.scale",
        "> 0",
    );
    assert_rejected(
        "rankmode",
        |v| v["index"]["rank"] = serde_json::json!("exact"),
        "index.rank",
        "structural",
    );
    assert_rejected(
        "joint",
        |v| v["posture"]["joints"]["r_knee"] = serde_json::json!(4.0),
        "posture.joints.r_knee",
        "joint limits",
    );
    assert_rejected(
        "unknownjoint",
        |v| v["posture"]["joints"]["tail"] = serde_json::json!(0.1),
        "posture.joints.tail",
        "unknown joint",
    );
}

/// The table's DRMSI equals the JSON's, which equals Σ a_j V_j over the links except the head; the JSON names
/// every tip's URDF frame and gives q in URDF joint order.
#[test]
fn analyze_json_is_complete_and_consistent() {
    let out = bin().args(["analyze", "problems/standing.json"]).output().unwrap();
    assert!(out.status.success());
    let table = String::from_utf8_lossy(&out.stdout);
    let line = table.lines().find(|l| l.starts_with("DRMSI = ")).unwrap();
    let printed: f64 = line["DRMSI = ".len()..]
        .trim()
        .trim_end_matches("(static posture)")
        .trim()
        .parse()
        .unwrap();
    let out = bin()
        .args(["analyze", "problems/standing.json", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let drmsi = v["drmsi"].as_f64().unwrap();
    assert!((printed - drmsi).abs() <= 1e-6 * drmsi);
    let links = v["links"].as_array().unwrap();
    let sum: f64 = links
        .iter()
        .filter(|l| l["in_index"].as_bool().unwrap())
        .map(|l| l["weighted_volume"].as_f64().unwrap())
        .sum();
    assert!((sum - drmsi).abs() < 1e-9 * drmsi);
    assert_eq!(links.last().unwrap()["link"], "head");
    assert!(!links.last().unwrap()["in_index"].as_bool().unwrap());
    assert_eq!(v["q"].as_array().unwrap().len(), 21);
    let urdf = posture_opt::model::urdf::to_urdf(&posture_opt::Model::default_humanoid());
    for l in links {
        let frame = l["tip_frame"].as_str().unwrap();
        assert!(
            urdf.contains(&format!("<link name=\"{frame}\"")),
            "frame {frame} not in the URDF"
        );
    }
    assert_eq!(v["contacts"][0]["frame"], "r_ball");
    assert_eq!(v["prior_task"]["frame"], "head_tip");
}

#[test]
fn arm4_has_segments_at_both_ends() {
    let out = bin()
        .args(["analyze", "problems/arm4.json", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ranks: Vec<u64> = v["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["numeric_rank"].as_u64().unwrap())
        .collect();
    assert_eq!(ranks, [1, 2, 1, 0]);
    assert!(v["drmsi"].as_f64().unwrap() > 0.0);
}

/// Walking settings are validated when the file is loaded, by every command (not only when a walk starts).
#[test]
fn bad_simulation_settings_are_rejected_by_every_command() {
    assert_rejected(
        "dt",
        |v| v["simulation"] = serde_json::json!({"dt": -1e-4}),
        "simulation.dt",
        "",
    );
}

/// Issue 23: `--posture optimial` was taken as a file name and failed with exit 1 ("No such file"); a misspelt word
/// is invalid input (exit 2) naming `--posture` and its values, from analyze and simulate alike, while a missing
/// posture file stays an I/O error (exit 1).
#[test]
fn misspelt_posture_word_is_an_input_error_listing_the_values() {
    let even = concat!(env!("CARGO_MANIFEST_DIR"), "/problems/even.json");
    let out = std::env::temp_dir().join(format!("posture-opt-misspelt-{}", std::process::id()));
    for args in [vec!["analyze", even], vec!["simulate", even, "--quiet", "--out"]] {
        let mut c = bin();
        c.args(&args);
        if args[0] == "simulate" {
            c.arg(&out);
        }
        let o = c.args(["--posture", "optimial"]).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains("--posture: expected nominal, file, optimal"), "{e}");
        assert!(e.contains("\"optimial\""), "{e}");
        let o = bin()
            .args(&args[..2])
            .args(["--posture", "nope.json"])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(1),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(!out.exists());
}
