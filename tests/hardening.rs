//! Issue 14 regressions, one test per reported input: each now ends with a clear one-line message and its exit
//! code (2 for bad input), never a panic, an abort or a hang.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_posture-opt"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-hardening-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn ladder() -> String {
    root().join("problems/ladder.json").display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// Exit 2 and one line naming `needles` (each a substring).
fn assert_input_error(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "stderr: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in {e:?}");
    }
}

/// The bundled humanoid with `edit` applied, written into `dir`; returns a problem file using it.
fn humanoid_problem(dir: &Path, edit: impl FnOnce(&mut Value)) -> String {
    let mut m: Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("problems/models/humanoid18.json")).unwrap())
            .unwrap();
    edit(&mut m);
    std::fs::write(dir.join("model.json"), serde_json::to_string_pretty(&m).unwrap()).unwrap();
    let mut p: Value = serde_json::from_str(&std::fs::read_to_string(ladder()).unwrap()).unwrap();
    p["model"] = Value::String("model.json".into());
    let f = dir.join("problem.json");
    std::fs::write(&f, serde_json::to_string_pretty(&p).unwrap()).unwrap();
    f.display().to_string()
}

#[test]
fn heel_one_metre_below_the_foot_is_rejected_naming_the_model() {
    let d = tmp("heel");
    let p = humanoid_problem(&d, |m| {
        for pt in m["points"].as_array_mut().unwrap() {
            if pt["name"] == "l_heel" {
                pt["position"] = serde_json::json!([-0.05, -1.0]);
            }
        }
    });
    let o = run(&["analyze", &p]);
    assert_input_error(&o, &["model.json", "points[", "position", "1.001 m", "0.300 m"]);
}

#[test]
fn duration_1e6_is_refused_before_allocating() {
    for cmd in ["simulate", "solve", "study"] {
        let o = run(&[cmd, &ladder(), "--set", "simulation.duration=1e6"]);
        assert_input_error(
            &o,
            &["simulation.duration", "1.000e10 integration steps", "at most 1e7"],
        );
    }
}

#[test]
fn duration_times_output_rate_beyond_the_memory_cap_is_refused() {
    let o = run(&[
        "simulate",
        &ladder(),
        "--set",
        "simulation.duration=900",
        "--set",
        "simulation.output_rate=10000",
    ]);
    assert_input_error(&o, &["simulation.output_rate", "9.000e6 samples", "at most 512 MiB"]);
}

#[test]
fn dt_1e_9_is_refused() {
    let o = run(&["simulate", &ladder(), "--set", "simulation.dt=1e-9"]);
    assert_input_error(&o, &["simulation.dt", "in [1e-5, 0.002] s", "1e-9"]);
}

#[test]
fn terrain_steps_up_1e6_is_refused() {
    let o = run(&["analyze", &ladder(), "--set", "terrain.steps_up=1000000"]);
    assert_input_error(&o, &["terrain.steps_up", "[0, 1000]", "1000000"]);
}

#[test]
fn solver_starts_1e6_is_refused() {
    let o = run(&["solve", &ladder(), "--set", "optimize.solver.starts=1000000"]);
    assert_input_error(&o, &["optimize.solver.starts", "[1, 1000]"]);
}

