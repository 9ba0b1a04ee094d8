//! Malformed models fail with exit code 2 and a one-line message naming the file and the field.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_posture-opt"))
}

fn default_json() -> serde_json::Value {
    serde_json::from_str(posture_opt::model::DEFAULT_MODEL_JSON).unwrap()
}

/// Position of a joint in the default file's `joints` list.
fn joint_pos(v: &serde_json::Value, name: &str) -> usize {
    v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .position(|j| j["name"] == name)
        .unwrap()
}

/// Writes `text` to a temp file, runs `model show` on it and returns (exit code, stderr, stdout).
fn show(tag: &str, text: &str) -> (i32, String, String) {
    let dir = std::env::temp_dir().join(format!("posture-opt-validation-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{tag}.json"));
    std::fs::write(&path, text).unwrap();
    let out = bin().args(["model", "show"]).arg(&path).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

fn assert_rejected(tag: &str, text: &str, field: &str, words: &str) {
    let (code, err, out) = show(tag, text);
    assert_eq!(code, 2, "{tag}: exit code {code}, stderr {err}");
    assert!(out.is_empty(), "{tag}: nothing may be printed on stdout, got {out}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{tag}: one-line message, got {err:?}"
    );
    assert!(err.contains(&format!("{tag}.json")), "{tag}: file not named in {err:?}");
    assert!(err.contains(field), "{tag}: field {field} not named in {err:?}");
    assert!(err.contains(words), "{tag}: {words:?} not in {err:?}");
}

#[test]
fn negative_mass_is_rejected() {
    let mut v = default_json();
    v["bodies"][3]["mass"] = serde_json::json!(-1.3);
    assert_rejected("negmass", &v.to_string(), "bodies[3].mass", "positive");
}

#[test]
fn zero_inertia_and_length_are_rejected() {
    let mut v = default_json();
    v["bodies"][2]["inertia"] = serde_json::json!(0.0);
    assert_rejected("zeroinertia", &v.to_string(), "bodies[2].inertia", "positive");
    let mut v = default_json();
    v["bodies"][5]["length"] = serde_json::json!(-0.4);
    assert_rejected("neglength", &v.to_string(), "bodies[5].length", "positive");
}

#[test]
fn cycle_is_rejected() {
    // r_hip: waist → r_upper_leg becomes r_lower_leg → r_upper_leg: upper and lower leg form a loop.
    let mut v = default_json();
    let k = joint_pos(&v, "r_hip");
    v["joints"][k]["parent"] = serde_json::json!("r_lower_leg");
    assert_rejected("cycle", &v.to_string(), &format!("joints[{k}]"), "cycle");
}

#[test]
fn two_parents_are_rejected() {
    let mut v = default_json();
    let k = joint_pos(&v, "r_ankle");
    v["joints"][k]["child"] = serde_json::json!("r_upper_leg");
    assert_rejected("twoparents", &v.to_string(), &format!("joints[{k}].child"), "tree");
}

#[test]
fn unknown_joint_type_is_rejected() {
    let mut v = default_json();
    v["joints"][2]["type"] = serde_json::json!("ball");
    assert_rejected("jointtype", &v.to_string(), "joints[2].type", "revolute");
}

#[test]
fn nan_is_rejected() {
    let text = posture_opt::model::DEFAULT_MODEL_JSON.replacen("\"mass\": 7.3", "\"mass\": NaN", 1);
    assert_rejected("nan", &text, "bodies[1].mass", "NaN and infinity are not allowed");
}

#[test]
fn unknown_field_lists_allowed_ones() {
    let mut v = default_json();
    v["bodies"][0]["colour"] = serde_json::json!("red");
    assert_rejected(
        "unknownfield",
        &v.to_string(),
        "bodies[0]",
        "expected one of `name`, `length`, `mass`",
    );
}

#[test]
fn unordered_limits_are_rejected() {
    let mut v = default_json();
    v["joints"][4]["lower"] = serde_json::json!(2.0);
    v["joints"][4]["upper"] = serde_json::json!(-2.0);
    assert_rejected("limits", &v.to_string(), "joints[4].lower", "≤ upper");
}

#[test]
fn duplicate_and_unknown_names_are_rejected() {
    let mut v = default_json();
    v["bodies"][1]["name"] = serde_json::json!("waist");
    assert_rejected("dupname", &v.to_string(), "bodies[1].name", "duplicate");
    let mut v = default_json();
    v["joints"][3]["parent"] = serde_json::json!("r_shin");
    assert_rejected(
        "unknownbody",
        &v.to_string(),
        "joints[3].parent",
        "unknown body \"r_shin\"",
    );
}

#[test]
fn missing_file_and_malformed_json_fail_cleanly() {
    let out = bin()
        .args(["model", "show", "/nonexistent/model.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/model.json"));
    assert_rejected("truncated", "{\"name\": \"x\", \"bodies\": [", "bodies", "EOF");
}

/// The default model as printed by `model show`: Table 1's 64.2 kg and 1.70 m.
#[test]
fn model_show_prints_table1_totals() {
    let out = bin().args(["model", "show"]).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    assert!(s.contains("total mass       64.2 kg"), "{s}");
    assert!(s.contains("standing height  1.70 m"), "{s}");
    let out = bin().args(["model", "show", "default", "--json"]).output().unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["total_mass_kg"].as_f64().unwrap() - 64.2).abs() < 1e-9);
    assert!((v["standing_height_m"].as_f64().unwrap() - 1.70).abs() < 1e-9);
    assert_eq!(v["joints"].as_array().unwrap().len(), 21);
    assert_eq!(v["actuated"].as_u64(), Some(18));
}
