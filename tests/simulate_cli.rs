//! `posture-opt simulate` end to end: output files, their columns and echo of `--set`, exit codes for bad input
//! (2) and numerical blow-up (4), and no partial output after a failure.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_posture-opt"))
}

fn problem(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(name)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-simulate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// One gain set, a 2.5 s walk on the ladder with a `--set` override: the CSV has the documented columns at
/// ≥ 100 Hz with q in URDF joint order, the events file lists contact changes and completed steps, and
/// summary.json echoes the override and the gain and holds the requested measures.
#[test]
fn simulate_writes_timeseries_events_and_summary() {
    let out = tmp("ok");
    let o = bin()
        .args(["simulate"])
        .arg(problem("ladder.json"))
        .args([
            "--gain",
            "20,290,1050",
            "--set",
            "simulation.duration=2.5",
            "--set",
            "terrain.rise=0.02",
            "--quiet",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}\n{}", stdout, String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("20_290_1050") && stdout.contains("terrain.rise=0.02"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("timeseries_nominal_kp_20_290_1050.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let model = posture_opt::Model::default_humanoid();
    let q_cols: Vec<String> = header
        .iter()
        .filter(|h| h.starts_with("q_"))
        .map(|h| h[2..].to_string())
        .collect();
    assert_eq!(q_cols, model.joint_name, "q columns in URDF joint order");
    for c in [
        "t",
        "qd_base_x",
        "tau_r_knee",
        "r_heel_x",
        "r_heel_fz",
        "l_toe_tip_fx",
        "r_ball_z",
        "zmp_x",
        "zmp_momentum_x",
        "com_x",
        "head_z",
        "head_err_z",
        "drmsi",
        "state_right",
        "state_left",
        "contacts",
        "phase",
        "step",
    ] {
        assert!(header.contains(&c), "missing column {c}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    // Numbers at the precision they carry: at most 9 significant digits (was 17, `-0.00000000000000000020785…`).
    let digits = |c: &str| {
        c.split('e')
            .next()
            .unwrap()
            .chars()
            .filter(char::is_ascii_digit)
            .collect::<String>()
    };
    let longest = rows
        .iter()
        .flatten()
        .map(|c| digits(c).trim_start_matches('0').len())
        .max()
        .unwrap();
    assert!((6..=9).contains(&longest), "longest mantissa {longest} digits");
    assert!(rows.len() as f64 >= 2.5 * 100.0, "{} rows", rows.len());
    let ti = header.iter().position(|h| *h == "t").unwrap();
    let dt: f64 = rows[1][ti].parse::<f64>().unwrap() - rows[0][ti].parse::<f64>().unwrap();
    assert!(dt <= 0.01 + 1e-9, "sampling interval {dt}");
    let si = header.iter().position(|h| *h == "state_left").unwrap();
    assert!(rows.iter().any(|r| r[si] == "surface") && rows.iter().any(|r| r[si] == "none"));
    let events = std::fs::read_to_string(out.join("events_nominal_kp_20_290_1050.csv")).unwrap();
    assert!(events.starts_with("t,event,foot,from,to,value,reason"));
    assert!(events.lines().any(|l| l.contains(",contact,")) && events.lines().any(|l| l.contains(",step,")));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        s["overrides"],
        serde_json::json!(["simulation.duration=2.5", "terrain.rise=0.02"])
    );
    assert_eq!(s["terrain"]["rise"], 0.02);
    let r = &s["runs"][0];
    assert_eq!(r["gain"], serde_json::json!([20.0, 290.0, 1050.0]));
    assert!((r["duration_simulated"].as_f64().unwrap() - 2.5).abs() < 1e-3);
    for k in [
        "steps_completed",
        "fell",
        "drmsi",
        "head_error_rms",
        "head_error_max",
        "zmp_margin_min",
        "peak_torques",
        "mechanical_work_absolute",
        "slip_distance",
        "invariants",
    ] {
        assert!(!r[k].is_null(), "summary misses {k}");
    }
    assert!(r["steps_completed"].as_u64().unwrap() >= 1);
    assert_eq!(r["fell"], false);
    assert!(r["drmsi"]["surface_contact"]["mean"].as_f64().unwrap() > 0.0);
    columns_json_names_every_column_of_every_csv(&out);
    let _ = std::fs::remove_dir_all(&out);
}

/// `columns.json` lists, for every CSV in `dir`, exactly its header in file order, each with a unit and a meaning.
fn columns_json_names_every_column_of_every_csv(dir: &Path) {
    let cols: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("columns.json")).unwrap()).unwrap();
    let files = cols["files"].as_object().unwrap();
    let mut csvs = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        let Some(kind) = name.split('_').next().filter(|_| name.ends_with(".csv")) else {
            continue;
        };
        let documented = &files[&format!("{kind}_*.csv")];
        let names: Vec<&str> = documented
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["name"].as_str().unwrap())
            .collect();
        let text = std::fs::read_to_string(dir.join(&name)).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        assert_eq!(names, header, "{name}: columns.json vs the header");
        for c in documented.as_array().unwrap() {
            assert!(c["unit"].as_str().is_some_and(|u| u != "?"), "{name}: no unit for {c}");
            assert!(
                c["meaning"]
                    .as_str()
                    .is_some_and(|m| m.len() > 3 && m != "undocumented"),
                "{name}: {c}"
            );
        }
        csvs += 1;
    }
    assert_eq!(csvs, 2, "a time series and an events file");
    // docs/columns.md is the table of this columns.json.
    let md =
        posture_opt::simulate::columns::markdown(&std::fs::read_to_string(dir.join("columns.json")).unwrap()).unwrap();
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/columns.md");
    if std::env::var_os("UPDATE_DOCS").is_some() {
        std::fs::write(&doc, &md).unwrap();
    }
    assert_eq!(
        md.lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| #"))
            .count(),
        106 + 7
    );
    assert!(
        md.contains("| 2 | `q_base_x` | m | world | position of base_x |"),
        "{md}"
    );
    assert_eq!(
        std::fs::read_to_string(&doc).unwrap_or_default(),
        md,
        "docs/columns.md is stale: UPDATE_DOCS=1 cargo test --test simulate_cli"
    );
}