#[test]
fn study_threads_100000_is_refused() {
    let o = run(&["study", &ladder(), "--threads", "100000"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("100000 is not in 0..=256"), "{}", stderr(&o));
}

#[test]
fn chain_of_3000_bodies_is_refused() {
    let d = tmp("chain");
    let mut bodies = Vec::new();
    let mut joints = Vec::new();
    for i in 0..3000 {
        bodies.push(
            serde_json::json!({"name": format!("b{i}"), "length": 0.1, "mass": 1.0, "com": [0.0, 0.05],
            "inertia": 0.01, "tip": [0.0, 0.1]}),
        );
        let parent = if i == 0 {
            "world".to_string()
        } else {
            format!("b{}", i - 1)
        };
        joints.push(
            serde_json::json!({"name": format!("j{i}"), "parent": parent, "child": format!("b{i}"),
            "origin": [0.0, if i == 0 { 0.0 } else { 0.1 }], "lower": -1.0, "upper": 1.0, "effort": 10.0}),
        );
    }
    let m = serde_json::json!({"name": "chain", "base": {"type": "fixed"}, "bodies": bodies, "joints": joints});
    let f = d.join("chain.json");
    std::fs::write(&f, m.to_string()).unwrap();
    let t = std::time::Instant::now();
    let o = run(&["model", "show", f.to_str().unwrap()]);
    assert_input_error(&o, &["chain.json", "bodies", "at most 256", "3000"]);
    assert!(t.elapsed().as_secs_f64() < 5.0);
}

#[test]
fn binary_garbage_exits_2() {
    let d = tmp("garbage");
    let f = d.join("garbage.json");
    std::fs::write(&f, [0xff_u8, 0xfe, 0x00, 0x81, 0x9f, 0x7b]).unwrap();
    let o = run(&["analyze", f.to_str().unwrap()]);
    assert_input_error(&o, &["garbage.json", "not UTF-8 text", "offset 0"]);
}

#[test]
fn utf8_bom_is_accepted() {
    let d = tmp("bom");
    let f = d.join("bom.json");
    let mut bytes = vec![0xef, 0xbb, 0xbf];
    bytes.extend(std::fs::read(root().join("problems/standing.json")).unwrap());
    std::fs::write(&f, bytes).unwrap();
    let o = run(&["analyze", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("DRMSI"));
}

#[test]
fn gravity_zero_is_an_input_error_naming_the_model() {
    let d = tmp("gravity");
    let p = humanoid_problem(&d, |m| m["gravity"] = serde_json::json!(0.0));
    let o = run(&["analyze", &p]);
    assert_input_error(&o, &["model.json", "gravity", "must be > 0", "got 0"]);
    // `model show` needs no gravity.
    let o = run(&["model", "show", d.join("model.json").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn duplicate_keys_are_rejected_with_key_and_line() {
    let d = tmp("dup");
    let f = d.join("dup.json");
    std::fs::write(
        &f,
        "{\n  \"name\": \"a\",\n  \"description\": \"x\",\n  \"name\": \"b\"\n}\n",
    )
    .unwrap();
    let o = run(&["analyze", f.to_str().unwrap()]);
    assert_input_error(&o, &["dup.json", "duplicate key \"name\"", "line 4"]);
}

#[test]
fn set_keeps_line_and_column_of_the_users_file() {
    let d = tmp("setline");
    let f = d.join("p.json");
    let text = std::fs::read_to_string(ladder()).unwrap();
    // The user's description line gets a wrong type.
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let k = lines.iter().position(|l| l.contains("\"description\"")).unwrap();
    lines[k] = "  \"description\": 5,".into();
    std::fs::write(&f, lines.join("\n")).unwrap();
    let o = run(&["analyze", f.to_str().unwrap(), "--set", "terrain.rise=0.02"]);
    assert_input_error(&o, &["p.json", "description", &format!("line {}", k + 1)]);
    // A fault only the --set makes names the --set instead of a position in an internal copy.
    let o = run(&["analyze", &ladder(), "--set", "terrain.rise=\"high\""]);
    assert_input_error(&o, &["terrain.rise", "value from --set terrain.rise=\"high\""]);
    assert!(!stderr(&o).contains("line 1 column"), "{}", stderr(&o));
}

#[test]
fn set_name_true_is_taken_as_a_string() {
    let d = tmp("setname");
    let out = d.join("out");
    let o = run(&[
        "simulate",
        &ladder(),
        "--set",
        "name=true",
        "--set",
        "simulation.duration=0.05",
        "--gain",
        "20,290,1000",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(s.contains("\"problem\": \"true\""), "{s}");
}

#[test]
fn mass_1e300_is_blamed_on_the_model_file() {
    let d = tmp("mass");
    let p = humanoid_problem(&d, |m| m["bodies"][0]["mass"] = serde_json::json!(1e300));
    let o = run(&["analyze", &p]);
    assert_input_error(&o, &["model.json", "bodies[0].mass", "≤ 1e5 kg"]);
    assert!(!stderr(&o).contains("problem.json"));
}

#[test]
fn gain_labels_1e19_and_1e20_differ() {
    use posture_opt::simulate::walk::gain_label;
    assert_eq!(gain_label([20.0, 290.0, 1000.0]), "kp_20_290_1000");
    assert_eq!(gain_label([1e19, 0.0, 0.5]), "kp_10000000000000000000_0_0.5");
    assert_ne!(gain_label([1e19, 0.0, 0.0]), gain_label([1e20, 0.0, 0.0]));
}

#[test]
fn simulate_with_a_gain_of_1e_300_writes_short_file_names_instead_of_failing_on_a_300_digit_one() {
    use posture_opt::simulate::walk::gain_label;
    assert_eq!(gain_label([20.0, 290.0, 1e-300]), "kp_20_290_1e-300");
    assert_eq!(gain_label([0.0001, 0.0, 1e-5]), "kp_0.0001_0_1e-5");
    assert_ne!(gain_label([0.0, 0.0, 1e-300]), gain_label([0.0, 0.0, 2e-300]));
    let out = tmp("tiny-gain").join("sim");
    let o = bin()
        .args([
            "simulate",
            &root().join("problems/even.json").display().to_string(),
            "--quiet",
        ])
        .args([
            "--set",
            "simulation.gains=[[20,290,1e-300]]",
            "--set",
            "simulation.duration=0.05",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.join("timeseries_nominal_kp_20_290_1e-300.csv").is_file());
}

#[test]
fn two_equal_gain_sets_are_rejected() {
    let o = run(&[
        "simulate",
        &ladder(),
        "--set",
        "simulation.gains=[[20,290,1000],[20,290,1000]]",
    ]);
    assert_input_error(&o, &["simulation.gains[1]", "repeats simulation.gains[0]"]);
}

#[test]
fn problem_name_of_300_characters_is_rejected_at_load() {
    let d = tmp("longname");
    let out = d.join("out");
    let name = "a".repeat(300);
    let o = run(&[
        "solve",
        &ladder(),
        "--set",
        &format!("name={name}"),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_input_error(&o, &["name", "must be 1–64 characters"]);
    assert!(!out.exists());
}

#[test]
fn problem_name_dot_dot_is_rejected() {
    for name in ["..", "a/b", ".hidden"] {
        let o = run(&["analyze", &ladder(), "--set", &format!("name={name}")]);
        assert_input_error(&o, &["name", "not starting with `.`"]);
    }
}
