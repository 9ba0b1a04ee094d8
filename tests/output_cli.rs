//! Issue 24's data-loss and device reproducers through the command line: every command that writes a folder
//! refuses one holding files it did not write (exit 1, untouched), single-file outputs write a device or FIFO
//! through instead of replacing it, `-o -` is standard output, and `simulate`/`study` swap their sets in whole.

use posture_opt::scenario::staging::{manifest, MANIFEST};
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_posture-opt"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-output-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

fn problem(name: &str) -> String {
    root().join("problems").join(name).display().to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

/// A folder of user files with a summary.json (the reproducer's `proj/`).
fn user_folder(d: &Path) -> PathBuf {
    let proj = d.join("proj");
    std::fs::create_dir_all(proj.join("src")).unwrap();
    std::fs::write(proj.join("summary.json"), "{}\n").unwrap();
    std::fs::write(proj.join("thesis.tex"), "draft\n").unwrap();
    proj
}

fn assert_user_folder_intact(proj: &Path) {
    assert_eq!(names(proj), ["src", "summary.json", "thesis.tex"]);
    assert_eq!(std::fs::read_to_string(proj.join("thesis.tex")).unwrap(), "draft\n");
    assert_eq!(std::fs::read_to_string(proj.join("summary.json")).unwrap(), "{}\n");
}

#[test]
fn solve_into_a_folder_of_user_files_with_a_summary_json_exits_1_and_keeps_them() {
    let d = tmp("solve-user");
    let proj = user_folder(&d);
    let o = run(&[
        "solve",
        &problem("ladder.json"),
        "--quiet",
        "--out",
        proj.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("did not write"), "{}", stderr(&o));
    assert_user_folder_intact(&proj);
}

#[test]
fn simulate_then_solve_into_a_folder_of_user_files_both_refuse_and_keep_them() {
    let d = tmp("sim-user");
    let proj = user_folder(&d);
    let short = [
        "--set",
        "simulation.duration=0.05",
        "--quiet",
        "--out",
        proj.to_str().unwrap(),
    ];
    let o = bin()
        .args(["simulate", &problem("even.json")])
        .args(short)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_user_folder_intact(&proj);
    for cmd in [["solve"], ["study"]] {
        let o = bin()
            .args(cmd)
            .arg(problem("even.json"))
            .args(&short[2..])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{cmd:?}: {}", stderr(&o));
        assert_user_folder_intact(&proj);
    }
}

#[test]
fn simulate_replaces_its_own_set_whole_with_a_matching_manifest() {
    let d = tmp("sim-set");
    let out = d.join("sim");
    let args = |gains: &str| {
        let mut c = bin();
        c.args([
            "simulate",
            &problem("even.json"),
            "--quiet",
            "--set",
            "simulation.duration=0.05",
        ])
        .args(["--set", &format!("simulation.gains={gains}"), "--out"])
        .arg(&out);
        c
    };
    assert!(args("[[20,290,1000],[20,290,1100]]").status().unwrap().success());
    assert_eq!(names(&out).len(), 7, "{:?}", names(&out));
    let o = args("[[20,290,1050]]").output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        names(&out),
        [
            MANIFEST,
            "columns.json",
            "events_nominal_kp_20_290_1050.csv",
            "summary.json",
            "timeseries_nominal_kp_20_290_1050.csv"
        ]
    );
    assert_eq!(
        manifest(&out).unwrap(),
        std::fs::read_to_string(out.join(MANIFEST)).unwrap()
    );
    assert_eq!(names(&d), ["sim"], "leftovers beside the folder");
}

#[test]
fn export_urdf_to_a_character_device_writes_through_and_keeps_the_device() {
    let d = tmp("device");
    let dev = d.join("null");
    // A copy of /dev/null (character device 1, 3); the tests run as root.
    let made = Command::new("mknod")
        .args(["-m", "666"])
        .arg(&dev)
        .args(["c", "1", "3"])
        .status();
    assert!(made.unwrap().success(), "mknod needs root");
    let o = run(&["export", "urdf", "-o", dev.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let t = std::fs::symlink_metadata(&dev).unwrap().file_type();
    assert!(t.is_char_device(), "the device was replaced: {t:?}");
    assert_eq!(names(&d), ["null"], "leftovers beside the device");
    // A symbolic link to it: written through too, the link kept.
    std::os::unix::fs::symlink(&dev, d.join("link")).unwrap();
    let o = run(&["export", "mjcf", "-o", d.join("link").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(d.join("link"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::metadata(&dev).unwrap().file_type().is_char_device());
}

#[test]
fn export_urdf_to_a_fifo_writes_the_urdf_into_it() {
    let d = tmp("fifo");
    let fifo = d.join("pipe");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let f = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(f).unwrap())
    };
    let o = run(&["export", "urdf", "-o", fifo.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = reader.join().unwrap();
    let stdout = run(&["export", "urdf", "-o", "-"]);
    assert!(stdout.status.success());
    assert!(
        text.starts_with("<?xml") && text.contains("<robot"),
        "{}",
        &text[..80.min(text.len())]
    );
    assert_eq!(
        text.as_bytes(),
        &stdout.stdout[..],
        "`-o -` prints what the FIFO received"
    );
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn export_to_a_regular_file_and_a_symlink_to_one_replaces_the_file_and_keeps_the_link() {
    let d = tmp("regular");
    let f = d.join("robot.urdf");
    std::fs::write(&f, "old").unwrap();
    std::os::unix::fs::symlink(&f, d.join("link.urdf")).unwrap();
    let o = run(&["export", "urdf", "-o", d.join("link.urdf").to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(d.join("link.urdf"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(&f).unwrap().contains("<robot"));
    assert_eq!(names(&d), ["link.urdf", "robot.urdf"], "leftovers beside the file");
}

#[test]
fn export_over_a_private_file_keeps_its_mode() {
    use std::os::unix::fs::PermissionsExt;
    let d = tmp("private");
    let f = d.join("robot.urdf");
    std::fs::write(&f, "old").unwrap();
    std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o600)).unwrap();
    let o = run(&["export", "urdf", "-o", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&f).unwrap().contains("<robot"));
    let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o600, "the replaced file's mode was {mode:o}");
}

#[test]
fn init_to_standard_output_or_dev_null_does_not_say_it_wrote_a_problem_to_solve() {
    let model = root().join("problems/models/humanoid18.json").display().to_string();
    let o = run(&["init", &model, "-o", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\"model\""));
    assert!(!stderr(&o).contains("wrote"), "{}", stderr(&o));
    let o = run(&["init", &model, "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("wrote /dev/null"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("solve /dev/null"), "{}", stderr(&o));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    let f = tmp("init").join("p.json");
    let o = run(&["init", &model, "-o", f.to_str().unwrap()]);
    assert!(stderr(&o).contains("(run: posture-opt solve"), "{}", stderr(&o));
}

#[test]
fn study_and_study_merge_write_whole_sets_and_refuse_user_folders() {
    let d = tmp("study");
    let pb = problem("even.json");
    let set = [
        "--set",
        "simulation.duration=0.05",
        "--set",
        "study.gains=[[20,290,1000],[20,290,1100]]",
    ];
    let study = |extra: &[&str], out: &Path| {
        let o = bin()
            .args(["study", &pb, "--quiet", "--csv-only"])
            .args(set)
            .args(extra)
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    };
    study(&[], &d.join("whole"));
    assert_eq!(names(&d.join("whole")), [MANIFEST, "study.csv"]);
    study(&["--shard", "1/2"], &d.join("s1"));
    study(&["--shard", "2/2"], &d.join("s2"));
    assert_eq!(names(&d.join("s1")), [MANIFEST, "shard.json"]);
    let proj = user_folder(&d);
    let merge = |out: &Path| {
        bin()
            .args([
                "study",
                "merge",
                d.join("s1").to_str().unwrap(),
                d.join("s2").to_str().unwrap(),
            ])
            .args(["--csv-only", "--out"])
            .arg(out)
            .output()
            .unwrap()
    };
    let o = merge(&proj);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_user_folder_intact(&proj);
    let o = merge(&d.join("merged"));
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(d.join("merged/study.csv")).unwrap(),
        std::fs::read(d.join("whole/study.csv")).unwrap()
    );
    assert_eq!(
        manifest(&d.join("merged")).unwrap(),
        std::fs::read_to_string(d.join("merged").join(MANIFEST)).unwrap()
    );
}