fn fails(args: &[&str], code: i32, needle: &str) {
    let out = tmp("bad");
    let o = bin()
        .arg("simulate")
        .arg(problem("even.json"))
        .args(args)
        .arg("--quiet")
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: message {err:?} does not name {needle:?}"
    );
    assert!(
        !out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(),
        "partial output left in {out:?}"
    );
}

/// Bad input exits 2 naming the field; a numerical blow-up exits 4 with the time and the state; neither leaves
/// any output file.
#[test]
fn simulate_reports_bad_input_and_blow_up() {
    fails(&["--gain", "20,290"], 2, "--gain");
    fails(&["--gain", "20,-1,1000"], 2, "--gain");
    fails(&["--set", "simulation.dt=-1"], 2, "simulation.dt");
    fails(
        &["--set", "simulation.contact.friction=-0.5"],
        2,
        "simulation.contact.friction",
    );
    fails(&["--set", "gait.steps=0"], 2, "gait.steps");
    fails(
        &["--set", "gait.double_support_fraction=1.5"],
        2,
        "gait.double_support_fraction",
    );
    fails(
        &["--set", "simulation.control.joints.no_such_joint=[1,1]"],
        2,
        "simulation.control.joints.no_such_joint",
    );
    fails(&["--set", "simulation.bogus=1"], 2, "bogus");
    fails(&["--posture", "/no/such/posture.json"], 1, "posture.json");
    fails(
        &["--gain", "20,290,1050", "--set", "simulation.contact.damping=1e6"],
        4,
        "blew up at t =",
    );
}

/// `--engine`: an unknown engine is invalid input (exit 2) naming the flag; `mujoco` in a build without the cargo
/// feature exits 5 saying how to get it; neither leaves output.
#[test]
fn simulate_engine_flag() {
    fails(&["--engine", "bullet"], 2, "--engine");
    if !cfg!(feature = "mujoco") {
        fails(&["--engine", "mujoco"], 5, "--features mujoco");
    }
}
