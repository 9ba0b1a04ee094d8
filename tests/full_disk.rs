//! Issue 24: on a full filesystem (a tmpfs of 200 kB; the tests run as root) every writing command exits 1 with a
//! one-line message of the operating system's (not `ImageError(IoError(Custom { … }))`), the old set stays intact
//! and nothing is left beside it (`simulate` used to leave `.timeseries_*.csv.tmp<PID>`, `solve` a
//! `.report-staging-<PID>/`).

use posture_opt::scenario::staging::{manifest, MANIFEST};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A mounted tmpfs, unmounted when dropped.
struct Tmpfs(PathBuf);

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

fn tmpfs(kb: u32) -> Tmpfs {
    let d = std::env::temp_dir().join(format!("posture-opt-full-disk-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let ok = Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={kb}k"), "tmpfs"])
        .arg(&d)
        .status()
        .unwrap()
        .success();
    assert!(ok, "mounting a tmpfs needs root");
    Tmpfs(d)
}

fn even() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems/even.json")
        .display()
        .to_string()
}

fn run(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

/// Exit 1 and one line saying the disk is full, without a debug-printed error.
fn assert_disk_full(o: &Output) {
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "one line expected: {e}");
    assert!(e.contains("No space left on device"), "{e}");
    assert!(!e.contains("ImageError") && !e.contains("Custom {"), "{e}");
}

#[test]
fn every_writing_command_on_a_full_disk_exits_1_and_keeps_the_old_set() {
    let fs = tmpfs(200);
    let sim = fs.0.join("sim");
    let one_gain = ["--quiet", "--set", "simulation.gains=[[20,290,1000]]"];
    let small = run(
        &[
            &["simulate", &even(), "--set", "simulation.duration=0.05"][..],
            &one_gain,
        ]
        .concat(),
        &sim,
    );
    assert!(small.status.success(), "{}", String::from_utf8_lossy(&small.stderr));
    let old = std::fs::read_to_string(sim.join(MANIFEST)).unwrap();
    // 2 s at 200 Hz: a time series of several hundred kB.
    let big = run(
        &[&["simulate", &even(), "--set", "simulation.duration=2"][..], &one_gain].concat(),
        &sim,
    );
    assert_disk_full(&big);
    assert_eq!(std::fs::read_to_string(sim.join(MANIFEST)).unwrap(), old);
    assert_eq!(manifest(&sim).unwrap(), old, "the old set changed");
    assert_eq!(names(&fs.0), ["sim"]);
    // The report's figures alone are larger than the disk.
    let short = ["--set", "simulation.duration=0.3"];
    assert_disk_full(&run(
        &[&["solve", &even()][..], &one_gain, &short].concat(),
        &fs.0.join("solve"),
    ));
    assert_eq!(names(&fs.0), ["sim"]);
    let study = ["--set", "study.gains=[[20,290,1000]]"];
    assert_disk_full(&run(
        &[&["study", &even()][..], &one_gain, &short, &study].concat(),
        &fs.0.join("study"),
    ));
    assert_eq!(names(&fs.0), ["sim"]);
    // Fill the disk but for 4 kB, then a single-file output of 21 kB.
    let free = {
        let o = Command::new("df")
            .args(["-B1", "--output=avail"])
            .arg(&fs.0)
            .output()
            .unwrap();
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .nth(1)
            .unwrap()
            .trim()
            .parse::<usize>()
            .unwrap()
    };
    std::fs::write(fs.0.join("filler"), vec![0u8; free.saturating_sub(4096)]).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_posture-opt"))
        .args(["export", "urdf", "-o"])
        .arg(fs.0.join("robot.urdf"))
        .output()
        .unwrap();
    assert_disk_full(&o);
    assert_eq!(names(&fs.0), ["filler", "sim"]);
}
