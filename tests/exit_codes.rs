//! Issue 24: one classification of each failure for every command. The same input gives the same exit code (2 input,
//! 3 infeasible, 1 I/O) and names the same field or file from `analyze`, `solve`, `simulate`, `sweep` and `study`,
//! and none of them writes anything. (`--set optimize.head.height=1e308` used to exit 4 from `analyze`, 2 from
//! `simulate` blaming another field, and hang `solve`.)

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("posture-opt-exit-codes-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `even.json` edited by `edit`, written as `name` into `dir`.
fn edited(dir: &Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) -> String {
    let text = std::fs::read_to_string(root().join("problems/even.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut v);
    let f = dir.join(name);
    std::fs::write(&f, serde_json::to_string(&v).unwrap()).unwrap();
    f.display().to_string()
}

#[test]
fn the_same_input_gives_the_same_exit_code_and_field_from_every_command() {
    let d = tmp("table");
    let even = root().join("problems/even.json").display().to_string();
    let fifo = d.join("fifo.json");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let latin1 = d.join("latin1.json");
    std::fs::write(&latin1, b"{\"name\": \"caf\xe9\"}").unwrap();
    let dup = d.join("dup.json");
    std::fs::write(&dup, "{\"name\": \"a\", \"name\": \"b\"}").unwrap();
    let zero = edited(&d, "zero.json", |v| v["model"] = "/dev/zero".into());
    let many_gains: Vec<[f64; 3]> = (0..101).map(|k| [20.0, 290.0, 1000.0 + k as f64]).collect();
    let gains = edited(&d, "gains.json", |v| {
        v["simulation"] = serde_json::json!({ "gains": many_gains })
    });
    let missing = d.join("missing.json").display().to_string();
    let (fifo, latin1, dup) = (
        fifo.display().to_string(),
        latin1.display().to_string(),
        dup.display().to_string(),
    );
    let (even, fifo, zero, latin1, dup, gains, missing) = (
        even.as_str(),
        fifo.as_str(),
        zero.as_str(),
        latin1.as_str(),
        dup.as_str(),
        gains.as_str(),
        missing.as_str(),
    );
    // (problem file, --set overrides, exit code, what the message names)
    let table: Vec<(&str, Vec<&str>, i32, &str)> = vec![
        (even, vec!["optimize.head.height=1e308"], 2, "optimize.head.height"),
        (
            even,
            vec!["optimize.stance.support_x=1e308"],
            2,
            "optimize.stance.support_x",
        ),
        (
            even,
            vec!["optimize.stance.support_x=-1e308"],
            2,
            "optimize.stance.support_x",
        ),
        (
            even,
            vec!["optimize.stance.step_length=1e308"],
            2,
            "optimize.stance.step_length",
        ),
        (even, vec!["terrain.rise=1e308"], 2, "terrain.rise"),
        (even, vec!["posture.joints.r_knee=1e300"], 2, "posture.joints.r_knee"),
        (even, vec!["bogus=1"], 2, "bogus"),
        (even, vec!["optimize.solver.starts=0"], 2, "optimize.solver.starts"),
        (even, vec!["simulation.dt=1e-9"], 2, "simulation.dt"),
        (even, vec!["name=.."], 2, "name"),
        // Exit 4 from solve (a failed QP), 4 from simulate (a blow-up) before they were bounded.
        (even, vec!["index.scale=1e308"], 2, "index.scale"),
        (
            even,
            vec!["simulation.contact.stiffness=1e308"],
            2,
            "simulation.contact.stiffness",
        ),
        // Exit 3 "infeasible by 5.5e-17" before: a tolerance below the constraints' round-off.
        (
            even,
            vec!["optimize.solver.feasibility_tolerance=1e-300"],
            2,
            "optimize.solver.feasibility_tolerance",
        ),
        (
            even,
            vec!["simulation.contact.mujoco_mass=-1"],
            2,
            "simulation.contact.mujoco_mass",
        ),
        (
            even,
            vec!["optimize.solver.fd_step=1e308"],
            2,
            "optimize.solver.fd_step",
        ),
        (even, vec!["optimize.head.height=2.5"], 3, "infeasible"),
        (fifo, vec![], 2, "not a regular file"),
        (zero, vec![], 2, "/dev/zero"),
        (latin1, vec![], 2, "not UTF-8"),
        (dup, vec![], 2, "duplicate"),
        (gains, vec![], 2, "simulation.gains"),
        (missing, vec![], 1, "missing.json"),
    ];
    let out = d.join("out");
    let entry_points: [&[&str]; 5] = [
        &["analyze"],
        &["solve", "--quiet", "--out"],
        &["simulate", "--quiet", "--out"],
        &["sweep", "--var", "waist_height", "--quiet", "--out"],
        &["study", "--quiet", "--out"],
    ];
    for (file, sets, code, needle) in &table {
        for ep in entry_points {
            let mut c = Command::new(env!("CARGO_BIN_EXE_posture-opt"));
            c.arg(ep[0]).arg(file).args(&ep[1..]);
            if ep.len() > 1 {
                c.arg(&out);
            }
            for s in sets {
                c.args(["--set", s]);
            }
            let o = c.output().unwrap();
            let e = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(*code), "{ep:?} {file} {sets:?}: {e}");
            assert!(e.contains(needle), "{ep:?} {file} {sets:?}: {needle:?} not in {e}");
            assert_eq!(e.trim_end().lines().count(), 1, "{ep:?} {file} {sets:?}: {e}");
            assert!(!out.exists(), "{ep:?} {file} {sets:?} wrote {}", out.display());
        }
    }
}
