//! Issue 24 regressions, bounded reads and float bounds: a FIFO or `/dev/zero` as an input file, an oversized
//! file, a 10⁵-link URDF chain and positions of 1e308 are refused at load with exit 2 and one line naming the
//! limit, the same from `analyze`, `solve` and `simulate` (they used to block, grow without bound, overflow the
//! stack, or loop).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_posture-opt"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-reads-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn even() -> String {
    root().join("problems/even.json").display().to_string()
}

/// Exit 2 and one line naming `needles` (each a substring).
fn assert_input_error(o: &Output, needles: &[&str]) {
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "stderr: {e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    for n in needles {
        assert!(e.contains(n), "{n:?} not in {e:?}");
    }
}

/// `even.json` with its model replaced by `model`, written into `dir`.
fn problem_with_model(dir: &Path, model: &str) -> String {
    let mut p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(even()).unwrap()).unwrap();
    p["model"] = serde_json::Value::String(model.into());
    let f = dir.join("problem.json");
    std::fs::write(&f, serde_json::to_string(&p).unwrap()).unwrap();
    f.display().to_string()
}

#[test]
fn a_fifo_as_the_problem_file_is_refused_without_blocking() {
    let d = tmp("fifo");
    let f = d.join("problem.json");
    assert!(Command::new("mkfifo").arg(&f).status().unwrap().success());
    assert_input_error(
        &run(&["analyze", f.to_str().unwrap()]),
        &["problem.json", "not a regular file"],
    );
}

#[test]
fn dev_zero_as_the_model_file_is_refused_without_reading_it() {
    let d = tmp("zero");
    let p = problem_with_model(&d, "/dev/zero");
    assert_input_error(&run(&["analyze", &p]), &["/dev/zero", "not a regular file"]);
    assert_input_error(
        &run(&["model", "show", "/dev/zero"]),
        &["/dev/zero", "not a regular file"],
    );
}

#[test]
fn a_problem_file_over_16_mib_is_refused_naming_the_limit() {
    let d = tmp("big");
    let f = d.join("big.json");
    let text = std::fs::read_to_string(even()).unwrap();
    let padded = format!("{}{}", text, " ".repeat(16 << 20));
    std::fs::write(&f, padded).unwrap();
    assert_input_error(&run(&["analyze", f.to_str().unwrap()]), &["big.json", "16777216 bytes"]);
}

#[test]
fn import_of_a_100000_link_urdf_chain_is_refused_without_overflowing_the_stack() {
    let d = tmp("chain");
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for k in 1..=100_000 {
        s.push_str(&format!(
            "<link name=\"l{k}\"/><joint name=\"j{k}\" type=\"fixed\"><parent link=\"l{}\"/><child link=\"l{k}\"/></joint>\n",
            k - 1
        ));
    }
    s.push_str("</robot>\n");
    assert!(
        s.len() < 16 << 20,
        "{} bytes: the count, not the size, must refuse it",
        s.len()
    );
    let f = d.join("chain.urdf");
    std::fs::write(&f, s).unwrap();
    let o = run(&["import", "urdf", f.to_str().unwrap()]);
    assert_input_error(&o, &["chain.urdf", "more than 4096 links"]);
}

#[test]
fn a_urdf_that_is_not_utf8_is_reported_as_a_urdf_not_as_json() {
    let d = tmp("latin1");
    let f = d.join("robot.urdf");
    std::fs::write(&f, b"<robot name=\"r\xe9\"/>").unwrap();
    assert_input_error(
        &run(&["import", "urdf", f.to_str().unwrap()]),
        &["robot.urdf", "a URDF (XML) file in UTF-8"],
    );
}

/// The same exit code and field from every command that loads the problem.
fn refused_everywhere(set: &str, field: &str, range: &str) {
    for cmd in [&["analyze"][..], &["solve", "--quiet"], &["simulate", "--quiet"]] {
        let d = tmp("bounds");
        let out = d.join("out");
        let o = bin()
            .args(&cmd[..1])
            .arg(even())
            .args(&cmd[1..])
            .args(["--set", set, "--set", "optimize.solver.starts=1"])
            .args(if cmd[0] == "analyze" {
                vec![]
            } else {
                vec!["--out".to_string(), out.display().to_string()]
            })
            .output()
            .unwrap();
        assert_input_error(&o, &[field, range]);
        assert!(!out.exists(), "{cmd:?} wrote {}", out.display());
    }
}

#[test]
fn head_height_1e308_is_refused_by_analyze_solve_and_simulate_naming_the_field() {
    refused_everywhere(
        "optimize.head.height=1e308",
        "optimize.head.height",
        "[-1000, 1000] m (got 1e308)",
    );
}

#[test]
fn support_x_plus_minus_1e308_is_refused_naming_the_field() {
    refused_everywhere(
        "optimize.stance.support_x=1e308",
        "optimize.stance.support_x",
        "[-10000, 10000] m",
    );
    refused_everywhere(
        "optimize.stance.support_x=-1e308",
        "optimize.stance.support_x",
        "(got -1e308)",
    );
}

