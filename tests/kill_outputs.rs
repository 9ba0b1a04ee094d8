//! Output sets are atomic as a whole (issues 14 and 24): `solve`, `simulate` and `study` are each killed (SIGKILL)
//! at 20 random instants while writing into a folder that holds an earlier run's set; after each kill the folder
//! holds either the old set or the new one, whole (its files agree with its manifest, and the file list is the old
//! or the new one). The new run uses one gain set, so its set has fewer files: a stale file of the old set would
//! show. The next run leaves nothing beside the folder. Slow (20 runs of each): `#[ignore]`d, run by
//! `.ci/kill_test.sh`.

use posture_opt::scenario::staging::{manifest, MANIFEST};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// `posture-opt <cmd> problems/ladder.json --quiet --out <out>` with `extra` arguments; `one_gain` sets one gain
/// set (for `study`: `study.gains`, else `simulation.gains`).
fn command(cmd: &str, extra: &[&str], out: &Path, one_gain: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_posture-opt"));
    c.arg(cmd)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/ladder.json"))
        .args(["--quiet", "--out"])
        .arg(out)
        .args(extra)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    let gains = if cmd == "study" {
        "study.gains"
    } else {
        "simulation.gains"
    };
    if one_gain {
        c.args(["--set", &format!("{gains}=[[20,290,1000]]")]);
    } else if cmd == "study" {
        c.args(["--set", &format!("{gains}=[[20,290,1000],[20,290,1100]]")]);
    }
    c
}

fn names(m: &str) -> Vec<String> {
    m.lines().map(|l| l.split('\t').next().unwrap().to_string()).collect()
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

#[test]
#[ignore]
fn kill_9_at_20_random_instants_of_solve_leaves_old_or_new_set_whole() {
    kill_20_times("solve", &[]);
}

#[test]
#[ignore]
fn kill_9_at_20_random_instants_of_simulate_leaves_old_or_new_set_whole() {
    kill_20_times("simulate", &[]);
}

#[test]
#[ignore]
fn kill_9_at_20_random_instants_of_study_leaves_old_or_new_set_whole() {
    kill_20_times("study", &["--threads", "1"]);
}

fn kill_20_times(cmd: &str, extra: &[&str]) {
    let solve = |out: &Path, one_gain: bool| command(cmd, extra, out, one_gain);
    let base: PathBuf = std::env::temp_dir().join(format!("posture-opt-kill-{cmd}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (old, new, out) = (base.join("old"), base.join("new"), base.join("out"));
    assert!(solve(&old, false).status().unwrap().success());
    let t0 = Instant::now();
    assert!(solve(&new, true).status().unwrap().success());
    let t_new = t0.elapsed().as_secs_f64();
    let old_m = std::fs::read_to_string(old.join(MANIFEST)).unwrap();
    let new_m = std::fs::read_to_string(new.join(MANIFEST)).unwrap();
    assert_eq!(manifest(&old).unwrap(), old_m);
    assert_ne!(names(&old_m), names(&new_m));
    let mut seed: u64 = 0x9e3779b97f4a7c15 ^ std::process::id() as u64;
    let (mut saw_old, mut saw_new) = (0, 0);
    for k in 0..20 {
        copy_dir(&old, &out);
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let at = (seed >> 11) as f64 / (1u64 << 53) as f64 * 1.1 * t_new;
        let mut child = solve(&out, true).spawn().unwrap();
        std::thread::sleep(Duration::from_secs_f64(at));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        let m = std::fs::read_to_string(out.join(MANIFEST)).expect("the folder has a manifest");
        assert_eq!(
            manifest(&out).unwrap(),
            m,
            "kill {k} at {at:.2} s: the files disagree with the manifest"
        );
        if m == old_m {
            saw_old += 1;
        } else {
            assert_eq!(
                names(&m),
                names(&new_m),
                "kill {k} at {at:.2} s: neither the old nor the new set"
            );
            saw_new += 1;
        }
        eprintln!(
            "{cmd}: kill {k:2} at {at:6.2} s of {t_new:.1} s: {}",
            if m == old_m { "old set" } else { "new set" }
        );
    }
    eprintln!("{cmd}: 20 kills: {saw_old} old sets, {saw_new} new sets, no mixed set");
    // The next run cleans every leftover (staging folders, the dead run's lock) and completes.
    assert!(solve(&out, true).status().unwrap().success());
    let left: Vec<String> = std::fs::read_dir(&base)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "leftovers beside the folder: {left:?}");
    assert_eq!(
        names(&std::fs::read_to_string(out.join(MANIFEST)).unwrap()),
        names(&new_m)
    );
    let _ = std::fs::remove_dir_all(&base);
}
