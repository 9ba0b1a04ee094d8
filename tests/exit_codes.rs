//! Issue 24: one classification of each failure for every command. The same input gives the same exit code (2 input,
//! 3 infeasible, 1 I/O) and names the same field or file from `analyze`, `solve`, `simulate`, `sweep` and `study`,
//! and none of them writes anything. (`--set optimize.head.height=1e308` used to exit 4 from `analyze`, 2 from
//! `simulate` blaming another field, and hang `solve`.) The table is tests/data/exit_code_table.json; the Python
//! package's test_exit_code_table.py runs it through `Problem.load` + `analyze` as a sixth entry point.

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

/// The fixture files the table names besides `even`, made in `d`: (name, path).
fn fixtures(d: &Path) -> Vec<(&'static str, String)> {
    let fifo = d.join("fifo.json");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let latin1 = d.join("latin1.json");
    std::fs::write(&latin1, b"{\"name\": \"caf\xe9\"}").unwrap();
    let dup = d.join("dup.json");
    std::fs::write(&dup, "{\"name\": \"a\", \"name\": \"b\"}").unwrap();
    let many_gains: Vec<[f64; 3]> = (0..101).map(|k| [20.0, 290.0, 1000.0 + k as f64]).collect();
    let path = |p: PathBuf| p.display().to_string();
    vec![
        ("even", path(root().join("problems/even.json"))),
        ("fifo", path(fifo)),
        ("zero", edited(d, "zero.json", |v| v["model"] = "/dev/zero".into())),
        ("latin1", path(latin1)),
        ("dup", path(dup)),
        (
            "gains",
            edited(d, "gains.json", |v| {
                v["simulation"] = serde_json::json!({ "gains": many_gains })
            }),
        ),
        ("missing", path(d.join("missing.json"))),
    ]
}

/// One row of tests/data/exit_code_table.json (shared with the Python package's test).
#[derive(serde::Deserialize)]
struct Row {
    file: String,
    set: Vec<String>,
    exit: i32,
    names: String,
}

fn table() -> Vec<Row> {
    let text = std::fs::read_to_string(root().join("tests/data/exit_code_table.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    serde_json::from_value(v["rows"].clone()).unwrap()
}

#[test]
fn the_same_input_gives_the_same_exit_code_and_field_from_every_command() {
    let d = tmp("table");
    let files = fixtures(&d);
    let table = table();
    assert!(table.len() >= 15, "{} rows", table.len());
    let out = d.join("out");
    let entry_points: [&[&str]; 5] = [
        &["analyze"],
        &["solve", "--quiet", "--out"],
        &["simulate", "--quiet", "--out"],
        &["sweep", "--var", "waist_height", "--quiet", "--out"],
        &["study", "--quiet", "--out"],
    ];
    for row in &table {
        let file = &files
            .iter()
            .find(|(n, _)| *n == row.file)
            .expect("a fixture the table names")
            .1;
        let (sets, code, needle) = (&row.set, row.exit, &row.names);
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
            assert_eq!(o.status.code(), Some(code), "{ep:?} {file} {sets:?}: {e}");
            assert!(
                e.contains(needle.as_str()),
                "{ep:?} {file} {sets:?}: {needle:?} not in {e}"
            );
            assert_eq!(e.trim_end().lines().count(), 1, "{ep:?} {file} {sets:?}: {e}");
            assert!(!out.exists(), "{ep:?} {file} {sets:?} wrote {}", out.display());
        }
    }
}