#[test]
fn step_length_1e308_is_refused_naming_the_field() {
    refused_everywhere(
        "optimize.stance.step_length=1e308",
        "optimize.stance.step_length",
        "[-1000, 1000] m",
    );
}

#[test]
fn pd_gain_1e308_is_refused_naming_the_field_instead_of_a_simulation_blow_up() {
    // `simulation.control.leg=[1e308,5]` exited 4 ("simulation blew up ... joint base_x has q = NaN").
    refused_everywhere(
        "simulation.control.leg=[1e308,5]",
        "simulation.control.leg[0]",
        "[-1e7, 1e7] N·m/rad (got 1e308)",
    );
    refused_everywhere(
        "simulation.control.joints={\"l_knee\":[5,1e30]}",
        "simulation.control.joints.l_knee[1]",
        "N·m·s/rad (got 1e30)",
    );
    refused_everywhere(
        "simulation.control.design_gain=1e308",
        "simulation.control.design_gain",
        "N/m (got 1e308)",
    );
}

#[test]
fn preview_weights_1e308_1e30_and_1e_300_are_refused_naming_the_field_instead_of_a_riccati_failure() {
    // Each exited 4: "the preview-control Riccati equation did not converge", no file or field.
    for (set, field) in [
        ("gait.preview.q_error=1e308", "gait.preview.q_error"),
        ("gait.preview.q_error=1e-300", "gait.preview.q_error"),
        ("gait.preview.r_input=1e30", "gait.preview.r_input"),
    ] {
        refused_everywhere(set, field, "must be in [1e-12, 1e12]");
    }
}

/// A two-link URDF with `joint` as its joint's inner elements and `inertia` as the child link's inertia.
fn urdf(dir: &Path, joint: &str, inertia: &str) -> String {
    let text = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"leg\">\n    <inertial>\n\
         \x20     <mass value=\"1\"/>\n      {inertia}\n    </inertial>\n  </link>\n\
         \x20 <joint name=\"knee\" type=\"revolute\">\n    <parent link=\"base\"/>\n    <child link=\"leg\"/>\n\
         \x20   <axis xyz=\"0 1 0\"/>\n    {joint}\n  </joint>\n</robot>\n"
    );
    let f = dir.join("robot.urdf");
    std::fs::write(&f, text).unwrap();
    f.display().to_string()
}

const UNIT_INERTIA: &str = "<inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>";
const LIMIT: &str = "<limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>";

#[test]
fn urdf_limit_lower_nan_and_lower_above_upper_are_refused_naming_joint_and_line() {
    let d = tmp("limits");
    for limit in [
        "<limit lower=\"nan\" upper=\"1\" effort=\"10\" velocity=\"1\"/>",
        "<limit lower=\"2\" upper=\"1\" effort=\"10\" velocity=\"1\"/>",
    ] {
        let f = urdf(&d, limit, UNIT_INERTIA);
        let o = run(&["import", "urdf", &f]);
        assert_input_error(&o, &["robot.urdf", "<joint name=\"knee\"> (line 10)", "lower ≤ upper"]);
    }
}

#[test]
fn urdf_inertia_with_ixy_100_is_refused_as_not_positive_semi_definite() {
    let d = tmp("inertia");
    let f = urdf(
        &d,
        LIMIT,
        "<inertia ixx=\"1\" ixy=\"100\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>",
    );
    let o = run(&["import", "urdf", &f]);
    assert_input_error(
        &o,
        &["<link name=\"leg\"> (line 4)", "not positive semi-definite", "-9.900e1"],
    );
}

#[test]
fn urdf_nan_joint_origin_is_reported_as_the_origin_not_as_an_inertia() {
    let d = tmp("origin");
    let f = urdf(&d, &format!("<origin xyz=\"0 0 nan\"/>{LIMIT}"), UNIT_INERTIA);
    let o = run(&["import", "urdf", &f]);
    assert_input_error(&o, &["<joint name=\"knee\"> (line 10)", "<origin> must be finite"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("I_yy"));
}

#[test]
fn a_range_error_prints_1e308_as_1e308_not_309_digits() {
    for (set, field) in [
        ("terrain.rise=1e308", "terrain.rise"),
        ("optimize.zmp.margin=-1e308", "optimize.zmp.margin"),
    ] {
        let o = run(&["analyze", &even(), "--set", set]);
        assert_input_error(&o, &[field, "1e308)"]);
        assert!(o.stderr.len() < 200, "{}", String::from_utf8_lossy(&o.stderr));
    }
}

#[test]
fn a_fifo_as_a_shard_file_is_refused_by_study_merge_without_blocking() {
    let d = tmp("shard-fifo");
    assert!(Command::new("mkfifo")
        .arg(d.join("shard.json"))
        .status()
        .unwrap()
        .success());
    let o = run(&[
        "study",
        "merge",
        d.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert_input_error(&o, &["shard.json", "not a regular file"]);
    assert!(!d.join("out").exists());
}
